"""Sweeps written as a Parquet dataset directory, chunk by chunk, that a killed run can resume.

Layout of ``FILE.parquet/``::

    _manifest.json          the sweep: grid values, method, tolerances, robots (with their substrates),
                            chunk size, case count
    part-00000.parquet      cases [0, chunk_size)
    part-00001.parquet      cases [chunk_size, 2 chunk_size), ...

Every file is written under a temporary name starting with ``.`` in the same directory, flushed
and fsynced, then renamed over its final name (``os.replace``), so a part either exists whole or
not at all; a kill leaves at most a temporary file, which resuming deletes. The manifest's name
starts with ``_`` and temporary names with ``.``, which pyarrow skips, so
``pandas.read_parquet(FILE.parquet)`` reads the parts alone. Each part records the range of cases
it holds and a digest of the manifest in its Parquet metadata, so a part of another sweep, a
truncated part or one with the wrong rows is never taken as complete: resuming redoes it.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import secrets
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Union

import numpy as np
import pandas as pd

from . import _core
from .sweep import RESULT_COLUMNS, ArrayLike, _arguments, _frame, _Layout, _Progress, _robot_axes, _threads, _waveforms

__all__ = [
    "DEFAULT_CHUNK",
    "FORMAT",
    "FORMAT_VERSION",
    "MANIFEST",
    "DatasetMismatch",
    "IncompleteSweep",
    "WriteReport",
    "is_dataset",
    "read_manifest",
    "read_sweep",
    "write_sweep",
]

FORMAT = "liftoff-sweep-dataset"
"""The manifest's `format` field, which marks a directory as a liftoff sweep dataset."""
# 2: peak_power in the centre-of-mass frame, peak_power_lab added; 3: the motor's columns; 4: the substrate's
# columns (z_max, substrate_work, platform_peak), a substrate column when several are swept, and each
# robot's substrate in the manifest
FORMAT_VERSION = 4
"""The version of the dataset layout this liftoff writes and reads."""
MANIFEST = "_manifest.json"
"""The manifest's file name inside the dataset directory."""
DEFAULT_CHUNK = 50_000
"""Cases per part file when write_sweep (or `liftoff sweep --out FILE.parquet`) is not told."""
_PART_KEY = b"liftoff.part"
_MESSAGES_KEY = b"liftoff.messages"
_PART_RE = re.compile(r"^part-(\d+)\.parquet$")
_TEMP_RE = re.compile(r"^\.(part-\d+\.parquet|_manifest\.json)\.tmp-")

PathLike = Union[str, os.PathLike]


class DatasetMismatch(ValueError):
    """The directory holds a different sweep (or no sweep at all) than the one asked to resume."""


class IncompleteSweep(ValueError):
    """A dataset that misses parts (the sweep was stopped before it finished)."""


@dataclass
class WriteReport:
    """What write_sweep did: cases in the grid, parts in all, parts computed now and found complete."""

    path: Path
    """The dataset directory."""
    total: int
    """Cases in the grid."""
    parts: int
    """Part files in all."""
    computed: int
    """Parts computed by this call (the redone ones included)."""
    skipped: int
    """Complete parts found on disk and kept (resume only)."""
    redone: int  # parts found on disk but not complete (truncated, foreign, ...) and written again
    """Parts found on disk but not complete (truncated, foreign, ...) and written again."""


# --- the manifest -------------------------------------------------------------------------------


def _robot_record(robot: Any) -> dict:
    record: dict = {name: float(getattr(robot, name)) for name in ("m_a", "m_p", "k", "zeta", "c", "g", "e")}
    record["substrate"] = robot.substrate.to_dict()
    return record


class _GridCases:
    """A sweep of the sine over frequency x phase x amplitude x cycles (x robots x substrates)."""

    def __init__(self, frequency, phase, amplitude, cycles, robot, substrate=None) -> None:
        self.args, self.layout = _arguments(frequency, phase, amplitude, cycles, robot, substrate)
        self.robots = self.args["robots"]
        self.total = _core.grid_size(len(self.args["frequency"]), len(self.args["phase"]), len(self.args["amplitude"]),
                                     len(self.args["cycles"]), len(self.robots or []))
        self.inputs = ("frequency", "phase", "amplitude", "cycles")

    def record(self) -> dict:
        return {"grid": {name: [float(v) for v in self.args[name]] for name in self.inputs}, "waveforms": None}

    def validate(self, **solver) -> None:
        _core._sweep(**self.args, first=0, count=0, **solver)

    def compute(self, first: int, count: int, **solver) -> pd.DataFrame:
        columns = _core._sweep(**self.args, first=first, count=count, **solver)
        if columns["cancelled"] or not np.all(columns["done"]):
            raise KeyboardInterrupt  # never write a part with cases missing
        return _frame(columns, self.layout)


class _WaveformCases:
    """A sweep of waveforms x robots x substrates (robot slowest), as liftoff.sweep(waveform=...)."""

    def __init__(self, waveform, robot, substrate=None) -> None:
        self.waves = _waveforms(waveform)
        self.robots, self.layout = _robot_axes(robot, substrate)
        self.total = len(self.waves) * (len(self.robots) if self.robots else 1)
        self.inputs = ("waveform",)

    def record(self) -> dict:
        return {"grid": None, "waveforms": [w.to_dict() for w in self.waves]}

    def validate(self, **solver) -> None:
        self.compute(0, 1, **solver)  # its first case: the waveforms are valid once built

    def compute(self, first: int, count: int, progress=None, **solver) -> pd.DataFrame:
        # The range may span several robots: one batch per robot's run of waveforms, with the
        # waveform and robot columns and the messages' keys made the sweep's own.
        n = len(self.waves)
        robots = self.robots or [None]
        pieces, messages, done = [], {}, 0
        for case in range(first, first + count):
            if case == first or case % n == 0:
                r, a = divmod(case, n)
                b = min(n, a + first + count - case)
                columns = _core._batch(self.waves[a:b], robots=None if robots[r] is None else [robots[r]],
                                       progress=None if progress is None else _offset(progress, done, count), **solver)
                columns["waveform"] = columns["waveform"] + a
                columns["robot"] = np.full(b - a, r, dtype=np.int32)
                messages.update({case + int(k): v for k, v in columns["messages"].items()})
                if columns["cancelled"]:
                    raise KeyboardInterrupt  # never write a part with cases missing
                pieces.append(columns)
                done += b - a
        merged = {name: np.concatenate([p[name] for p in pieces]) for name in pieces[0]
                  if isinstance(pieces[0][name], np.ndarray)}
        merged.update(first=first, messages=messages, cancelled=False)
        return _frame(merged, self.layout, inputs=self.inputs)


def _offset(progress: Callable, done: int, total: int) -> Callable:
    """A batch's progress callback as part of a range of `total` cases, `done` of them before it."""
    return lambda count, _: progress(done + count, total)


def _manifest(cases: Any, method: str, rtol: Optional[float], atol: Optional[float], chunk_size: int) -> dict:
    """The manifest of a sweep: everything that decides its rows, plus the chunking."""
    robots = cases.robots
    return {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        **cases.record(),
        "robots": None if robots is None else [_robot_record(r) for r in robots],
        "method": str(method),
        "rtol": None if rtol is None else float(rtol),
        "atol": None if atol is None else float(atol),
        "chunk_size": int(chunk_size),
        "total": int(cases.total),
        "parts": -(-int(cases.total) // int(chunk_size)),
        "columns": _columns(cases.layout, cases.inputs),
    }


def _digest(manifest: dict) -> str:
    """A digest of a manifest's identity (not of informational fields like the library version)."""
    identity = {k: v for k, v in manifest.items() if k != "liftoff_version"}
    return hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:32]


def _columns(layout: _Layout, inputs: tuple = ("frequency", "phase", "amplitude", "cycles")) -> list:
    return list(inputs) + layout.columns() + list(RESULT_COLUMNS)


def _differences(found: dict, wanted: dict) -> list:
    """Human-readable names of the fields in which two manifests differ (derived fields only if alone)."""
    out, derived = [], []
    for key in sorted(set(found) | set(wanted)):
        if key == "liftoff_version":
            continue
        a, b = found.get(key), wanted.get(key)
        if key == "grid" and isinstance(a, dict) and isinstance(b, dict):
            for name in ("frequency", "phase", "amplitude", "cycles"):
                x, y = a.get(name), b.get(name)
                if x != y:
                    n = len(x) if isinstance(x, list) else "?"
                    out.append(f"{name}: {n} values there, {len(y)} asked" if n != len(y)
                               else f"{name}: other values")
        elif a != b:
            if key in ("total", "parts", "columns"):
                derived.append(key)
            elif key == "robots":
                out.append("robot or substrate")
            elif key == "waveforms" and isinstance(a, list) and isinstance(b, list):
                out.append(f"waveforms: {len(a)} there, {len(b)} asked" if len(a) != len(b) else "waveforms: other values")
            else:
                out.append(f"{key}: {a!r} there, {b!r} asked")
    return out or derived


def read_manifest(path: PathLike) -> dict:
    """The manifest of a dataset directory; DatasetMismatch if it is missing or unreadable."""
    file = Path(path) / MANIFEST
    try:
        manifest = json.loads(file.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DatasetMismatch(f"{path}: not a liftoff sweep dataset (no {MANIFEST})") from None
    except (OSError, ValueError) as error:
        raise DatasetMismatch(f"{path}: unreadable {MANIFEST} ({error})") from None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise DatasetMismatch(f"{path}: {MANIFEST} is not a liftoff sweep manifest")
    if manifest.get("version") != FORMAT_VERSION:
        raise DatasetMismatch(f"{path}: sweep dataset format version {manifest.get('version')!r}; "
                              f"this liftoff reads version {FORMAT_VERSION}")
    return manifest


def is_dataset(path: PathLike) -> bool:
    """True if `path` is a directory with a liftoff sweep manifest."""
    return (Path(path) / MANIFEST).is_file()


# --- atomic files -------------------------------------------------------------------------------


def _fsync_directory(directory: Path) -> None:
    if os.name != "posix":
        return
    fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _atomic_write(final: Path, write: Callable[[Any], None]) -> None:
    """Calls write(binary file) on a temporary file beside `final`, fsyncs it, renames it over `final`."""
    # The pid and a random token: writers on several machines (Dask workers) may share the pid.
    temp = final.with_name(f".{final.name}.tmp-{os.getpid()}-{secrets.token_hex(4)}")
    try:
        with open(temp, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temp, final)
    except BaseException:
        try:
            temp.unlink()
        except OSError:
            pass
        raise
    _fsync_directory(final.parent)


def _write_manifest(directory: Path, manifest: dict) -> None:
    text = json.dumps(manifest, indent=1, allow_nan=False) + "\n"
    _atomic_write(directory / MANIFEST, lambda handle: handle.write(text.encode("utf-8")))


# --- parts --------------------------------------------------------------------------------------


def _part_name(index: int, parts: int) -> str:
    """part-00000.parquet ...; wider numbers for more parts, so that names sort in grid order."""
    return f"part-{index:0{max(5, len(str(max(parts - 1, 0))))}d}.parquet"


def _part_range(manifest: dict, index: int) -> tuple:
    first = index * manifest["chunk_size"]
    return first, min(manifest["chunk_size"], manifest["total"] - first)


def _write_part(directory: Path, manifest: dict, digest: str, index: int, frame: pd.DataFrame) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    first, count = _part_range(manifest, index)
    messages = {str(k): v for k, v in frame.attrs.get("messages", {}).items()}
    frame = frame.copy(deep=False)
    frame.attrs = {}
    table = pa.Table.from_pandas(frame, preserve_index=True)
    record = {"index": index, "first": first, "count": count, "sweep": digest}
    metadata = dict(table.schema.metadata or {})
    metadata[_PART_KEY] = json.dumps(record).encode()
    metadata[_MESSAGES_KEY] = json.dumps(messages).encode()
    table = table.replace_schema_metadata(metadata)
    _atomic_write(directory / _part_name(index, manifest["parts"]), lambda handle: pq.write_table(table, handle))


def _check_part(file: Path, manifest: dict, digest: str, index: int) -> Optional[str]:
    """None if `file` is part `index` of this sweep, complete; else why not.

    Reads the Parquet footer (row count, schema, the part's metadata) and the case column, whose
    values must be exactly this part's range of case indices.
    """
    import pyarrow.parquet as pq

    first, count = _part_range(manifest, index)
    try:
        with open(file, "rb") as handle:
            parquet = pq.ParquetFile(handle)
            if parquet.metadata.num_rows != count:
                return f"{parquet.metadata.num_rows} rows, expected {count}"
            schema = parquet.schema_arrow
            names = [n for n in schema.names if n != "case"]
            if names != manifest["columns"] or "case" not in schema.names:
                return "other columns"
            record = json.loads((schema.metadata or {}).get(_PART_KEY, b"null"))
            if record != {"index": index, "first": first, "count": count, "sweep": digest}:
                return "part of another sweep or another chunk"
            case = parquet.read(columns=["case"]).column("case").to_numpy()
    except Exception as error:  # a truncated or corrupt file: any error of the Parquet reader
        return f"unreadable ({type(error).__name__})"
    if len(case) != count or case[0] != first or case[-1] != first + count - 1 \
            or not np.array_equal(case, np.arange(first, first + count)):
        return "wrong case indices"
    return None


def _scan(directory: Path, manifest: dict) -> tuple:
    """(complete part indices, {index: why} of this sweep's parts that are not complete, stale files).

    Stale files are temporary files (a write cut short) and part files of another chunking.
    """
    digest = _digest(manifest)
    complete, broken, stale = [], {}, []
    names = {_part_name(i, manifest["parts"]): i for i in range(manifest["parts"])}
    for entry in sorted(os.listdir(directory)):
        if entry in names:
            reason = _check_part(directory / entry, manifest, digest, names[entry])
            if reason is None:
                complete.append(names[entry])
            else:
                broken[names[entry]] = reason
        elif _TEMP_RE.match(entry) or _PART_RE.match(entry):
            stale.append(directory / entry)
    return sorted(complete), broken, stale


def _remove(directory: Path, manifest: dict, broken: dict, stale: list) -> None:
    for file in stale:
        file.unlink(missing_ok=True)
    for index in broken:
        (directory / _part_name(index, manifest["parts"])).unlink(missing_ok=True)


def _prepare_fresh(directory: Path, manifest: dict) -> None:
    """An empty dataset directory with this manifest, replacing an earlier sweep there (not other files)."""
    if directory.is_file() or directory.is_symlink():
        directory.unlink()  # an earlier single-file output of the same name: overwritten, as before
    if directory.is_dir():
        ours = [e for e in os.listdir(directory) if e == MANIFEST or _PART_RE.match(e) or _TEMP_RE.match(e)]
        foreign = sorted(set(os.listdir(directory)) - set(ours))
        if foreign:
            raise DatasetMismatch(f"{directory}: exists and holds other files ({foreign[0]!r}, ...); "
                                  "give a new name or remove it")
        # The new manifest first: parts left over if this is killed carry the old digest and get redone.
        _write_manifest(directory, manifest)
        for entry in ours:
            if entry != MANIFEST:
                (directory / entry).unlink(missing_ok=True)
    else:
        directory.mkdir(parents=True)
        _write_manifest(directory, manifest)


# --- the public functions -----------------------------------------------------------------------


def write_sweep(
    path: PathLike,
    frequency: Optional[ArrayLike] = None,
    phase: Optional[ArrayLike] = None,
    amplitude: ArrayLike = 0.004,
    cycles: ArrayLike = 1,
    robot: Any = None,
    method: str = "auto",
    threads: Optional[int] = None,
    progress: bool = True,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    chunk_size: Optional[int] = None,
    resume: bool = False,
    waveform: Any = None,
    *,
    client: Any = None,
    substrate: Any = None,
) -> WriteReport:
    """Runs a sweep (arguments as liftoff.sweep) into the Parquet dataset directory `path`.

    The sweep is the sine's grid (frequency and phase given) or a list of waveforms (``waveform``,
    each run on every robot, robot slowest, as liftoff.sweep(waveform=...)); `substrate` (a
    Substrate or a list of them) is swept as in liftoff.sweep. Each chunk of
    `chunk_size` cases (default DEFAULT_CHUNK, or on resume the dataset's) is written as one part
    file as soon as it finishes, atomically. Without `resume`, an earlier sweep at `path` is
    replaced. With `resume`, the sweep at `path` must be this one (else DatasetMismatch, naming
    what differs); its complete parts are kept and the others computed. A missing `path` simply
    starts. Memory stays bounded by one chunk. Read the result with read_sweep.

    With ``client=`` (a dask.distributed.Client, or "auto") each part is one task on the Dask
    cluster, and the worker writes it into `path`, which the workers must see at the same path (a
    shared filesystem); the client writes only the manifest and holds no rows.
    """
    if client is not None:
        from .distributed import resolve_client, write_parts

        client = resolve_client(client, _threads(threads))  # checks its workers before anything is written
    if waveform is not None:
        if frequency is not None or phase is not None:
            raise TypeError("write_sweep(): give frequency and phase (a sine grid) or waveform, not both")
        cases: Any = _WaveformCases(waveform, robot, substrate)
    else:
        if frequency is None or phase is None:
            raise TypeError("write_sweep(): give frequency and phase (a sine grid), or waveform")
        cases = _GridCases(frequency, phase, amplitude, cycles, robot, substrate)
    directory = Path(path)
    total = cases.total
    threads = _threads(threads)
    solver = dict(method=method, threads=threads, rtol=rtol, atol=atol)
    existing = None
    if resume and directory.exists():
        if not directory.is_dir():
            raise DatasetMismatch(f"--resume: {directory} is a file, not a sweep dataset directory")
        try:
            existing = read_manifest(directory)
        except DatasetMismatch as error:
            raise DatasetMismatch(f"--resume: {error}") from None
    if chunk_size is None:
        chunk_size = existing["chunk_size"] if existing is not None else DEFAULT_CHUNK
    if int(chunk_size) <= 0:
        raise ValueError(f"chunk_size = {chunk_size}: must be positive")
    manifest = _manifest(cases, method, rtol, atol, int(chunk_size))
    if existing is not None:
        differences = _differences(existing, manifest)
        if differences:
            raise DatasetMismatch(f"--resume: {directory} holds another sweep ({'; '.join(differences)}); "
                                  "rerun without --resume to replace it")
        complete, broken, stale = _scan(directory, manifest)
        _remove(directory, manifest, broken, stale)
    else:
        manifest["liftoff_version"] = _core.__version__
        if total > 0:
            # Validates the arguments (method, tolerances, values) before anything on disk changes.
            cases.validate(**solver)
        _prepare_fresh(directory, manifest)
        complete, broken = [], {}
    digest = _digest(manifest)
    done = set(complete)
    todo = [i for i in range(manifest["parts"]) if i not in done]
    bar = _Progress(progress, total, "sweep")
    finished = sum(_part_range(manifest, i)[1] for i in done)
    try:
        if client is not None:  # the workers write the parts
            write_parts(client, directory, manifest, digest, todo, cases, solver, bar.callback(), finished, total)
        for index in todo if client is None else ():
            first, count = _part_range(manifest, index)
            bar.offset = finished
            frame = cases.compute(first, count, progress=bar.callback(), **solver)
            _write_part(directory, manifest, digest, index, frame)
            finished += count
    finally:
        bar.close()
    return WriteReport(directory, total, manifest["parts"], len(todo), len(complete), len(broken))


def read_sweep(path: PathLike, allow_partial: bool = False, columns: Optional[list] = None) -> pd.DataFrame:
    """The sweep in the dataset directory `path` as one DataFrame in grid order, as liftoff.sweep returns.

    IncompleteSweep if parts are missing or not complete (a sweep stopped early: finish it with
    ``liftoff sweep ... --resume``), unless `allow_partial`, which returns the complete parts'
    rows (attrs["complete"] says which). attrs["messages"] holds the solver messages of failed cases.
    `columns` reads only those columns.
    """
    import pyarrow.dataset as ds

    directory = Path(path)
    manifest = read_manifest(directory)
    digest = _digest(manifest)
    files, missing = [], []
    for index in range(manifest["parts"]):
        file = directory / _part_name(index, manifest["parts"])
        if file.is_file() and _check_part(file, manifest, digest, index) is None:
            files.append(file)
        else:
            missing.append(index)
    if missing and not allow_partial:
        first, count = _part_range(manifest, missing[0])
        raise IncompleteSweep(
            f"{directory}: incomplete sweep, {len(missing)} of {manifest['parts']} parts missing or not complete "
            f"(the first: {_part_name(missing[0], manifest['parts'])}, cases {first} to {first + count - 1}); "
            "finish it with 'liftoff sweep ... --resume', or pass allow_partial=True")
    schema_source = files[0] if files else None
    if schema_source is None:
        frame = pd.DataFrame({name: pd.Series(dtype=float) for name in manifest["columns"]},
                             index=pd.Index([], dtype=np.int64, name="case"))
    else:
        dataset = ds.dataset([str(f) for f in files], format="parquet")
        read = None if columns is None else list(dict.fromkeys(list(columns) + ["case"]))
        frame = dataset.to_table(columns=read).to_pandas()
        if "case" in frame.columns:
            frame = frame.set_index("case")
        frame = frame.sort_index(kind="stable")
    for name, categories in (("mode", _core.MODES), ("status", _core.STATUSES)):
        if name in frame.columns:
            column = frame[name]
            if isinstance(column.dtype, pd.CategoricalDtype):
                frame[name] = column.cat.set_categories(list(categories))
            else:
                frame[name] = pd.Categorical(column, categories=list(categories))
    if not missing and len(frame) == manifest["total"]:
        if not np.array_equal(frame.index.to_numpy(), np.arange(manifest["total"])):
            raise IncompleteSweep(f"{directory}: the parts' case indices are not the grid's")
        frame.index = pd.RangeIndex(manifest["total"], name="case")
    messages: dict = {}
    for file in files:
        import pyarrow.parquet as pq

        metadata = pq.read_schema(file).metadata or {}
        messages.update({int(k): v for k, v in json.loads(metadata.get(_MESSAGES_KEY, b"{}")).items()})
    frame.attrs["messages"] = messages
    frame.attrs["cancelled"] = False
    frame.attrs["complete"] = not missing
    return frame

