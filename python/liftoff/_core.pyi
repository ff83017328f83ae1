"""Type stubs for liftoff._core, the pybind11 extension (C++ core)."""

from typing import Any, Callable, Optional, Sequence

import numpy as np
import numpy.typing as npt
import pandas as pd

__version__: str
MODES: tuple[str, ...]
STATUSES: tuple[str, ...]
RESULT_BYTES_PER_CASE: int

class InvalidArgument(ValueError): ...
class SolverError(RuntimeError): ...

class Robot:
    """Parameters of the mass-spring robot (SI units); defaults are the paper's."""

    def __init__(
        self,
        *,
        m_a: float = 1.003,
        m_p: float = 0.175,
        k: float = 5800.0,
        zeta: Optional[float] = None,
        c: Optional[float] = None,
        g: float = 2.70756,
        e: float = 0.8,
    ) -> None: ...
    @property
    def m_a(self) -> float: ...
    @property
    def m_p(self) -> float: ...
    @property
    def k(self) -> float: ...
    @property
    def zeta(self) -> float: ...
    @property
    def c(self) -> float: ...
    @property
    def g(self) -> float: ...
    @property
    def e(self) -> float: ...
    @property
    def m(self) -> float: ...
    @property
    def f0(self) -> float: ...

class State:
    @property
    def x(self) -> float: ...
    @property
    def v(self) -> float: ...

class Flight:
    @property
    def t_liftoff(self) -> float: ...
    @property
    def v_takeoff(self) -> float: ...
    @property
    def t_apex(self) -> float: ...
    @property
    def apex(self) -> float: ...
    @property
    def t_touchdown(self) -> float: ...
    def to_dict(self) -> dict[str, float]: ...

class Event:
    @property
    def kind(self) -> str: ...
    @property
    def t(self) -> float: ...
    @property
    def before(self) -> State: ...
    @property
    def after(self) -> State: ...

class Trajectory:
    @property
    def t(self) -> npt.NDArray[np.float64]: ...
    @property
    def x(self) -> npt.NDArray[np.float64]: ...
    @property
    def v(self) -> npt.NDArray[np.float64]: ...
    @property
    def x_a(self) -> npt.NDArray[np.float64]: ...
    @property
    def xa_dot(self) -> npt.NDArray[np.float64]: ...
    @property
    def xA_dot(self) -> npt.NDArray[np.float64]: ...
    @property
    def p_def(self) -> npt.NDArray[np.float64]: ...
    @property
    def p_def_lab(self) -> npt.NDArray[np.float64]: ...
    @property
    def p_ext(self) -> npt.NDArray[np.float64]: ...
    @property
    def on_ground(self) -> npt.NDArray[np.bool_]: ...
    def __len__(self) -> int: ...
    def to_pandas(self) -> pd.DataFrame: ...

class Result:
    h_max: float
    n_flights: int
    mode: str
    t_first_liftoff: float
    t_liftoff: float
    v_takeoff: float
    flight_time: float
    h_tof: float
    peak_power: float
    peak_power_lab: float
    work: float
    t_end: float
    status: str
    message: str
    flights: list[Flight]
    events: list[Event]
    stats: dict[str, int]
    trajectory: Optional[Trajectory]
    def to_dict(self) -> dict[str, Any]: ...

def natural_frequency(robot: Optional[Robot] = None) -> float: ...
def simulate(
    frequency: float,
    phase: float,
    amplitude: float = 0.004,
    cycles: float = 1.0,
    robot: Optional[Robot] = None,
    method: str = "cvode",
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    trajectory: bool = False,
    sample_interval: Optional[float] = None,
    time_after_stop: Optional[float] = None,
) -> Result: ...
def hardware_threads() -> int: ...
def grid_size(n_frequency: int, n_phase: int, n_amplitude: int, n_cycles: int, n_robots: int = 0) -> int: ...
def _sweep(
    frequency: Sequence[float],
    phase: Sequence[float],
    amplitude: Sequence[float],
    cycles: Sequence[float],
    robots: Optional[Sequence[Robot]] = None,
    method: str = "cvode",
    threads: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    progress: Optional[Callable[[int, int], None]] = None,
    first: int = 0,
    count: Optional[int] = None,
) -> dict[str, Any]: ...
def _min_amplitude(
    frequency: Sequence[float],
    phase: float,
    cycles: float,
    robot: Optional[Robot] = None,
    resolution: float = 6.25e-6,
    amplitude_max: float = 0.0064,
    method: str = "cvode",
    threads: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    progress: Optional[Callable[[int, int], None]] = None,
) -> dict[str, Any]: ...
