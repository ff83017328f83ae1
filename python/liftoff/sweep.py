"""Sweeps over grids of cases and the minimum lift-off amplitude, as pandas DataFrames.

The work runs in C++ on a thread pool with the GIL released; Ctrl-C stops it within about
0.1 s with ``KeyboardInterrupt``. Result columns arrive as numpy arrays moved out of C++.
"""

from __future__ import annotations

import operator
import sys
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Optional, Sequence, Union

import numpy as np
import pandas as pd

from . import _core

ArrayLike = Union[float, Sequence[float], np.ndarray]

__all__ = ["sweep", "sweep_chunks", "min_amplitude", "RESULT_COLUMNS"]

RESULT_COLUMNS = (
    "h_max",
    "n_flights",
    "mode",
    "t_first_liftoff",
    "t_liftoff",
    "v_takeoff",
    "flight_time",
    "h_tof",
    "peak_power",
    "peak_power_lab",
    "work",
    "peak_force",
    "peak_motor_power",
    "motor_work",
    "positive_work",
    "efficiency",
    "n_impulses",
    "z_max",
    "substrate_work",
    "platform_peak",
    "t_end",
    "status",
    "steps",
)
"""Result columns of a sweep, in MODEL.md's order, after the input columns (frequency, phase,
amplitude, cycles, then robot and substrate when several robots or substrates are swept)."""

# The categorical columns' dtypes, built once: from_codes with a ready dtype takes ~6 us, with a
# list of categories ~100 us, a visible share of a ~6 ms sweep.
_MODE_DTYPE = pd.CategoricalDtype(list(_core.MODES))
_STATUS_DTYPE = pd.CategoricalDtype(list(_core.STATUSES))


def _values(name: str, value: Any) -> np.ndarray:
    """A scalar or 1-d sequence as a float64 array; ValueError naming `name` otherwise."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise type(error)(f"{name} = {value!r}: must be a number or a 1-d array of numbers ({error})") from None
    if array.ndim == 0:
        array = array.reshape(1)
    if array.ndim != 1:
        raise ValueError(f"{name}: must be a scalar or a 1-d array, got shape {array.shape}")
    return np.ascontiguousarray(array)


def _items(value: Any, kind: type, name: str, expected: str) -> list:
    """One `kind` or a non-empty list of them, TypeError or ValueError naming `name` otherwise."""
    if isinstance(value, kind):
        return [value]
    try:
        items = list(value)
    except TypeError:
        raise TypeError(f"{name} = {value!r}: must be {expected}") from None
    if not items:
        raise ValueError(f"{name}: empty list; give at least one {kind.__name__}")
    for i, item in enumerate(items):
        if not isinstance(item, kind):
            raise TypeError(f"{name}[{i}] = {item!r}: must be a {kind.__name__}")
    return items


def _robots(robot: Any) -> Optional[list]:
    """None (the paper's robot), one Robot, or a list of Robots swept as the slowest axis."""
    return None if robot is None else _items(robot, _core.Robot, "robot", "None, a Robot or a list of Robots")


def _substrates(substrate: Any) -> Optional[list]:
    """None (each robot's own substrate), one Substrate, or a list of Substrates swept after the robots."""
    if substrate is None:
        return None
    return _items(substrate, _core.Substrate, "substrate", "None, a Substrate or a list of Substrates")


@dataclass(frozen=True)
class _Layout:
    """How the core's robot index of a sweep splits into robots x substrates (robot slowest)."""

    robots: int = 1
    substrates: int = 1

    def columns(self) -> list:
        """The input columns it adds: robot and substrate, each when several are swept."""
        return ["robot"] * (self.robots > 1) + ["substrate"] * (self.substrates > 1)

    def split(self, code: np.ndarray) -> dict:
        """The robot and substrate columns (as columns() names them) of the core's robot column."""
        out = {}
        if self.robots > 1:
            out["robot"] = code // self.substrates
        if self.substrates > 1:
            out["substrate"] = code % self.substrates
        return out


def _robot_axes(robot: Any, substrate: Any) -> tuple:
    """The core's robot list for robots x substrates (robot slowest; None: the paper's robot) and its _Layout."""
    robots, substrates = _robots(robot), _substrates(substrate)
    layout = _Layout(len(robots) if robots else 1, len(substrates) if substrates else 1)
    if substrates is not None:
        robots = [r.with_substrate(s) for r in (robots or [_core.Robot()]) for s in substrates]
    return robots, layout


def _threads(threads: Optional[int]) -> Optional[int]:
    if threads is None:
        return None
    try:
        count = operator.index(threads)  # an int (or numpy integer), not 1.5 or "4"
    except TypeError:
        raise TypeError(f"threads = {threads!r}: must be an integer or None") from None
    if not 0 <= count <= 2**31 - 1:
        raise ValueError(f"threads = {threads}: must be >= 0 and < 2**31 (None or 0: every hardware thread)")
    return count


class _Progress:
    """A tqdm bar in a terminal (hidden when progress=False or output is not a terminal)."""

    def __init__(self, enabled: bool, total: int, desc: str):
        self.bar = None
        if enabled and sys.stderr.isatty():
            from tqdm.auto import tqdm

            self.bar = tqdm(total=total, desc=desc, unit="case", smoothing=0.1)
        self.offset = 0

    def callback(self) -> Optional[Callable[[int, int], None]]:
        if self.bar is None:
            return None

        def update(done: int, total: int) -> None:
            self.bar.n = self.offset + done
            self.bar.refresh()

        return update

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


_GRID_INPUTS = ("frequency", "phase", "amplitude", "cycles")


def _frame(columns: dict, layout: _Layout, inputs: tuple = _GRID_INPUTS) -> pd.DataFrame:
    """The DataFrame of one sweep call: the `inputs` columns, robot and substrate for several, then RESULT_COLUMNS."""
    data = {name: columns[name] for name in inputs}
    if layout.columns():
        data.update(layout.split(columns["robot"]))
    for name in RESULT_COLUMNS:
        data[name] = columns[name]
    data["mode"] = pd.Categorical.from_codes(columns["mode"], dtype=_MODE_DTYPE)
    data["status"] = pd.Categorical.from_codes(columns["status"], dtype=_STATUS_DTYPE)
    first = columns["first"]
    frame = pd.DataFrame(data, index=pd.RangeIndex(first, first + len(columns["h_max"]), name="case"), copy=False)
    # Solver messages of failed cases only (grid index -> text), and cancellation state.
    frame.attrs["messages"] = dict(columns["messages"])
    frame.attrs["cancelled"] = bool(columns["cancelled"])
    return frame


def _arguments(frequency, phase, amplitude, cycles, robot, substrate=None) -> tuple:
    """The core's _sweep arguments of a grid, and the _Layout of its robots x substrates."""
    robots, layout = _robot_axes(robot, substrate)
    args = dict(
        frequency=_values("frequency", frequency),
        phase=_values("phase", phase),
        amplitude=_values("amplitude", amplitude),
        cycles=_values("cycles", cycles),
        robots=robots,
    )
    return args, layout


def sweep(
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
    *,
    waveform: Any = None,
    client: Any = None,
    task_size: Optional[int] = None,
    substrate: Any = None,
) -> pd.DataFrame:
    """Simulates every case of the outer product of the arguments, in parallel.

    Any argument may be a scalar or a 1-d array: frequency [Hz], phase [rad], amplitude [m],
    cycles N; `robot` is None (the paper's robot), a Robot, or a list of Robots; `substrate` is
    None (each robot's own), a Substrate, or a list of Substrates, each robot run on each. Rows
    are in grid order: robot slowest, then substrate, cycles, amplitude, frequency, and phase
    fastest. Columns: the inputs, ``robot`` and ``substrate`` (indices into the lists) when
    several are given, then RESULT_COLUMNS (``mode`` and ``status`` categorical). A grid whose
    results would not fit in memory raises ValueError: use sweep_chunks.

    With ``waveform=`` (a Waveform or a list of them) instead of frequency and phase, every robot
    runs every waveform on every substrate: one row per (robot, substrate, waveform), robot
    slowest, with the columns ``waveform`` (its index in the list), ``robot`` and ``substrate``
    for several, then RESULT_COLUMNS.

    With ``client=`` (a dask.distributed.Client, or "auto" for the current one) the grid runs on
    the Dask cluster as tasks of `task_size` cases (default: liftoff.distributed.task_size), the
    same rows bit for bit; `threads` is then the C++ threads of one task (default 1).
    """
    if waveform is not None:
        if frequency is not None or phase is not None:
            raise TypeError("sweep(): give either frequency and phase (a grid of sines) or waveform, not both")
        return _waveform_sweep(waveform, robot, substrate, method, threads, progress, rtol, atol, client, task_size)
    if frequency is None or phase is None:
        raise TypeError("sweep(): give frequency and phase (a grid of sines), or waveform")
    args, layout = _arguments(frequency, phase, amplitude, cycles, robot, substrate)
    total = _core.grid_size(
        len(args["frequency"]), len(args["phase"]), len(args["amplitude"]), len(args["cycles"]),
        len(args["robots"] or []),
    )
    if client is not None:
        from .distributed import resolve_client, sweep_columns

        client = resolve_client(client)
    bar = _Progress(progress, total, "sweep")
    try:
        if client is not None:
            columns = sweep_columns(client, args, total, method, _threads(threads), rtol, atol, task_size,
                                    bar.callback())
        else:
            columns = _core._sweep(
                **args, method=method, threads=_threads(threads), rtol=rtol, atol=atol, progress=bar.callback()
            )
    finally:
        bar.close()
    return _frame(columns, layout)


def _waveforms(waveform: Any) -> list:
    """One Waveform or a non-empty list of them."""
    return _items(waveform, _core.Waveform, "waveform", "a Waveform or a list of Waveforms")


def _waveform_sweep(waveform, robot, substrate, method, threads, progress, rtol, atol, client=None,
                    task_size=None) -> pd.DataFrame:
    waves = _waveforms(waveform)
    robots, layout = _robot_axes(robot, substrate)
    if client is not None:
        from .distributed import batch_columns, resolve_client

        client = resolve_client(client)
    bar = _Progress(progress, len(waves) * (len(robots) if robots else 1), "sweep")
    try:
        if client is not None:
            columns = batch_columns(client, waves, robots, method, _threads(threads), rtol, atol, task_size,
                                    bar.callback())
        else:
            columns = _core._batch(waves, robots=robots, method=method, threads=_threads(threads), rtol=rtol,
                                   atol=atol, progress=bar.callback())
    finally:
        bar.close()
    return _frame(columns, layout, inputs=("waveform",))


def sweep_chunks(
    frequency: ArrayLike,
    phase: ArrayLike,
    amplitude: ArrayLike = 0.004,
    cycles: ArrayLike = 1,
    robot: Any = None,
    method: str = "auto",
    threads: Optional[int] = None,
    progress: bool = True,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    chunk_size: int = 1_000_000,
    *,
    client: Any = None,
    task_size: Optional[int] = None,
    substrate: Any = None,
) -> Iterator[pd.DataFrame]:
    """Like sweep, but yields the grid as consecutive DataFrames of at most `chunk_size` rows.

    Memory stays bounded by one chunk (about 120 bytes per row with the input columns), so a
    grid of any size can be written out as it runs, e.g. to Parquet. The index is the grid index.
    `substrate` is swept as in sweep. With ``client=`` (as in sweep) the chunks' tasks run on the
    Dask cluster, a few ahead.
    """
    if int(chunk_size) <= 0:
        raise ValueError(f"chunk_size = {chunk_size}: must be positive")
    args, layout = _arguments(frequency, phase, amplitude, cycles, robot, substrate)
    total = _core.grid_size(
        len(args["frequency"]), len(args["phase"]), len(args["amplitude"]), len(args["cycles"]),
        len(args["robots"] or []),
    )
    if client is not None:
        from .distributed import resolve_client, sweep_chunk_columns

        client = resolve_client(client)
    bar = _Progress(progress, total, "sweep")
    try:
        if client is not None:
            for columns in sweep_chunk_columns(client, args, total, int(chunk_size), method, _threads(threads), rtol,
                                               atol, task_size, bar.callback()):
                yield _frame(columns, layout)
            return
        for first in range(0, total, int(chunk_size)):
            count = min(int(chunk_size), total - first)
            bar.offset = first
            columns = _core._sweep(
                **args, method=method, threads=_threads(threads), rtol=rtol, atol=atol,
                progress=bar.callback(), first=first, count=count,
            )
            yield _frame(columns, layout)
    finally:
        bar.close()


def min_amplitude(
    frequency: ArrayLike,
    phase: ArrayLike,
    cycles: ArrayLike = 1,
    robot: Any = None,
    resolution: float = 6.25e-6,
    amplitude_max: float = 0.0064,
    progress: bool = True,
    method: str = "auto",
    threads: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    *,
    substrate: Any = None,
) -> pd.DataFrame:
    """The minimum lift-off amplitude A_min [m] by the experiment's bisection on A.

    For each (cycles, phase, frequency): A = amplitude_max must lift off (else NaN), then the
    bracket [0, amplitude_max] halves until it is at most `resolution` wide; amplitude_min is
    its upper end. `substrate` (one Substrate) puts the robot on it. Returns columns frequency,
    phase, cycles, amplitude_min, frequency fastest.
    """
    if robot is not None and not isinstance(robot, _core.Robot):
        raise ValueError("robot: min_amplitude takes one Robot or None")
    if substrate is not None:
        if not isinstance(substrate, _core.Substrate):
            raise TypeError(f"substrate = {substrate!r}: min_amplitude takes one Substrate or None")
        robot = (robot or _core.Robot()).with_substrate(substrate)
    f = _values("frequency", frequency)
    phi = _values("phase", phase)
    n = _values("cycles", cycles)
    bar = _Progress(progress, len(f) * len(phi) * len(n), "A_min")
    try:
        a_min = _core._min_amplitude(
            f, phi, n, robot=robot, resolution=resolution, amplitude_max=amplitude_max, method=method,
            threads=_threads(threads), rtol=rtol, atol=atol, progress=bar.callback(),
        )
    finally:
        bar.close()
    nf, nphi = len(f), len(phi)
    index = np.arange(len(a_min))
    return pd.DataFrame(
        {
            "frequency": f[index % nf],
            "phase": phi[(index // nf) % nphi],
            "cycles": n[index // (nf * nphi)],
            "amplitude_min": a_min,
        }
    )
