"""What the explore page computes, without Dash: controls to settings, the map, the case, the export.

The page's controls arrive as text (so a bad value can be typed and reported). They are parsed
with the command line's own number syntax (``0.004``, ``3*pi/2``, ``0.72*f0``) and checked by the
API itself: ``liftoff.Robot`` for the robot, ``liftoff.sweep`` for the drive and the grid. The
ground is the command line's ``--substrate`` text (``rigid``, ``compliant:m_s=1.178,k_s=5800``,
``granular:m_f=0.05``), parsed by ``liftoff.cli.substrate_spec``. An error is reported as text for
the control it names, never raised to the page.
"""

from __future__ import annotations

import argparse
import io
import math
import re
import shlex
import time
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np
import pandas as pd

from .. import _core
from ..analysis import MODES, best_per_phase, mode_codes
from ..cli import number, substrate_spec
from ..plots import _deepest_cell
from ..sweep import sweep

__all__ = [
    "CASE_FIELDS",
    "KNOBS",
    "RANGES",
    "CaseData",
    "Knob",
    "MapData",
    "Parsed",
    "Range",
    "Settings",
    "case_data",
    "compute_map",
    "default_values",
    "mode_boundaries",
    "nearest_cell",
    "optimum_peaks",
    "parse",
    "python_snippet",
    "sweep_command",
    "table_bytes",
]

METHODS = ("exact", "cvode")
#: Grid points per axis the page accepts (400 x 400 is 160 000 jumps: an update of about 1 s here, exact).
MAX_POINTS = 400
#: Drive cycles the page accepts: more would make one update take seconds (use liftoff sweep).
MAX_CYCLES = 100.0


@dataclass(frozen=True)
class Knob:
    """A number the page sets with a slider and a text box: its API name, label, unit and range."""

    name: str
    label: str
    unit: str
    low: float
    high: float
    step: float
    default: str  # the text box's initial text, in the page's unit
    per_si: float = 1.0  # page units per SI unit (1000 for mm): the API gets value / per_si
    group: str = "robot"
    help: str = ""


#: The drive's and the robot's numbers, in the order the page shows them.
KNOBS = (
    Knob("A", "A", "mm", 0.0, 8.0, 0.05, "4", per_si=1000.0, group="drive", help="actuator amplitude"),
    Knob("N", "N", "cycles", 0.25, 5.0, 0.25, "1", group="drive", help="drive cycles (a positive real)"),
    Knob("m_a", "m_a", "kg", 0.1, 3.0, 0.01, "1.003", help="actuator + air-bearing mass"),
    Knob("m_p", "m_p", "kg", 0.01, 1.0, 0.005, "0.175", help="thrust-rod mass"),
    Knob("k", "k", "N/m", 500.0, 20000.0, 100.0, "5800", help="spring stiffness"),
    Knob("zeta", "ζ", "", 0.0, 0.3, 0.005, "0.01", help="damping ratio"),
    Knob("g", "g", "m/s²", 0.5, 9.81, 0.01, "0.276*9.81", help="effective gravity (15° incline)"),
    Knob("e", "e", "", 0.0, 1.0, 0.01, "0.8", help="coefficient of restitution at touchdown"),
)
ROBOT_KNOBS = tuple(k.name for k in KNOBS if k.group == "robot")


@dataclass(frozen=True)
class Range:
    """An axis of the map: START, STOP (text, inclusive) and COUNT, as in ``liftoff sweep``."""

    name: str  # the API's argument
    label: str
    unit: str
    start: str
    stop: str
    count: str


#: The map's axes; the paper's Fig. 2 grid: 112 frequencies in [2, 30] Hz, 60 phases in [0, 2 pi).
RANGES = (
    Range("frequency", "f", "Hz", "2", "30", "112"),
    Range("phase", "φ", "rad", "0", "2*pi*59/60", "60"),
)


def default_values() -> dict[str, str]:
    """Every control's initial text, by control id."""
    values = {k.name: k.default for k in KNOBS}
    for r in RANGES:
        values.update({f"{r.name}_start": r.start, f"{r.name}_stop": r.stop, f"{r.name}_count": r.count})
    values["method"] = "exact"
    values["substrate"] = "rigid"
    return values


@dataclass
class Settings:
    """A valid set of controls: the robot, the grid and the drive, ready for liftoff.sweep."""

    robot: dict[str, float]  # Robot keyword arguments
    frequency: np.ndarray
    phase: np.ndarray
    amplitude: float
    cycles: float
    method: str
    texts: dict[str, str] = field(default_factory=dict)  # the range texts, for the command line
    substrate: str = "rigid"  # the ground as --substrate text (kept as typed, for the command line)

    def make_substrate(self) -> Any:
        """The ground as a liftoff.Substrate, parsed from its text as ``--substrate`` parses it."""
        return substrate_spec(self.substrate)

    def on_substrate(self) -> bool:
        """True unless the ground is plain rigid ground (``rigid`` without its own e)."""
        return self.make_substrate() != _core.Substrate.rigid()

    def make_robot(self) -> Any:
        """The robot of the knobs standing on the ground."""
        return _core.Robot(**self.robot, substrate=self.make_substrate())

    def to_store(self) -> dict[str, Any]:
        """A JSON form (for a dcc.Store); from_store() rebuilds the same arrays from the same texts."""
        return {"robot": self.robot, "amplitude": self.amplitude, "cycles": self.cycles, "method": self.method,
                "texts": self.texts, "substrate": self.substrate}

    @classmethod
    def from_store(cls, data: dict[str, Any]) -> "Settings":
        texts = data["texts"]
        return cls(robot=dict(data["robot"]), frequency=_linspace(texts, "frequency"),
                   phase=_linspace(texts, "phase"), amplitude=float(data["amplitude"]),
                   cycles=float(data["cycles"]), method=data["method"], texts=dict(texts),
                   substrate=data["substrate"])

    def is_paper_robot(self) -> bool:
        paper = _core.Robot()
        return all(self.robot[name] == getattr(paper, name) for name in ROBOT_KNOBS)


def _linspace(texts: dict[str, str], name: str) -> np.ndarray:
    """The axis exactly as ``liftoff sweep --NAME START:STOP:COUNT`` builds it (cli.values)."""
    return np.linspace(number(texts[f"{name}_start"]), number(texts[f"{name}_stop"]), int(texts[f"{name}_count"]))


@dataclass
class Parsed:
    """The controls parsed: settings when every value is valid, and a message per bad control id."""

    settings: Optional[Settings]
    errors: dict[str, str]


def _text(value: Any) -> str:
    return "" if value is None else str(value).strip()


def _number(text: str) -> float:
    """A finite number in the command line's syntax; ValueError with its message otherwise."""
    if not text:
        raise ValueError("empty: give a number")
    try:
        return number(text)
    except argparse.ArgumentTypeError as error:
        raise ValueError(str(error)) from None


def _count(text: str) -> int:
    try:
        count = int(text)
    except ValueError:
        raise ValueError(f"{text!r}: the count must be a whole number") from None
    if not 2 <= count <= MAX_POINTS:
        raise ValueError(f"{count} values: the map needs 2 to {MAX_POINTS} per axis")
    return count


# An API message starts with the argument it is about: "k = -1: ...", "amplitude[0] = ...".
_NAMED = re.compile(r"^\s*([A-Za-z_]+)")
_API_TARGET = {"amplitude": "A", "cycles": "N", "frequency": "frequency", "phase": "phase", "method": "method"}


def _target(message: str) -> str:
    """The control id an API error message names ('page' when it names none of them)."""
    match = _NAMED.match(message)
    name = match.group(1) if match else ""
    if name in ROBOT_KNOBS:
        return name
    return _API_TARGET.get(name, "page")


def _substrate_errors(text: str, method: str, e: Optional[float]) -> dict[str, str]:
    """The ground's messages: its text's (substrate_spec's own), its e against the robot's, exact on it."""
    try:
        ground = substrate_spec(text)
    except argparse.ArgumentTypeError as error:
        return {"substrate": str(error)}
    errors = {}
    if e is not None:
        try:  # a substrate's e= and the e box both give the restitution: the API refuses two values
            _core.Robot(e=e, substrate=ground)
        except ValueError as error:
            errors["substrate"] = str(error).splitlines()[0]
    if method == "exact" and ground.kind != "rigid":
        # A message, not a silent switch to cvode: the user picks the method (and its cost).
        errors["method"] = (f"method = exact: the exact method has no closed forms on a {ground.kind} substrate; "
                            "use cvode")
    return errors


def parse(values: dict[str, Any]) -> Parsed:
    """Checks every control (by id, as text) and returns the settings or a message per bad control.

    The numbers are the command line's (cli.number); the robot is checked one parameter at a time
    by liftoff.Robot, so each bad box gets the API's own message; the axes must be non-empty
    ranges of 2 to MAX_POINTS values. The ground (id ``substrate``) is ``liftoff sweep
    --substrate``'s text, parsed by cli.substrate_spec, whose message a bad one gets. The exact
    method has no closed forms on a compliant or granular substrate: the page then puts a message
    on ``method`` (use cvode) rather than switching methods behind the user's back. The drive and
    the grid's values are checked by liftoff.sweep when the map is computed (compute_map),
    through the same messages.
    """
    errors: dict[str, str] = {}
    numbers: dict[str, float] = {}
    for knob in KNOBS:
        try:
            numbers[knob.name] = _number(_text(values.get(knob.name))) / knob.per_si
        except ValueError as error:
            errors[knob.name] = str(error)
    robot = {name: numbers[name] for name in ROBOT_KNOBS if name in numbers}
    for name, value in robot.items():
        try:
            _core.Robot(**{name: value})
        except ValueError as error:
            errors[name] = str(error).splitlines()[0]
    if "N" in numbers and numbers["N"] > MAX_CYCLES:
        errors["N"] = f"N = {numbers['N']:g}: the page takes up to {MAX_CYCLES:g} cycles (liftoff sweep takes more)"
    texts: dict[str, str] = {}
    for axis in RANGES:
        try:
            ids = (f"{axis.name}_start", f"{axis.name}_stop", f"{axis.name}_count")
            start_text, stop_text, count_text = (_text(values.get(i)) for i in ids)
            start, stop = _number(start_text), _number(stop_text)
            count = _count(count_text)
            if not start < stop:
                raise ValueError(f"empty range: from {start:g} to {stop:g} {axis.unit}; "
                                 f"give a start below the stop")
            texts.update(zip(ids, (start_text, stop_text, str(count))))
        except ValueError as error:
            errors[axis.name] = str(error)
    method = _text(values.get("method"))
    if method not in METHODS:
        errors["method"] = f"method = {method!r}: use one of {', '.join(METHODS)}"
    substrate = _text(values.get("substrate"))
    e = numbers.get("e") if "e" not in errors else None  # a bad e has its own message already
    for target, message in _substrate_errors(substrate, method, e).items():
        errors.setdefault(target, message)
    if errors:
        return Parsed(None, errors)
    try:
        _core.Robot(**robot, substrate=substrate_spec(substrate))
    except ValueError as error:
        message = str(error).splitlines()[0]
        return Parsed(None, {_target(message): message})
    settings = Settings(robot=robot, frequency=_linspace(texts, "frequency"), phase=_linspace(texts, "phase"),
                        amplitude=numbers["A"], cycles=numbers["N"], method=method, texts=texts,
                        substrate=substrate)
    return Parsed(settings, {})


@dataclass
class MapData:
    """One map: the sweep and what the page draws from it."""

    settings: Settings
    frame: pd.DataFrame
    f0: float
    ratio: np.ndarray  # f / f0 of the columns
    height_mm: np.ndarray  # h_max [mm], shape (phases, frequencies)
    codes: np.ndarray  # mode codes in the order of liftoff.MODES, same shape
    optima: pd.DataFrame  # best_per_phase
    best: dict[str, pd.Series]  # optimum_peaks: the paper's optima, one per mode
    labels: list[tuple[str, float, float]]  # (mode, f/f0, phase) where to write a region's name
    boundary: list[tuple[float, float, float, float]]  # mode_boundaries: segments (x0, y0, x1, y1)
    unfinished: dict[str, int]  # status -> count of cases that did not end normally
    sweep_s: float
    total_s: float = 0.0


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) of each run of True in a 1-d boolean array."""
    padded = np.concatenate([[False], flags, [False]])
    edges = np.flatnonzero(padded[1:] != padded[:-1])
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def mode_boundaries(codes: np.ndarray, x: np.ndarray, y: np.ndarray) -> list[tuple[float, float, float, float]]:
    """The cell edges between cells of different modes, as segments (x0, y0, x1, y1).

    codes has shape (len(y), len(x)); x and y are the cell centres of a uniform grid. An edge
    lies where the two cells it separates meet, so the outline follows the grid exactly; edges
    in a row along one grid line are merged into one segment.
    """
    def edges(centres: np.ndarray) -> np.ndarray:
        centres = np.asarray(centres, float)
        half = np.diff(centres) / 2
        return np.concatenate([[centres[0] - half[0]], centres[:-1] + half, [centres[-1] + half[-1]]])

    xe, ye = edges(x), edges(y)
    segments = []
    between_columns = codes[:, 1:] != codes[:, :-1]  # (rows, cols - 1): vertical edges at xe[j + 1]
    for j in range(between_columns.shape[1]):
        for a, b in _runs(between_columns[:, j]):
            segments.append((float(xe[j + 1]), float(ye[a]), float(xe[j + 1]), float(ye[b + 1])))
    between_rows = codes[1:, :] != codes[:-1, :]  # (rows - 1, cols): horizontal edges at ye[i + 1]
    for i in range(between_rows.shape[0]):
        for a, b in _runs(between_rows[i, :]):
            segments.append((float(xe[a]), float(ye[i + 1]), float(xe[b + 1]), float(ye[i + 1])))
    return segments


def _components(mask: np.ndarray) -> list[np.ndarray]:
    """The 4-connected components of a boolean grid as masks, largest first (ties: first cell first).

    The same answer as liftoff.plots' flood fill, by label propagation in numpy: each cell takes
    the smallest index among itself and its neighbours in the mask, then follows its label's label
    (pointer jumping), until nothing changes; about 2 ms for the 112 x 60 map instead of 20.
    """
    size = mask.size
    flat = mask.ravel()
    label = np.where(flat, np.arange(size), size)
    grid = label.reshape(mask.shape)
    right = mask[:, 1:] & mask[:, :-1]  # cell and its right neighbour both in the mask
    down = mask[1:, :] & mask[:-1, :]
    while True:
        grid = label.reshape(mask.shape)
        new = grid.copy()
        np.minimum(new[:, :-1], np.where(right, grid[:, 1:], size), out=new[:, :-1])
        np.minimum(new[:, 1:], np.where(right, grid[:, :-1], size), out=new[:, 1:])
        np.minimum(new[:-1, :], np.where(down, grid[1:, :], size), out=new[:-1, :])
        np.minimum(new[1:, :], np.where(down, grid[:-1, :], size), out=new[1:, :])
        new = new.ravel()
        inside = new < size
        new[inside] = new[new[inside]]  # jump: a label's own label is smaller or equal, same component
        if np.array_equal(new, label):
            break
        label = new
    roots, counts = np.unique(label[flat], return_counts=True)
    order = sorted(range(len(roots)), key=lambda k: (-counts[k], roots[k]))
    return [(label == roots[k]).reshape(mask.shape) for k in order]


def _label_positions(mask: np.ndarray, min_share: float = 0.03) -> list[tuple[int, int]]:
    """Where to write a region's name, as liftoff.plots does: the deepest cell of each large
    component, else the median cell of the region."""
    parts = [p for p in _components(mask) if p.sum() >= min_share * mask.size]
    if parts:
        return [_deepest_cell(p) for p in parts]
    rows, cols = np.nonzero(mask)
    return [(int(np.median(rows)), int(np.median(cols)))] if len(rows) else []


def optimum_peaks(optima: pd.DataFrame) -> dict[str, pd.Series]:
    """The paper's optima: the highest local maximum over phase of the best height per phase, per mode.

    ``optima`` is best_per_phase's table (phase ascending). A phase is a local maximum when its
    best h_max is at least its neighbours' (a range that spans a whole turn wraps around). For
    the paper's robot this gives its two broad maxima: a stutter jump near phi = pi/2, f = 0.72 f0,
    and a single jump near phi = 3 pi/2, f = 1.55 f0.
    """
    h = optima["h_max"].to_numpy()
    n = len(h)
    if n == 0:
        return {}
    phase = optima["phase"].to_numpy()
    step = (phase[-1] - phase[0]) / (n - 1) if n > 1 else 0.0
    wraps = n > 2 and abs(phase[-1] + step - phase[0] - 2 * math.pi) < 1e-6 * (1 + abs(step))
    before = np.concatenate([[h[-1] if wraps else -np.inf], h[:-1]])
    after = np.concatenate([h[1:], [h[0] if wraps else -np.inf]])
    peaks = optima[(h >= before) & (h >= after) & (h > 0)]
    best: dict[str, pd.Series] = {}
    for name in ("stutter", "single", "multi"):
        rows = peaks[peaks["mode"].astype(str) == name]
        if len(rows):
            best[name] = rows.loc[rows["h_max"].idxmax()]
    return best


def compute_map(settings: Settings) -> MapData:
    """Sweeps the grid and derives the map's layers; ValueError (the API's message) for bad values."""
    start = time.perf_counter()
    robot = settings.make_robot()
    frame = sweep(settings.frequency, settings.phase, amplitude=settings.amplitude, cycles=settings.cycles,
                  robot=robot, method=settings.method, progress=False)
    sweep_s = time.perf_counter() - start
    nf, nphi = len(settings.frequency), len(settings.phase)
    # Rows come phase fastest: reshape to (frequency, phase) and transpose to the map's (phase, frequency).
    height_mm = frame["h_max"].to_numpy().reshape(nf, nphi).T * 1e3
    codes = mode_codes(frame["mode"]).reshape(nf, nphi).T
    f0 = robot.f0
    ratio = settings.frequency / f0
    optima = best_per_phase(frame, f0=f0, robot=robot)
    best = optimum_peaks(optima)
    labels = []
    for code, name in enumerate(MODES):
        if name != "none":
            labels += [(name, float(ratio[j]), float(settings.phase[i])) for i, j in _label_positions(codes == code)]
    status = frame["status"]
    unfinished = {str(k): int(v) for k, v in status[status != "ok"].value_counts().items() if v}
    data = MapData(settings=settings, frame=frame, f0=f0, ratio=ratio, height_mm=height_mm, codes=codes,
                   optima=optima, best=best, labels=labels, boundary=mode_boundaries(codes, ratio, settings.phase),
                   unfinished=unfinished, sweep_s=sweep_s)
    data.total_s = time.perf_counter() - start
    return data


def nearest_cell(settings: Settings, frequency: float, phase: float) -> tuple[float, float]:
    """The grid's (frequency, phase) nearest to a point: where a click lands, or a kept selection."""
    j = int(np.argmin(np.abs(settings.frequency - frequency)))
    i = int(np.argmin(np.abs(settings.phase - phase)))
    return float(settings.frequency[j]), float(settings.phase[i])


#: The selected case's numbers: (Result attribute, label, unit, scale from SI to the unit shown).
#: The motor's peak force, peak power and work (MODEL.md, "The motor") join this table, and a
#: force/power row the trajectory figure, once results carry them; rows a Result lacks are skipped.
CASE_FIELDS = (
    ("h_max", "h_max", "mm", 1e3),
    ("mode", "mode", "", None),
    ("n_flights", "flights", "", None),
    ("t_liftoff", "t_liftoff", "ms", 1e3),
    ("v_takeoff", "v_takeoff", "m/s", 1.0),
    ("flight_time", "flight time", "ms", 1e3),
    ("peak_power", "peak_power (P_def)", "W", 1.0),
    ("peak_power_lab", "peak_power_lab", "W", 1.0),
    ("work", "work", "J", 1.0),
    ("peak_force", "peak motor force", "N", 1.0),
    ("peak_motor_power", "peak motor power", "W", 1.0),
    ("motor_work", "motor work", "J", 1.0),
    ("z_max", "substrate depth z_max", "mm", 1e3),
    ("status", "status", "", None),
)
#: Rows that mean something on a substrate only (on rigid ground z_max is always 0): not shown there.
SUBSTRATE_CASE_FIELDS = ("z_max",)


@dataclass
class CaseData:
    """The selected jump: its inputs, its Result (with trajectory) and its table of numbers."""

    frequency: float
    phase: float
    f0: float
    amplitude: float
    cycles: float
    result: Any
    trajectory: pd.DataFrame
    numbers: list[tuple[str, str, str, Any, str]]  # (attribute, label, unit, value in SI, text shown)
    seconds: float


def _shown(value: Any, scale: Optional[float]) -> str:
    if scale is None:
        return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        return "–"
    return f"{value * scale:.4g}"


def case_data(settings: Settings, frequency: float, phase: float) -> CaseData:
    """Simulates one case of the map with its trajectory (the same call liftoff.simulate makes)."""
    start = time.perf_counter()
    robot = settings.make_robot()
    result = _core.simulate(frequency, phase, amplitude=settings.amplitude, cycles=settings.cycles, robot=robot,
                            method=settings.method, trajectory=True)
    numbers = []
    skipped = () if settings.on_substrate() else SUBSTRATE_CASE_FIELDS
    for attribute, label, unit, scale in CASE_FIELDS:
        if hasattr(result, attribute) and attribute not in skipped:
            value = getattr(result, attribute)
            numbers.append((attribute, label, unit, value, _shown(value, scale)))
    return CaseData(frequency=frequency, phase=phase, f0=robot.f0, amplitude=settings.amplitude,
                    cycles=settings.cycles, result=result, trajectory=result.trajectory.to_pandas(), numbers=numbers,
                    seconds=time.perf_counter() - start)


def _axis_argument(settings: Settings, name: str) -> str:
    t = settings.texts
    return f"{t[f'{name}_start']}:{t[f'{name}_stop']}:{t[f'{name}_count']}"


def sweep_command(settings: Settings, out: str = "map.parquet") -> str:
    """The ``liftoff sweep`` command line that computes this map's grid (the paper's robot only)."""
    ground = ["--substrate", settings.substrate] if settings.on_substrate() else []
    parts = ["liftoff", "sweep",
             "--frequency", _axis_argument(settings, "frequency"),
             "--phase", _axis_argument(settings, "phase"),
             "--amplitude", repr(settings.amplitude),
             "--cycles", repr(settings.cycles),
             *ground,
             "--method", settings.method,
             "--out", out]
    return " ".join(shlex.quote(p) for p in parts)


def _substrate_code(substrate: Any) -> str:
    """Python that builds `substrate`: its constructor with its parameters as given, and its e if set."""
    arguments = dict(substrate.parameters)
    if substrate.e is not None:
        arguments["e"] = substrate.e
    listed = ", ".join(f"{name}={value!r}" for name, value in arguments.items())
    return f"liftoff.Substrate.{substrate.kind}({listed})"


def python_snippet(settings: Settings) -> str:
    """Python that computes this map with any robot: liftoff.sweep on the same arrays."""
    t = settings.texts
    robot = ", ".join(f"{name}={settings.robot[name]!r}" for name in ROBOT_KNOBS)
    if settings.on_substrate():
        robot += f",\n                      substrate={_substrate_code(settings.make_substrate())}"

    def axis(name: str) -> str:
        return (f"np.linspace({number(t[f'{name}_start'])!r}, {number(t[f'{name}_stop'])!r}, "
                f"{t[f'{name}_count']})")

    return ("import numpy as np, liftoff\n"
            f"robot = liftoff.Robot({robot})\n"
            f"df = liftoff.sweep({axis('frequency')}, {axis('phase')},\n"
            f"                   amplitude={settings.amplitude!r}, cycles={settings.cycles!r}, robot=robot, "
            f"method={settings.method!r})")


def table_bytes(frame: pd.DataFrame, fmt: str) -> bytes:
    """The map's table as a Parquet or CSV file's bytes (as ``liftoff sweep --out FILE`` writes it)."""
    buffer = io.BytesIO()
    if fmt == "csv":
        buffer.write(frame.to_csv(index=True).encode("utf-8"))
    elif fmt == "parquet":
        frame = frame.copy()
        frame.attrs = {}
        frame.to_parquet(buffer)
    else:
        raise ValueError(f"format = {fmt!r}: use 'parquet' or 'csv'")
    return buffer.getvalue()
