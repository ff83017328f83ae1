"""liftoff on Dask against the thread pool, side by side in one run (docs/dask.md has the numbers).

    .venv/bin/python bench/bench_dask.py                 # everything, about 8 minutes on 2 loaded cores
    .venv/bin/python bench/bench_dask.py --store-cases 1e6 --repeat 1   # quicker

Measures, on a LocalCluster of 2 single-threaded worker processes (Nannies) against
liftoff.sweep(threads=2):

- the per-task overhead: the wall time per task of a sweep in tasks of one exact case each;
- throughput, best of --repeat runs interleaved (pool, cluster, pool, ...): a CVODE sweep of 1e5
  cases and the exact method on 1e5 and 1e6 cases, the rows returned to the client;
- the client's memory (peak RSS, sampled every 20 ms, in a fresh process) for a sweep of
  --store-cases exact cases written to a store by the workers, beside the same store written by
  the pool in another fresh process.

Every result table is compared with the pool's, exactly, before a time is reported.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import pandas as pd


def grid(cases: int) -> tuple:
    """Frequencies x phases of about `cases` cases (phases 100, or fewer for small grids)."""
    phases = min(100, cases)
    return np.linspace(2.0, 30.0, max(1, cases // phases)), np.linspace(0.0, 2 * math.pi, phases, endpoint=False)


def best_of(repeat: int, runs: dict) -> dict:
    """{name: (best seconds, last result)}, the runs interleaved so that load drifts hit them alike."""
    times = {name: math.inf for name in runs}
    results = {}
    for _ in range(repeat):
        for name, run in runs.items():
            start = time.perf_counter()
            results[name] = run()
            times[name] = min(times[name], time.perf_counter() - start)
    return {name: (times[name], results[name]) for name in runs}


def throughput(client, method: str, cases: int, repeat: int) -> dict:
    import liftoff

    f, phi = grid(cases)
    out = best_of(repeat, {
        "pool": lambda: liftoff.sweep(f, phi, method=method, threads=2, progress=False),
        "dask": lambda: liftoff.sweep(f, phi, method=method, progress=False, client=client),
    })
    pd.testing.assert_frame_equal(out["dask"][1], out["pool"][1], check_exact=True)
    pool, dask = out["pool"][0], out["dask"][0]
    n = len(out["pool"][1])
    return dict(method=method, cases=n, pool_s=pool, dask_s=dask, pool_us_per_case=pool / n * 1e6,
                dask_us_per_case=dask / n * 1e6, dask_over_pool_throughput=pool / dask)


def overhead(client, tasks: int, repeat: int) -> dict:
    import liftoff

    f, phi = grid(tasks)
    out = best_of(repeat, {
        "one case a task": lambda: liftoff.sweep(f, phi, method="exact", progress=False, client=client, task_size=1),
    })
    seconds, table = out["one case a task"]
    n = len(table)
    # A task of one exact case computes for about 2 us: the rest is the cost of a task, from
    # submitting it to its row in the client's table (client, scheduler and workers share the cores).
    return dict(tasks=n, wall_s=seconds, ms_per_task=seconds / n * 1e3)


STORE_SCRIPT = r"""
import json, os, sys, threading, time
import psutil
import numpy as np
import liftoff
from bench_dask import grid
mode, cases, path = sys.argv[1], int(float(sys.argv[2])), sys.argv[3]

def rss():
    return psutil.Process().memory_info().rss

def main():
    f, phi = grid(cases)
    client = cluster = None
    if mode == "dask":
        from distributed import Client, LocalCluster
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
        client = Client(cluster)
    peak, stop = [rss()], threading.Event()
    before = peak[0]
    def sample():
        while not stop.wait(0.02):
            peak.append(rss())
    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    start = time.perf_counter()
    report = liftoff.write_sweep(path, f, phi, method="exact", progress=False, client=client,
                                 threads=None if client is not None else 2)
    seconds = time.perf_counter() - start
    stop.set(); sampler.join()
    peak.append(rss())
    if client is not None:
        client.close(); cluster.close()
    print(json.dumps(dict(mode=mode, cases=report.total, parts=report.parts, seconds=seconds,
                          rss_before_mb=before / 2**20, rss_peak_mb=max(peak) / 2**20,
                          rss_growth_mb=(max(peak) - before) / 2**20)))

if __name__ == "__main__":
    main()
"""


def store_memory(cases: float, folder: str) -> list:
    """Peak RSS of a fresh client process writing a store with Dask, and of one writing it with the pool."""
    import liftoff

    script = os.path.join(folder, "store_run.py")
    with open(script, "w", encoding="utf-8") as handle:
        handle.write(STORE_SCRIPT)
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.abspath(__file__)))
    rows = []
    for mode in ("dask", "pool"):
        path = os.path.join(folder, f"{mode}.parquet")
        done = subprocess.run([sys.executable, script, mode, str(cases), path], capture_output=True, text=True,
                              env=env, check=False)
        if done.returncode != 0:
            raise RuntimeError(done.stderr)
        rows.append(json.loads(done.stdout.strip().splitlines()[-1]))
    # The two stores hold the same rows: compared part by part, so the check stays within memory.
    manifest = liftoff.store.read_manifest(os.path.join(folder, "pool.parquet"))
    for index in range(manifest["parts"]):
        name = liftoff.store._part_name(index, manifest["parts"])
        a = pd.read_parquet(os.path.join(folder, "dask.parquet", name))
        b = pd.read_parquet(os.path.join(folder, "pool.parquet", name))
        pd.testing.assert_frame_equal(a, b, check_exact=True)
    for mode in ("dask", "pool"):
        shutil.rmtree(os.path.join(folder, f"{mode}.parquet"))
    return rows


def main() -> int:
    """Runs the measurements and prints them as a table and as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each throughput measurement (best of)")
    parser.add_argument("--cvode-cases", type=float, default=1e5)
    parser.add_argument("--exact-cases", type=float, nargs="+", default=[1e5, 1e6])
    parser.add_argument("--overhead-tasks", type=int, default=1000)
    parser.add_argument("--store-cases", type=float, default=1e7, help="0 skips the store measurement")
    parser.add_argument("--json", default=None, help="also write the results into this file")
    args = parser.parse_args()

    import liftoff
    from distributed import Client, LocalCluster

    results: dict = dict(load_before=os.getloadavg(), cpus=os.cpu_count(), liftoff=liftoff.__version__)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        import dask

        results["dask"] = dask.__version__
        liftoff.sweep(*grid(1000), method="exact", progress=False, client=client)  # warm up the workers
        results["overhead"] = overhead(client, args.overhead_tasks, args.repeat)
        print(f"per-task overhead: {results['overhead']['ms_per_task']:.2f} ms a task "
              f"({results['overhead']['tasks']} tasks of one exact case in {results['overhead']['wall_s']:.2f} s)",
              flush=True)
        results["throughput"] = []
        for method, cases in [("cvode", args.cvode_cases)] + [("exact", c) for c in args.exact_cases]:
            row = throughput(client, method, int(cases), args.repeat)
            results["throughput"].append(row)
            print(f"{method:>5} {row['cases']:>9} cases: pool (2 threads) {row['pool_s']:.3f} s, "
                  f"LocalCluster (2 x 1 thread) {row['dask_s']:.3f} s, throughput ratio dask/pool "
                  f"{row['dask_over_pool_throughput']:.3f}", flush=True)
    if args.store_cases > 0:
        with tempfile.TemporaryDirectory(prefix="liftoff-bench-") as folder:
            results["store"] = store_memory(args.store_cases, folder)
        for row in results["store"]:
            print(f"store, {row['mode']:>4}: {row['cases']} exact cases in {row['parts']} parts, "
                  f"{row['seconds']:.1f} s; "
                  f"client RSS {row['rss_before_mb']:.0f} MB before, peak {row['rss_peak_mb']:.0f} MB "
                  f"(+{row['rss_growth_mb']:.0f} MB)", flush=True)
    results["load_after"] = os.getloadavg()
    print(json.dumps(results, indent=1))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(results, handle, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
