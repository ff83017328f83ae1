"""optimize(client=)'s cost per population: one batch of n harmonics (K = 4) candidates on the
2-thread pool against a LocalCluster of 2 one-thread workers (Nanny processes), for the exact
method and CVODE, best of 3, side by side. The difference is the cluster's overhead per
population; docs/dask.md turns it into the population size where a bigger cluster pays.

    python bench/bench_dask_optimize.py
"""
import time

import distributed

import liftoff
from liftoff import _core
from liftoff.distributed import batch_columns
waves_all = [liftoff.Waveform.harmonics(9.0 + 0.01 * i, [0.003, 0.001, 0.0005, 0.0002], [1.57, 0.3, 1.1, 2.0]) for i in range(1000)]

def main():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, distributed.Client(cluster) as client:
        for method in ("exact", "cvode"):
            for n in (12, 50, 200, 1000):
                waves = waves_all[:n]
                best_l = best_c = 1e9
                for rep in range(3):
                    t = time.perf_counter(); _core._batch(waves, method=method, threads=2); best_l = min(best_l, time.perf_counter() - t)
                    t = time.perf_counter(); batch_columns(client, waves, None, method, None, None, None, -(-n // 2), None); best_c = min(best_c, time.perf_counter() - t)
                print(f"{method:6s} population {n:5d}: 2-thread pool {1e3*best_l:8.2f} ms, LocalCluster 2x1 {1e3*best_c:8.2f} ms, ratio {best_l/best_c:.2f}, cluster - pool {1e3*(best_c-best_l):7.2f} ms")


if __name__ == "__main__":
    main()
