"""Sweeps on a Dask cluster (liftoff.distributed): the same rows bit for bit, the store written by
the workers, a killed worker and a killed client, bad input. A LocalCluster on this machine only."""

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import liftoff
from liftoff import _core
from liftoff.store import MANIFEST, read_sweep, write_sweep

distributed = pytest.importorskip("distributed")
dd = pytest.importorskip("dask.dataframe")

from liftoff.distributed import VersionMismatch, _run_range, _write_part_task  # noqa: E402

from test_resume import assert_identical, parts  # noqa: E402

F = np.linspace(4.0, 20.0, 30)
PHI = np.linspace(0.0, 2 * math.pi, 40, endpoint=False)
ROBOTS = [liftoff.Robot(), liftoff.Robot(k=6500.0, zeta=0.03)]


def local_cluster(workers: int = 2):
    # Nanny processes (the default, processes=True); ":0": any free port for the scheduler's HTTP server.
    return distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0")


@pytest.fixture(scope="module")
def client():
    with local_cluster() as cluster, distributed.Client(cluster, set_as_default=False) as c:
        yield c


def same_frames(a: pd.DataFrame, b: pd.DataFrame) -> None:
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert a.attrs == b.attrs


# --- the same rows, bit for bit -------------------------------------------------------------------


@pytest.mark.parametrize("method, frequencies", [("exact", F), ("cvode", F[::3])])
def test_sweep_on_the_cluster_equals_1_and_2_threads(client, method, frequencies):
    grid = dict(amplitude=[0.003, 0.004], cycles=[1, 2], robot=ROBOTS, method=method, progress=False)
    expected = liftoff.sweep(frequencies, PHI, threads=1, **grid)
    same_frames(liftoff.sweep(frequencies, PHI, threads=2, **grid), expected)
    # 9600 (exact) or 3200 (CVODE) cases in tasks of 700, the last one short, finishing in any order.
    table = liftoff.sweep(frequencies, PHI, client=client, task_size=700, **grid)
    same_frames(table, expected)
    assert list(table.columns) == list(expected.columns) and "robot" in table.columns


def test_failed_cases_keep_their_rows_statuses_and_messages(client):
    # rtol = 1e-300 makes CVODE refuse every case (CV_TOO_MUCH_ACC): failures are rows, not errors.
    expected = liftoff.sweep(F[:5], PHI, method="cvode", rtol=1e-300, atol=1e-300, progress=False)
    table = liftoff.sweep(F[:5], PHI, method="cvode", rtol=1e-300, atol=1e-300, progress=False, client=client,
                          task_size=37)
    same_frames(table, expected)
    assert (table["status"] == "solver_failure").sum() == len(table) == 200
    assert len(table.attrs["messages"]) == 200 and table.attrs["messages"][199].startswith("CV_TOO_MUCH_ACC")


def test_sweep_chunks_on_the_cluster_yield_the_same_chunks(client):
    expected = list(liftoff.sweep_chunks(F, PHI, method="exact", progress=False, chunk_size=350))
    chunks = list(liftoff.sweep_chunks(F, PHI, method="exact", progress=False, chunk_size=350, client=client,
                                       task_size=100))
    assert len(chunks) == len(expected) == 4
    for chunk, want in zip(chunks, expected):
        same_frames(chunk, want)


def test_waveform_batches_on_the_cluster(client):
    waves = [liftoff.Waveform.harmonics(8.0 + 0.25 * i, [0.004, 0.001], [1.5, 0.3 * i]) for i in range(23)]
    expected = liftoff.sweep(waveform=waves, robot=ROBOTS, progress=False)
    same_frames(liftoff.sweep(waveform=waves, robot=ROBOTS, progress=False, client=client, task_size=10), expected)


def test_client_auto_takes_the_default_client(client):
    with pytest.raises(ValueError, match="client = 'auto': no Dask client is running"):
        liftoff.sweep(F[:2], PHI[:2], method="exact", progress=False, client="auto")
    with distributed.Client(client.scheduler.address) as default:  # set as the default client
        assert distributed.default_client() is default
        same_frames(liftoff.sweep(F, PHI, method="exact", progress=False, client="auto"),
                    liftoff.sweep(F, PHI, method="exact", progress=False))


# --- the store, written by the workers ------------------------------------------------------------


def test_store_on_the_cluster_is_read_by_liftoff_pandas_and_dask(client, tmp_path):
    out = tmp_path / "grid.parquet"
    report = write_sweep(out, F, PHI, robot=ROBOTS, method="cvode", chunk_size=500, progress=False, client=client)
    assert (report.parts, report.computed, report.skipped) == (5, 5, 0)
    assert len(parts(out)) == 5 and not [p.name for p in out.iterdir() if p.name.startswith(".")]
    expected = liftoff.sweep(F, PHI, robot=ROBOTS, method="cvode", progress=False)
    assert_identical(read_sweep(out), expected)
    assert_identical(pd.read_parquet(out), expected)
    table = dd.read_parquet(str(out)).compute().sort_index()
    assert_identical(table, expected)


def test_a_waveform_store_on_the_cluster(client, tmp_path):
    waves = [liftoff.Waveform.harmonics(8.0 + 0.25 * i, [0.004, 0.001], [1.5, 0.3 * i]) for i in range(23)]
    out = tmp_path / "waves.parquet"
    # Parts of 10 rows span the two robots' runs of 23 waveforms.
    report = write_sweep(out, waveform=waves, robot=ROBOTS, chunk_size=10, progress=False, client=client)
    assert (report.parts, report.computed) == (5, 5)
    pd.testing.assert_frame_equal(read_sweep(out), liftoff.sweep(waveform=waves, robot=ROBOTS, progress=False),
                                  check_exact=True)


def test_substrates_travel_to_the_workers(client, tmp_path):
    """Robots are pickled with their substrates: robots x substrates on the cluster, rows and store."""
    substrates = [liftoff.Substrate.compliant(m_s=1.2, k_s=5800.0, zeta_s=0.05), liftoff.Substrate.granular(k_g=1500)]
    grid = dict(robot=ROBOTS, substrate=substrates, progress=False)
    expected = liftoff.sweep(F[::6], PHI[::8], **grid)
    assert list(expected.columns[4:6]) == ["robot", "substrate"] and len(expected) == 100
    same_frames(liftoff.sweep(F[::6], PHI[::8], client=client, task_size=7, **grid), expected)
    out = tmp_path / "substrates.parquet"
    write_sweep(out, F[::6], PHI[::8], chunk_size=30, client=client, **grid)
    assert_identical(read_sweep(out), expected)


def test_resume_keeps_the_parts_whoever_wrote_them(client, tmp_path):
    out = tmp_path / "grid.parquet"
    expected = liftoff.sweep(F, PHI, method="exact", progress=False)
    write_sweep(out, F, PHI, method="exact", chunk_size=100, progress=False)  # written here: 12 parts
    for name in parts(out)[3:9]:
        (out / name).unlink()
    report = write_sweep(out, F, PHI, method="exact", progress=False, resume=True, client=client)
    assert (report.parts, report.skipped, report.computed) == (12, 6, 6)
    assert_identical(read_sweep(out), expected)
    # And the other way: parts the workers wrote are kept by a resume on this machine alone.
    for name in parts(out)[:2]:
        (out / name).unlink()
    report = write_sweep(out, F, PHI, method="exact", progress=False, resume=True)
    assert (report.skipped, report.computed) == (10, 2)
    assert_identical(read_sweep(out), expected)


def test_the_store_keeps_failed_cases_and_their_messages(client, tmp_path):
    out = tmp_path / "failed.parquet"
    write_sweep(out, F[:5], PHI, method="cvode", rtol=1e-300, atol=1e-300, chunk_size=64, progress=False,
                client=client)
    expected = liftoff.sweep(F[:5], PHI, method="cvode", rtol=1e-300, atol=1e-300, progress=False)
    table = read_sweep(out)
    assert_identical(table, expected)
    assert table.attrs["messages"] == expected.attrs["messages"] and len(expected.attrs["messages"]) == 200


def test_the_grid_goes_to_the_cluster_once_not_once_a_task(client, tmp_path, monkeypatch):
    import pickle

    sizes = []
    submit = client.submit

    def recording(function, *args, **kwargs):
        sizes.append(len(pickle.dumps(args)))
        return submit(function, *args, **kwargs)

    monkeypatch.setattr(client, "submit", recording)
    frequencies = np.linspace(4.0, 20.0, 20_000)  # 160 kB of grid values, 400 kB with the manifest's copy
    write_sweep(tmp_path / "wide.parquet", frequencies, 1.0, method="exact", chunk_size=2000, progress=False,
                client=client)
    liftoff.sweep(frequencies, 1.0, method="exact", progress=False, client=client, task_size=2000)
    # Per sweep: the manifest and the grid once each (store), the grid once (sweep), then 10 small tasks each.
    big = [size for size in sizes if size > 100_000]
    assert len(sizes) == 3 + 20 and len(big) == 3, sizes
    assert max(size for size in sizes if size <= 100_000) < 5_000, sizes


def test_a_worker_that_cannot_see_the_directory_says_so(client, tmp_path):
    missing = tmp_path / "not-shared.parquet"
    manifest = {"parts": 1, "chunk_size": 10, "total": 10}
    future = client.submit(_write_part_task, str(missing), manifest, "0" * 32, 0, None, {"threads": None},
                           _core.__version__, pure=False)
    with pytest.raises(FileNotFoundError, match="no sweep dataset there as Dask worker .* sees it"):
        future.result(timeout=60)  # a hang guard: the task fails at once


# --- bad input ------------------------------------------------------------------------------------


def test_bad_client_task_size_and_threads_are_refused(client):
    with pytest.raises(ValueError, match="client = 'cluster': must be a dask.distributed.Client"):
        liftoff.sweep(F, PHI, progress=False, client="cluster")
    with pytest.raises(TypeError, match="client = 3: must be a dask.distributed.Client"):
        write_sweep("never-written.parquet", F, PHI, progress=False, client=3)
    assert not Path("never-written.parquet").exists()
    with pytest.raises(ValueError, match="task_size = 0: must be >= 1"):
        liftoff.sweep(F, PHI, progress=False, client=client, task_size=0)
    with pytest.raises(TypeError, match="task_size = 2.5: must be a whole number"):
        liftoff.sweep(F, PHI, progress=False, client=client, task_size=2.5)
    with pytest.raises(ValueError, match=r"threads = 2: more than the 1 thread of Dask worker tcp://"):
        liftoff.sweep(F, PHI, progress=False, client=client, threads=2)
    with pytest.raises(liftoff.InvalidArgument, match="method"):
        liftoff.sweep(F, PHI, progress=False, client=client, method="rk4")
    # threads=0: every thread of the worker, here its one.
    same_frames(liftoff.sweep(F, PHI, method="exact", progress=False, client=client, threads=0),
                liftoff.sweep(F, PHI, method="exact", progress=False))


def test_a_worker_with_another_liftoff_version_is_refused(client):
    def set_version(version):
        _core.__version__ = version
        return version

    client.run(set_version, "0.0.1-other")
    try:
        mine = _core.__version__.replace(".", r"\.")
        with pytest.raises(VersionMismatch, match=rf"runs liftoff 0\.0\.1-other, the client liftoff {mine}"):
            liftoff.sweep(F, PHI, method="exact", progress=False, client=client)
    finally:
        client.run(set_version, _core.__version__)
    # A worker that joins after the check: each task checks the version too.
    args = dict(frequency=F, phase=PHI, amplitude=np.array([0.004]), cycles=np.array([1.0]), robots=None)
    future = client.submit(_run_range, args, dict(method="exact", rtol=None, atol=None), None, 0, 10, "9.9.9",
                           pure=False)
    with pytest.raises(VersionMismatch, match=rf"runs liftoff {_core.__version__}, the client liftoff 9\.9\.9"):
        future.result(timeout=60)  # a hang guard: the task fails at once


def test_a_grid_too_large_for_the_clients_memory_is_refused(client):
    with pytest.raises(ValueError, match=r"cases = 1000000000000: their rows need .* write them to a store"):
        liftoff.sweep(np.linspace(1, 2, 10**6), np.linspace(0, 1, 10**6), progress=False, client=client)
    assert not client.processing() or not any(client.processing().values())


def test_import_liftoff_without_dask():
    script = textwrap.dedent("""
        import sys
        sys.modules["dask"] = sys.modules["distributed"] = None  # as if not installed
        import liftoff
        table = liftoff.sweep([10.0, 12.0], [0.0, 1.0], method="exact", progress=False)
        loaded = [m for m, module in sys.modules.items()
                  if module is not None and m.split(".")[0] in ("dask", "distributed")]
        assert len(table) == 4 and not loaded, loaded
        try:
            liftoff.sweep([10.0], [0.0], progress=False, client="auto")
        except ImportError as error:
            print(error)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "client = 'auto': needs Dask (distributed is missing): pip install 'liftoff[dask]'"


# --- faults ---------------------------------------------------------------------------------------

# 1600 cases of ten drive cycles (about 1 ms each on CVODE): parts of 400 take about 0.5 s each.
SLOW = dict(frequency=np.linspace(4.0, 20.0, 16), phase=np.linspace(0.0, 6.2, 100), cycles=10.0, method="cvode")


@pytest.fixture(scope="module")
def slow_expected():
    return liftoff.sweep(**SLOW, threads=2, progress=False)


def executing(dask_worker) -> list:
    return [ts.key for ts in dask_worker.state.executing]


def test_a_worker_killed_mid_task_loses_no_case_and_doubles_none(tmp_path, slow_expected):
    out = tmp_path / "killed.parquet"
    with local_cluster() as cluster, distributed.Client(cluster, set_as_default=False) as client:
        pids = client.run(os.getpid)
        errors = []

        def run():
            try:
                write_sweep(out, **SLOW, chunk_size=400, progress=False, client=client)
            except BaseException as error:  # reported by the assertions below
                errors.append(error)

        sweep = threading.Thread(target=run)
        sweep.start()
        victim = key = None
        deadline = time.monotonic() + 60  # a hang guard only: the first task starts within a second or two
        while victim is None and time.monotonic() < deadline and sweep.is_alive():
            for address, keys in client.run(executing).items():
                if keys:
                    victim, key = address, keys[0]
                    break
            else:
                time.sleep(0.01)
        assert victim is not None, f"no task was seen running: {errors}"
        os.kill(pids[victim], signal.SIGKILL)
        sweep.join(timeout=120)  # a hang guard: the rest takes a few seconds
        assert not sweep.is_alive() and not errors, errors
        # The scheduler sent the killed task to a worker twice: the lost run and its rerun.
        story = client.story(key)
        runs = [entry for entry in story if entry[0] == "scheduler" and entry[3] == "processing"]
        assert len(runs) == 2, story
        client.wait_for_workers(2, timeout=60)  # the Nanny restarted the killed worker (a hang guard)
        assert pids[victim] not in client.run(os.getpid).values()
    assert len(parts(out)) == 4 and not [p.name for p in out.iterdir() if p.name.startswith(".")]
    table = read_sweep(out)
    assert table.index.is_unique and len(table) == 1600
    assert_identical(table, slow_expected)


def test_a_client_killed_mid_sweep_then_resume_finishes_the_job(tmp_path, slow_expected):
    psutil = pytest.importorskip("psutil")  # a dependency of distributed
    out = tmp_path / "client.parquet"
    grid = ["--frequency", "4:20:16", "--phase", "0:6.2:100", "--cycles", "10", "--method", "cvode"]
    command = [sys.executable, "-m", "liftoff", "sweep", *grid, "--out", str(out), "--chunk", "100", "--quiet",
               "--dask", "local:2"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 90  # a hang guard: the cluster starts and 2 parts finish in a few seconds
        while (not out.is_dir() or len(parts(out)) < 2) and process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        assert process.poll() is None, "the sweep ended before it could be killed: " + process.stderr.read().decode()
        children = psutil.Process(process.pid).children(recursive=True)  # the LocalCluster's processes
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=10)  # a hang guard: a killed process is reaped in milliseconds
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        process.stderr.close()
    assert process.returncode == -signal.SIGKILL and len(children) >= 2
    # The workers notice their lost parent and exit by themselves (a hang guard of 60 s).
    _, alive = psutil.wait_procs(children, timeout=60)
    assert not alive, alive
    written = len(parts(out))
    assert 2 <= written < 16, written
    done = subprocess.run(command + ["--resume"], capture_output=True, text=True, timeout=120)  # a hang guard
    assert done.returncode == 0, done.stderr
    assert f"{written} kept" in done.stderr
    assert len(parts(out)) == 16 and not [p.name for p in out.iterdir() if p.name.startswith(".")]
    assert json.loads((out / MANIFEST).read_text())["parts"] == 16
    assert_identical(read_sweep(out), slow_expected)


# --- the command line -----------------------------------------------------------------------------


def cli(*argv, timeout=120):
    return subprocess.run([sys.executable, "-m", "liftoff", "sweep", *argv], capture_output=True, text=True,
                          timeout=timeout)  # a hang guard


def one_line_error(done) -> str:
    assert done.returncode == 2, done.stderr
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("liftoff sweep: error: ") and "Traceback" not in done.stderr
    return last


def test_cli_an_unreachable_scheduler_fails_naming_it(tmp_path):
    import socket

    with socket.socket() as probe:  # a port that was free a moment ago: nothing listens there
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    done = cli("--frequency", "10", "--phase", "0", "--out", str(tmp_path / "x.parquet"), "--dask", address,
               timeout=60)  # a hang guard: the connection gives up after CONNECT_TIMEOUT (5 s)
    assert f"--dask {address}: no Dask scheduler answered there within 5 s" in one_line_error(done)
    assert not (tmp_path / "x.parquet").exists()


def test_cli_bad_dask_threads_and_memory_are_one_line(client, tmp_path):
    address = client.scheduler.address
    small = ["--frequency", "10", "--phase", "0", "--out", str(tmp_path / "x.parquet")]
    assert "argument --dask: 'local:x': give a scheduler address" in one_line_error(cli(*small, "--dask", "local:x"))
    assert "'local:0': local:N needs N >= 1" in one_line_error(cli(*small, "--dask", "local:0"))
    message = one_line_error(cli(*small, "--dask", address, "--threads", "3"))
    assert "threads = 3: more than the 1 thread of Dask worker tcp://" in message
    huge = ["--frequency", "1:2:1000000", "--phase", "0:1:1000000", "--out", str(tmp_path / "x.csv")]
    message = one_line_error(cli(*huge, "--dask", address))
    assert "cases = 1000000000000: their rows need" in message and "write them to a store" in message
    assert not (tmp_path / "x.parquet").exists() and not (tmp_path / "x.csv").exists()


def test_cli_csv_and_store_on_a_running_scheduler(client, tmp_path):
    address = client.scheduler.address
    grid = ["--frequency", "4:20:30", "--phase", "0:6:40", "--method", "exact", "--quiet", "--dask", address]
    done = cli(*grid, "--out", str(tmp_path / "x.csv"))
    assert done.returncode == 0, done.stderr
    done = cli(*grid, "--out", str(tmp_path / "x.parquet"), "--chunk", "300")
    assert done.returncode == 0, done.stderr
    assert "1200 cases" in done.stderr and "4 parts: 4 computed" in done.stderr
    expected = liftoff.sweep(np.linspace(4, 20, 30), np.linspace(0, 6, 40), method="exact", progress=False)
    assert_identical(read_sweep(tmp_path / "x.parquet"), expected)
    csv = pd.read_csv(tmp_path / "x.csv", index_col="case")
    np.testing.assert_array_equal(csv["h_max"].to_numpy(), expected["h_max"].to_numpy())


def test_optimize_evaluates_its_populations_on_the_cluster(client):
    # The same seed gives the same search with client= as on the thread pool: every population's
    # columns come back bit for bit.
    limits = liftoff.ActuatorLimits(stroke=(-4e-3, 4e-3))
    local = liftoff.optimize("height", "sine", limits=limits, budget=120, seed=3, progress=False, threads=1)
    remote = liftoff.optimize("height", "sine", limits=limits, budget=120, seed=3, progress=False, client=client)
    assert remote.evaluations == local.evaluations
    pd.testing.assert_frame_equal(remote.history, local.history, check_exact=True)
    assert remote.waveform.to_dict() == local.waveform.to_dict()
    with pytest.raises(TypeError, match="client"):
        liftoff.optimize("height", "sine", limits=limits, budget=120, progress=False, client=42)
