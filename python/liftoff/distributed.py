"""Sweeps on a Dask cluster (``dask.distributed``): the grid as tasks of contiguous case ranges.

Each task runs the C++ sweep over its range of cases on a worker; the rows come back (or, for a
store, are written by the workers into the dataset directory) and equal a run without a client
bit for bit, since every case is computed alone. One layer of threads: a task holds as many of
its worker's threads as it runs C++ threads (one by default), so a worker never runs more C++
threads than it was given. Dask's own scheduler, workers and deployment tools do the rest:
retries after a lost worker, placement, scaling. Dask is imported only here, and only when a
client is used, so ``import liftoff`` works without it (``pip install 'liftoff[dask]'``).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import threading
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

import numpy as np

from . import _core

__all__ = [
    "CONNECT_TIMEOUT",
    "MAX_TASK_SIZE",
    "MIN_TASK_SIZE",
    "VersionMismatch",
    "check_memory",
    "connect",
    "parse_spec",
    "resolve_client",
    "task_ranges",
    "task_size",
]

MIN_TASK_SIZE = 10_000
"""The fewest cases in a task by default (a task costs a few ms of Dask's own time)."""
MAX_TASK_SIZE = 100_000
"""The most cases in a task by default (bounds the memory of one task's rows, about 18 MB)."""
CONNECT_TIMEOUT = 5.0
"""Seconds that connect() waits for a scheduler to answer before giving up."""
_ROW_BYTES = _core.RESULT_BYTES_PER_CASE + 4 * 8 + 4 + 8  # results, inputs, robot, index
_LOCAL = re.compile(r"^local:(\d+)$")
_ADDRESS = re.compile(r"^([a-z][a-z0-9+]*://\S+|[\w.\-]+:\d+|\[[0-9a-fA-F:]+\]:\d+)$")


class VersionMismatch(ValueError):
    """A Dask worker runs another liftoff version than the client: its rows could differ."""


# --- the client -----------------------------------------------------------------------------------


def resolve_client(client: Any, threads: Any = False) -> Any:
    """The dask.distributed.Client that `client` names: a Client, or "auto" for the current default one.

    Given `threads` (None or a count), its workers are checked too: their liftoff version, and
    that each has at least `threads` threads.
    """
    try:
        import distributed
    except ImportError as error:
        raise ImportError(f"client = {client!r}: needs Dask ({error.name} is missing): "
                          "pip install 'liftoff[dask]'") from None

    if isinstance(client, str):
        if client != "auto":
            raise ValueError(f"client = {client!r}: must be a dask.distributed.Client, 'auto' or None")
        try:
            return distributed.default_client()
        except ValueError:
            raise ValueError("client = 'auto': no Dask client is running; start one with "
                             "dask.distributed.Client(...) or pass it as client=") from None
    if not isinstance(client, distributed.Client):
        raise TypeError(f"client = {client!r}: must be a dask.distributed.Client, 'auto' or None")
    if threads is not False:
        _plan(client, threads)
    return client


def parse_spec(spec: str) -> tuple:
    """("local", N) for ``local:N``, ("address", spec) for a scheduler address; ValueError otherwise."""
    local = _LOCAL.match(spec)
    if local is not None:
        if int(local.group(1)) < 1:
            raise ValueError(f"{spec!r}: local:N needs N >= 1 workers")
        return "local", int(local.group(1))
    if not _ADDRESS.match(spec):
        raise ValueError(f"{spec!r}: give a scheduler address, tcp://HOST:PORT, or local:N "
                         "(a LocalCluster of N workers on this machine)")
    return "address", spec


@contextlib.contextmanager
def connect(spec: str, timeout: float = CONNECT_TIMEOUT) -> Iterator[Any]:
    """A Client for ``local:N`` (a LocalCluster of N one-thread worker processes) or a scheduler address.

    An address is ``tcp://HOST:PORT`` (any Dask protocol) or ``HOST:PORT``; a scheduler that does
    not answer within `timeout` seconds raises ConnectionError naming the address. The client (and
    a LocalCluster) is closed on leaving the ``with`` block.
    """
    import distributed

    kind, value = parse_spec(spec)
    if kind == "local":
        # Nanny processes (processes=True), so that a crashed worker is restarted; ":0" gives the
        # scheduler's HTTP server any free port instead of warning that 8787 is taken.
        with distributed.LocalCluster(n_workers=value, threads_per_worker=1, processes=True,
                                      dashboard_address=":0") as cluster, distributed.Client(cluster) as client:
            yield client
        return
    try:
        client = distributed.Client(spec, timeout=timeout)
    except (OSError, TimeoutError) as error:  # distributed raises OSError on a connect timeout
        detail = str(error).splitlines()[0] if str(error) else type(error).__name__
        why = "" if detail.startswith("Timed out") else f" ({detail})"
        raise ConnectionError(f"{spec}: no Dask scheduler answered there within {timeout:g} s{why}") from None
    with client:
        yield client


def _worker_version() -> str:
    return _core.__version__


def _check_version(version: str, where: str) -> None:
    if _core.__version__ != version:
        raise VersionMismatch(f"Dask worker {where} runs liftoff {_core.__version__}, the client liftoff {version}: "
                              "install the same liftoff on every machine")


def _worker_threads(threads: Optional[int]) -> int:
    """The C++ threads of one task on this worker: 1 by default, all the worker's for 0."""
    import distributed

    worker = distributed.get_worker()
    nthreads = worker.state.nthreads
    if threads is None:
        return 1
    if threads == 0:
        return nthreads
    if threads > nthreads:
        raise ValueError(f"threads = {threads}: more than the {nthreads} thread{'s' * (nthreads != 1)} of Dask worker "
                         f"{worker.address}")
    return threads


def _plan(client: Any, threads: Optional[int]) -> int:
    """Checks the workers now in the cluster (liftoff version, threads); returns their threads in all.

    Workers that join later are checked by the tasks themselves.
    """
    nthreads = client.nthreads()
    if threads is not None and threads > 0 and nthreads and threads > min(nthreads.values()):
        address = min(nthreads, key=nthreads.get)
        have = nthreads[address]
        raise ValueError(f"threads = {threads}: more than the {have} thread{'s' * (have != 1)} of Dask worker "
                         f"{address}; a task runs its C++ threads on one worker (leave threads unset: one per task)")
    versions = client.run(_worker_version) if nthreads else {}
    for address, version in sorted(versions.items()):
        if version != _core.__version__:
            raise VersionMismatch(f"Dask worker {address} runs liftoff {version}, the client liftoff "
                                  f"{_core.__version__}: install the same liftoff on every machine")
    return max(1, sum(nthreads.values()))


class _Cores:
    """The worker's threads shared by its liftoff tasks: a task of k C++ threads holds k of them."""

    def __init__(self) -> None:
        self._free: Optional[int] = None
        self._changed = threading.Condition()

    @contextlib.contextmanager
    def hold(self, count: int, total: int) -> Iterator[None]:
        with self._changed:
            if self._free is None:
                self._free = total
            self._changed.wait_for(lambda: self._free >= count)
            self._free -= count
        try:
            yield
        finally:
            with self._changed:
                self._free += count
                self._changed.notify_all()


_CORES = _Cores()


def _run_range(args: dict, solver: dict, threads: Optional[int], first: int, count: int, version: str) -> dict:
    """On a worker: the columns of cases [first, first + count), as _core._sweep returns them."""
    import distributed

    worker = distributed.get_worker()
    _check_version(version, worker.address)
    used = _worker_threads(threads)
    with _CORES.hold(used, worker.state.nthreads):
        columns = _core._sweep(**args, **solver, threads=used, first=first, count=count)
    _check_done(columns)
    return columns


def _check_done(columns: dict) -> None:
    """Every case ran (nothing cancels a task's C++ sweep; never return or write a part with holes)."""
    if columns["cancelled"] or not np.all(columns.pop("done")):
        raise RuntimeError(f"cases from {columns['first']}: the sweep was cancelled on the worker")


def _write_part_task(directory: str, manifest: dict, digest: str, index: int, cases: Any, solver: dict,
                     version: str) -> int:
    """On a worker: computes part `index` of the store and writes it atomically; returns its case count.

    `cases` is the store's description of its cases (a grid of sines or a list of waveforms) and
    `solver` its method, threads and tolerances. A part already complete there (written by a
    worker that was lost before it could report) is kept.
    """
    import distributed

    from .store import _check_part, _part_name, _part_range, _write_part

    worker = distributed.get_worker()
    _check_version(version, worker.address)
    folder = Path(directory)
    if not (folder / "_manifest.json").is_file():
        raise FileNotFoundError(f"{directory}: no sweep dataset there as Dask worker {worker.address} sees it; "
                                "the workers must share the client's filesystem at this path")
    first, count = _part_range(manifest, index)
    file = folder / _part_name(index, manifest["parts"])
    if file.is_file() and _check_part(file, manifest, digest, index) is None:
        return count
    used = _worker_threads(solver["threads"])
    with _CORES.hold(used, worker.state.nthreads):
        frame = cases.compute(first, count, **dict(solver, threads=used))
    _write_part(folder, manifest, digest, index, frame)
    return count


# --- the grid as tasks ----------------------------------------------------------------------------


def task_size(total: int, threads: int) -> int:
    """Cases per task by default: about 4 tasks per worker thread, within [MIN_TASK_SIZE, MAX_TASK_SIZE]."""
    return int(min(MAX_TASK_SIZE, max(MIN_TASK_SIZE, math.ceil(total / (4 * max(1, threads))))))


def task_ranges(first: int, count: int, size: int) -> list:
    """(first, count) of consecutive tasks covering cases [first, first + count), each at most `size` cases."""
    return [(start, min(size, first + count - start)) for start in range(first, first + count, size)]


def _size(value: Optional[int], name: str) -> Optional[int]:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} = {value!r}: must be a whole number")
    if value < 1:
        raise ValueError(f"{name} = {value}: must be >= 1")
    return int(value)


def check_memory(total: int, available: Optional[int] = None) -> None:
    """ValueError if the rows of `total` cases would not fit in the client's memory (MemAvailable)."""
    need = float(total) * _ROW_BYTES
    if available is None:
        available = _available_memory()
    if need > available:
        raise ValueError(f"cases = {total}: their rows need {need:.3g} bytes in the client's memory, more than the "
                         f"{available:.3g} bytes available; write them to a store instead "
                         "(liftoff.write_sweep or --out DIR.parquet), where the workers write the parts")


def _available_memory() -> int:
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 2**63 - 1


def _held(value: Any) -> Any:
    """On a worker: `value` itself, the result of the task that _share submits."""
    return value


def _share(client: Any, value: Any, name: str) -> Any:
    """A future of `value` for the tasks of one sweep to take as an argument.

    The grid's values (and the manifest, which repeats them) then travel and stay in the
    scheduler once, not once a task: a grid with an axis of 10^5 values in 200 tasks held about
    1 GB in the client's process otherwise. `value` is a task's argument, not scattered data, so
    a worker lost with its copy makes Dask compute it again like any task.
    """
    return client.submit(_held, value, pure=False, key=f"liftoff-{name}-{os.urandom(4).hex()}")


def _solver(method: str, rtol: Optional[float], atol: Optional[float]) -> dict:
    return dict(method=method, rtol=rtol, atol=atol)


def _cancel(client: Any, futures: list) -> None:
    """Cancels what is still pending (Ctrl-C, an error): nothing is left running for this sweep."""
    pending = [f for f in futures if not f.done()]
    if pending:
        client.cancel(pending)


def _drain(client: Any, futures: list, take: Callable[[Any, Any], int], update: Optional[Callable[[int, int], None]],
           total: int, done: int = 0) -> int:
    """Hands each task's (future, result) to `take` as it finishes (it returns the cases it held),
    follows the cases with `update(done, total)` and releases the result; cancels every task if
    anything goes wrong, Ctrl-C included. Returns the cases done."""
    import distributed

    try:
        for future, result in distributed.as_completed(futures, loop=client.loop, with_results=True):
            done += take(future, result)
            if update is not None:
                update(done, total)
            future.release()
    except BaseException:
        _cancel(client, futures)
        raise
    return done


def sweep_columns(client: Any, args: dict, total: int, method: str, threads: Optional[int],
                  rtol: Optional[float], atol: Optional[float], size: Optional[int],
                  update: Optional[Callable[[int, int], None]]) -> dict:
    """The columns of the whole grid, as _core._sweep returns them, computed as tasks on the cluster."""
    size = _size(size, "task_size")
    check_memory(total)
    solver = _solver(method, rtol, atol)
    _core._sweep(**args, **solver, threads=1, first=0, count=0)  # the arguments' checks, before any task
    ranges = task_ranges(0, total, size or task_size(total, _plan(client, threads)))
    grid = _share(client, args, "grid")
    futures = [client.submit(_run_range, grid, solver, threads, first, count, _core.__version__, pure=False,
                             key=f"liftoff-sweep-{first}-{os.urandom(4).hex()}")
               for first, count in ranges]
    out: dict = {}

    def take(_: Any, part: dict) -> int:
        if not out:
            out.update({k: np.empty(total, dtype=v.dtype) for k, v in part.items() if isinstance(v, np.ndarray)})
            out.update(messages={}, cancelled=False, first=0, size=part["size"])
        start = part["first"]
        n = len(part["h_max"])
        for key, array in out.items():
            if isinstance(array, np.ndarray):
                array[start:start + n] = part[key]
        out["messages"].update(part["messages"])
        return n

    _drain(client, futures, take, update, total)
    if not out:  # an empty grid: no task ran
        return _core._sweep(**args, **solver, threads=1, first=0, count=0)
    out["messages"] = dict(sorted(out["messages"].items()))
    return out


def sweep_chunk_columns(client: Any, args: dict, total: int, chunk: int, method: str, threads: Optional[int],
                        rtol: Optional[float], atol: Optional[float], size: Optional[int],
                        update: Optional[Callable[[int, int], None]]) -> Iterator[dict]:
    """Yields the grid's columns chunk by chunk in grid order, with about 2 tasks per worker thread in flight.

    Tasks are submitted only up to that many past the next one to yield, so the rows held on the
    client stay bounded by one chunk plus those tasks, however slow one task is.
    """
    import distributed

    size = _size(size, "task_size")
    solver = _solver(method, rtol, atol)
    _core._sweep(**args, **solver, threads=1, first=0, count=0)  # the arguments' checks, before any task
    workers = _plan(client, threads)
    size = size or task_size(total, workers)
    # Tasks never cross a chunk's end, so each chunk is the concatenation of whole tasks.
    ranges = [r for first in range(0, total, chunk) for r in task_ranges(first, min(chunk, total - first), size)]
    window = max(2, 2 * workers)
    grid = _share(client, args, "grid")
    running: dict = {}  # future key -> (task number, future)
    results: dict = {}  # task number -> columns, finished but not yet yielded
    finished = distributed.as_completed(loop=client.loop)  # loop: not the default client's
    submitted = done = 0
    try:
        task = 0  # the next task to yield
        for first in range(0, total, chunk):
            end = min(first + chunk, total)
            parts = []
            while task < len(ranges) and ranges[task][0] < end:
                while submitted < min(task + window, len(ranges)):
                    start, count = ranges[submitted]
                    future = client.submit(_run_range, grid, solver, threads, start, count, _core.__version__,
                                           pure=False, key=f"liftoff-sweep-{start}-{os.urandom(4).hex()}")
                    running[future.key] = (submitted, future)
                    finished.add(future)
                    submitted += 1
                while task not in results:
                    future = next(finished)
                    number, _ = running.pop(future.key)
                    results[number] = future.result()
                    future.release()
                    done += ranges[number][1]
                    if update is not None:
                        update(done, total)
                parts.append(results.pop(task))
                task += 1
            yield _concatenate(parts)
    except BaseException:  # GeneratorExit too: a consumer that stops early leaves nothing running
        _cancel(client, [future for _, future in running.values()])
        raise


def _run_batch(waves: list, robots: Optional[list], solver: dict, threads: Optional[int], version: str) -> dict:
    """On a worker: the columns of every robot on the waveforms `waves`, as _core._batch returns them."""
    import distributed

    worker = distributed.get_worker()
    _check_version(version, worker.address)
    used = _worker_threads(threads)
    with _CORES.hold(used, worker.state.nthreads):
        columns = _core._batch(waves, robots=robots, **solver, threads=used)
    _check_done(columns)
    return columns


def batch_columns(client: Any, waves: list, robots: Optional[list], method: str, threads: Optional[int],
                  rtol: Optional[float], atol: Optional[float], size: Optional[int],
                  update: Optional[Callable[[int, int], None]]) -> dict:
    """The columns of robots x waveforms (robot slowest), as _core._batch returns them, as tasks on the cluster.

    A task takes a slice of the waveforms for every robot, about `size` rows.
    """
    size = _size(size, "task_size")
    solver = _solver(method, rtol, atol)
    n_robots, n_waves = len(robots) if robots else 1, len(waves)
    total = n_robots * n_waves
    check_memory(total)
    _core._batch(waves[:1], robots=robots, **solver, threads=1)  # the arguments' checks, before any task
    per_task = max(1, (size or task_size(total, _plan(client, threads))) // n_robots)
    slices = task_ranges(0, n_waves, per_task)
    futures = [client.submit(_run_batch, waves[a:a + n], robots, solver, threads, _core.__version__, pure=False,
                             key=f"liftoff-batch-{a}-{os.urandom(4).hex()}") for a, n in slices]
    start_of = {future.key: a for future, (a, _) in zip(futures, slices)}
    out: dict = {}

    def take(future: Any, part: dict) -> int:
        if not out:
            out.update({k: np.empty(total, dtype=v.dtype) for k, v in part.items() if isinstance(v, np.ndarray)})
            out.update(messages={}, cancelled=False, first=0)
        a, n = start_of[future.key], len(part["waveform"]) // n_robots
        # Row r * n + j of the task is robot r, waveform a + j: row r * n_waves + a + j of the batch.
        rows = (np.arange(n_robots)[:, None] * n_waves + np.arange(a, a + n)[None, :]).ravel()
        for key, array in out.items():
            if isinstance(array, np.ndarray):
                array[rows] = part[key]
        out["messages"].update({int(rows[row]): text for row, text in part["messages"].items()})
        return len(rows)

    _drain(client, futures, take, update, total)
    index = np.arange(total)
    out["robot"] = (index // n_waves).astype(out["robot"].dtype)
    out["waveform"] = (index % n_waves).astype(out["waveform"].dtype)
    out["messages"] = dict(sorted(out["messages"].items()))
    return out


def _concatenate(parts: list) -> dict:
    """One columns dict from consecutive tasks' columns."""
    out = {k: (np.concatenate([p[k] for p in parts]) if isinstance(v, np.ndarray) else v) for k, v in parts[0].items()}
    messages: dict = {}
    for part in parts:
        messages.update(part["messages"])
    out["messages"] = messages
    out["first"] = parts[0]["first"]
    return out


def write_parts(client: Any, directory: Path, manifest: dict, digest: str, todo: list, cases: Any, solver: dict,
                update: Optional[Callable[[int, int], None]], done: int, total: int) -> None:
    """Has the workers compute and write the store's parts `todo` into `directory`, one task a part.

    `cases` and `solver` (method, threads, rtol, atol) are the store's; `done` cases are complete
    already, and `update(done, total)` follows the cases as parts finish. The workers were
    checked by resolve_client(client, threads) before anything was written. Temporary files that
    a lost worker left are removed once every part is written.
    """
    from .store import _TEMP_RE

    shared_manifest, shared_cases = _share(client, manifest, "manifest"), _share(client, cases, "cases")
    futures = [client.submit(_write_part_task, str(directory.resolve()), shared_manifest, digest, index, shared_cases,
                             solver, _core.__version__, pure=False,
                             key=f"liftoff-part-{index}-{digest[:8]}-{os.urandom(4).hex()}")
               for index in todo]
    _drain(client, futures, lambda _, count: count, update, total, done)
    for entry in os.listdir(directory):
        if _TEMP_RE.match(entry):
            (directory / entry).unlink(missing_ok=True)
