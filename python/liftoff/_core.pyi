"""Type stubs for liftoff._core, the pybind11 extension (C++ core)."""

from typing import Any, Callable, Optional, Sequence

import numpy as np
import numpy.typing as npt
import pandas as pd

__version__: str
"""The version of the liftoff package and its C++ core."""
MODES: tuple[str, ...]
"""The names of the jump modes in the order of their codes: none, single, stutter, multi."""
STATUSES: tuple[str, ...]
"""The names of the case statuses in the order of their codes (ok first)."""
RESULT_BYTES_PER_CASE: int
"""Bytes of the C++ result columns per case of a sweep."""

class InvalidArgument(ValueError):
    """A bad parameter; the message names it and its value. A ValueError, so either may be caught."""

class SolverError(RuntimeError):
    """A SUNDIALS setup call failed; the message names the call and its flag."""

class Substrate:
    """What the robot stands on (MODEL.md, "Substrates"): rigid ground, a compliant platform or a
    granular bed. Build one with a static constructor, e.g. ``Substrate.granular(k_g=1500)``.

    `e`, when given, is the contact's coefficient of restitution: a robot put on this substrate
    takes it as its own e (``Robot(substrate=...)``, ``robot.with_substrate(...)``); None keeps
    the robot's e (default 0.8). A bad value raises InvalidArgument (a ValueError) naming it; a
    wrong type raises TypeError. Substrates compare equal when their kind, parameters as given and
    e are; they hash and pickle.
    """

    @staticmethod
    def rigid(*, e: Optional[float] = None) -> Substrate:
        """Rigid ground, the paper's: touchdown scales the velocity by e."""
    @staticmethod
    def compliant(
        m_s: float,
        k_s: float,
        *,
        zeta_s: Optional[float] = None,
        c_s: Optional[float] = None,
        e: Optional[float] = None,
    ) -> Substrate:
        """A platform of mass `m_s` [kg] on a spring `k_s` [N/m] and a damper given as `zeta_s`
        (ratio) or `c_s` [N s/m], not both (neither: zeta_s = 0, undamped)."""
    @staticmethod
    def granular(
        *,
        k_g: float = 2000.0,
        b_g: float = 200.0,
        m_f: float = 0.0,
        alpha: float = 2.0,
        m_add_max: float = 0.05,
        e: Optional[float] = None,
    ) -> Substrate:
        """A plastic granular bed resisting a foot that moves down with k_g z + b_g z'^2 [N]:
        `k_g` [N/m], `b_g` [kg/m]; `m_f` the foot mass [kg] (0: a massless foot; above 0 a body
        riding on the spring in the air), `alpha` [kg/m] and `m_add_max` [kg] the added mass of
        grains it carries while it sinks (with m_f > 0)."""
    @property
    def kind(self) -> str:
        """'rigid', 'compliant' or 'granular'."""
    @property
    def e(self) -> Optional[float]:
        """The contact's restitution this substrate sets, or None (the robot's e is kept)."""
    @property
    def parameters(self) -> dict[str, float]:
        """The kind's parameters as given (a platform's one damping parameter), as a dict."""
    @property
    def m_s(self) -> float:
        """Platform mass [kg] (compliant only; AttributeError on another kind)."""
    @property
    def k_s(self) -> float:
        """Platform spring [N/m] (compliant only)."""
    @property
    def zeta_s(self) -> float:
        """Platform damping ratio c_s / (2 sqrt(k_s m_s)) [-], derived when c_s was given (compliant only)."""
    @property
    def c_s(self) -> float:
        """Platform damping [N s/m], derived when zeta_s was given (compliant only)."""
    @property
    def k_g(self) -> float:
        """Depth stiffness of the bed [N/m] (granular only)."""
    @property
    def b_g(self) -> float:
        """Inertial drag coefficient of the bed [kg/m] (granular only)."""
    @property
    def m_f(self) -> float:
        """Foot mass [kg] (granular only)."""
    @property
    def alpha(self) -> float:
        """Added grain mass per depth [kg/m] (granular only)."""
    @property
    def m_add_max(self) -> float:
        """The most added grain mass [kg] (granular only)."""
    def to_dict(self) -> dict[str, Any]:
        """The kind, its parameters as given and e (None when unset), as a JSON-ready dict."""

class Robot:
    """Parameters of the mass-spring robot (SI units); defaults are the paper's.

    Every argument is keyword-only; give only what differs from the paper's robot, e.g.
    ``Robot(k=6000.0)``. Give the damping as `zeta` (ratio) or `c` [N s/m], not both; neither
    means zeta = 0.01. `substrate` (a Substrate) is what the robot stands on, rigid ground by
    default; `e` defaults to the substrate's e if it sets one, else 0.8 (giving both, different,
    is an error). A bad value raises InvalidArgument (a ValueError) naming it. Robots pickle, with
    their substrate, so they can be sent to other processes.
    """

    def __init__(
        self,
        *,
        m_a: float = 1.003,
        m_p: float = 0.175,
        k: float = 5800.0,
        zeta: Optional[float] = None,
        c: Optional[float] = None,
        g: float = 2.70756,
        e: Optional[float] = None,
        substrate: Optional[Substrate] = None,
    ) -> None: ...
    @property
    def m_a(self) -> float:
        """Actuator + air-bearing mass [kg]."""
    @property
    def m_p(self) -> float:
        """Thrust-rod mass [kg]."""
    @property
    def k(self) -> float:
        """Series-spring stiffness [N/m]."""
    @property
    def zeta(self) -> float:
        """Damping ratio [-] (derived from c when the robot was given c)."""
    @property
    def c(self) -> float:
        """Damping coefficient [N s/m], c = 2 zeta sqrt(k m) when the robot was given zeta."""
    @property
    def g(self) -> float:
        """Effective gravity along the incline [m/s^2] (the paper's 0.276 * 9.81)."""
    @property
    def e(self) -> float:
        """Coefficient of restitution at touchdown [-], in [0, 1]."""
    @property
    def m(self) -> float:
        """Total mass m = m_a + m_p [kg]."""
    @property
    def f0(self) -> float:
        """Undamped natural frequency f0 = sqrt(k/m) / (2 pi) [Hz]."""
    @property
    def substrate(self) -> Substrate:
        """What the robot stands on; its e is unset (the contact's restitution is the robot's e)."""
    def with_substrate(self, substrate: Substrate) -> Robot:
        """A copy of the robot standing on `substrate`, with the substrate's e if it sets one."""

class State:
    """Position x [m] and velocity v [m/s] of the bottom of the thrust rod (the top of the spring)."""

    @property
    def x(self) -> float:
        """Position of the rod's bottom [m]; < 0 on the ground, >= 0 airborne."""
    @property
    def v(self) -> float:
        """Velocity of the rod's bottom [m/s]."""

class Flight:
    """One flight, from a lift-off to the following touchdown."""

    @property
    def t_liftoff(self) -> float:
        """Lift-off time [s]."""
    @property
    def v_takeoff(self) -> float:
        """Rod velocity at lift-off [m/s]."""
    @property
    def t_apex(self) -> float:
        """Time of the highest point [s]."""
    @property
    def apex(self) -> float:
        """Highest x in this flight [m]."""
    @property
    def t_touchdown(self) -> float:
        """Touchdown time [s]; NaN if the case ended in the air."""
    def to_dict(self) -> dict[str, float]:
        """The flight's five fields as a dict."""

class Event:
    """A hybrid event, located exactly, with the state just before and just after its jump."""

    @property
    def kind(self) -> str:
        """What happened: 'start', 'liftoff', 'apex', 'touchdown', 'actuator_stop',
        'energy_exhausted' or 'time_limit'."""
    @property
    def t(self) -> float:
        """When [s]."""
    @property
    def before(self) -> State:
        """The State just before the event's jump."""
    @property
    def after(self) -> State:
        """The State just after the event's jump (e.g. v <- e v at a touchdown)."""

class Trajectory:
    """A sampled trajectory: uniform samples up to T + time_after_stop, and two rows, before and
    after, at the exact time of every event. Each column is a numpy array; len() is the row count.
    """

    @property
    def t(self) -> npt.NDArray[np.float64]:
        """Time [s]."""
    @property
    def x(self) -> npt.NDArray[np.float64]:
        """Rod position x [m]."""
    @property
    def v(self) -> npt.NDArray[np.float64]:
        """Rod velocity v [m/s]."""
    @property
    def x_a(self) -> npt.NDArray[np.float64]:
        """Actuator position relative to the rod, x_a [m]."""
    @property
    def xa_dot(self) -> npt.NDArray[np.float64]:
        """x_a' [m/s]."""
    @property
    def xA_dot(self) -> npt.NDArray[np.float64]:
        """Absolute actuator velocity x_A' = v + x_a' [m/s]."""
    @property
    def p_def(self) -> npt.NDArray[np.float64]:
        """Deformation power in the centre-of-mass frame, P_def = mu x_a' x_a'', mu = m_a m_p / m
        [W]."""
    @property
    def p_def_lab(self) -> npt.NDArray[np.float64]:
        """P_def with lab-frame velocities, m_p x'' x' + m_a x_A'' x_A' [W]."""
    @property
    def p_ext(self) -> npt.NDArray[np.float64]:
        """Power of the external forces, F_ext v_cm [W]."""
    @property
    def f_motor(self) -> npt.NDArray[np.float64]:
        """Motor force on the actuator mass, F_m = m_a (x'' + x_a'' + g) [N]."""
    @property
    def p_motor(self) -> npt.NDArray[np.float64]:
        """Motor power, P_m = F_m x_a' [W]."""
    @property
    def on_ground(self) -> npt.NDArray[np.bool_]:
        """True on the ground, False airborne."""
    @property
    def substrate(self) -> str:
        """The kind of substrate the case ran on: 'rigid', 'compliant' or 'granular'."""
    @property
    def substrate_x(self) -> npt.NDArray[np.float64]:
        """The substrate's state [m]: the platform's y_s (compliant, from its unloaded
        equilibrium, up positive) or the foot's depth z (granular, down positive); empty on rigid
        ground."""
    @property
    def substrate_v(self) -> npt.NDArray[np.float64]:
        """Its rate [m/s]: y_s' or z'; empty on rigid ground."""
    def __len__(self) -> int: ...
    def to_pandas(self) -> pd.DataFrame:
        """The trajectory as a pandas.DataFrame with the columns above (on_ground included), one
        row per sample or event side; on a substrate also its state, named by kind: y_s and
        y_s_dot (compliant) or z and z_dot (granular)."""

class Result:
    """Results of one case (MODEL.md's names, SI units)."""

    h_max: float
    """Highest x reached [m]; 0 if no lift-off."""
    n_flights: int
    """Number of lift-offs before the case ended."""
    mode: str
    """Which flight was the highest: 'none' (no lift-off), 'single' (the first), 'stutter' (the
    second) or 'multi' (a later one)."""
    t_first_liftoff: float
    """Time of the first lift-off [s]; NaN if none."""
    t_liftoff: float
    """Lift-off time of the highest flight [s] (the paper's time to lift-off)."""
    v_takeoff: float
    """Rod velocity at that lift-off [m/s]."""
    flight_time: float
    """Air time of the highest flight [s]."""
    h_tof: float
    """g flight_time^2 / 8 [m], the height the experiment measured from the time of flight."""
    peak_power: float
    """Maximum of P_def = mu x_a' x_a'' (centre-of-mass frame) over 0 < t < T, impulses left out;
    0 if it is never positive [W]. It depends on the actuation alone: 4 pi^3 mu A^2 f^3 for N >= 1/2."""
    peak_power_lab: float
    """The same maximum for P_def with lab-frame velocities, x_p = x, x_A = x + x_a [W]."""
    work: float
    """Work of spring, damper and gravity on the centre of mass over 0 <= t <= T [J]."""
    peak_force: float
    """Sup of |F_m| over 0 < t < T, the motor's force on the actuator mass, impulses left out [N]."""
    peak_motor_power: float
    """Sup of P_m = F_m x_a' over 0 < t < T [W]."""
    motor_work: float
    """The motor's work over (0, T), impulses included [J]; NaN if the stroke did not finish."""
    positive_work: float
    """The motor's positive work (no regeneration), impulses included [J]."""
    efficiency: float
    """m g h_max / positive_work (0 without lift-off) [-]."""
    n_impulses: int
    """Number of jumps of x_a' (at the start, the stop and breakpoints)."""
    z_max: float
    """The substrate's deepest point below the original surface [m]: the foot's depth (granular),
    the platform's -y_s (compliant); 0 on rigid ground."""
    substrate_work: float
    """Work of the robot's spring on the substrate while the actuator runs, impulses left out [J]
    (0 on rigid ground)."""
    platform_peak: float
    """A compliant platform's largest displacement from its rest under the robot [m]; NaN on
    other substrates."""
    substrate: Substrate
    """The Substrate the case ran on (its e unset: the robot's e was the contact's)."""
    t_end: float
    """Time the case ended [s]."""
    status: str
    """'ok', or why the case did not finish: 'time_limit', 'step_limit', 'event_limit' or
    'solver_failure'."""
    message: str
    """The solver's message when status is 'solver_failure'; else empty."""
    flights: list[Flight]
    """Every Flight, in order."""
    events: list[Event]
    """Every Event, in order."""
    stats: dict[str, int]
    """Integrator work as a dict: steps (closed-form evaluations for the exact method),
    rhs_evals, root_evals, restarts and motor_evals (the motor meter's evaluations)."""
    trajectory: Optional[Trajectory]
    """The sampled Trajectory, or None unless simulate(..., trajectory=True)."""
    method: str
    """The method that ran, 'cvode' or 'exact' (method='auto' resolved)."""
    def to_dict(self) -> dict[str, Any]:
        """The scalar results (with `substrate`, its kind's name), flights and stats as a plain
        dict (JSON-ready apart from NaN)."""

def natural_frequency(robot: Optional[Robot] = None) -> float:
    """Undamped natural frequency f0 = sqrt(k/m) / (2 pi) [Hz] of `robot` (default: the paper's,
    11.168 Hz)."""
class Waveform:
    """Any actuation x_a(t) on [0, T] (the C++ core's); use liftoff.Waveform and its constructors."""

    def __init__(self, spec: dict[str, Any]) -> None: ...
    def to_dict(self) -> dict[str, Any]:
        """The waveform as a JSON-ready dict: its family and the keys its constructor takes."""
    @property
    def family(self) -> str:
        """The family: 'sine', 'harmonics' or 'ppoly'."""
    @property
    def duration(self) -> float:
        """The time the actuator stops, T [s]."""
    @property
    def n_impulses(self) -> int:
        """The number of jumps of x_a' (at the start, the stop and breakpoints), each an impulse on the robot."""
    @property
    def pieces(self) -> int:
        """The number of pieces (1 for families without breakpoints)."""
    def _evaluate(self, t: npt.NDArray[np.float64], order: int) -> npt.NDArray[np.float64]: ...

def simulate(
    frequency: Optional[float] = None,
    phase: Optional[float] = None,
    amplitude: float = 0.004,
    cycles: float = 1.0,
    robot: Optional[Robot] = None,
    method: str = "auto",
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    trajectory: bool = False,
    sample_interval: Optional[float] = None,
    time_after_stop: Optional[float] = None,
    *,
    waveform: Optional[Waveform] = None,
    substrate: Optional[Substrate] = None,
) -> Result:
    """Simulates one case from rest through the actuation to its end and returns its Result.

    The actuator moves x_a(t) = A sin(2 pi f t + phi) for 0 <= t <= T = N / f: `frequency` f
    [Hz], `phase` phi [rad], `amplitude` A [m], `cycles` N (a positive real). `robot` defaults to
    the paper's. `method` is 'cvode' (SUNDIALS CVODE with root finding, tolerances `rtol` and
    `atol`, default 3e-10 and 1e-12), 'exact' (closed-form segments; the tolerances are not
    used; every waveform family) or 'auto' (exact where the model has closed forms, else CVODE).
    `waveform` (a Waveform) drives the case instead of frequency and phase. `substrate` (a
    Substrate) puts the robot on it (``robot.with_substrate(substrate)``); a compliant or
    granular one runs on CVODE ('exact' refuses it). `trajectory=True` records the sampled trajectory every `sample_interval` seconds
    (default 1e-4); `time_after_stop` is the time limit after T [s] (default 5). Bad values raise
    InvalidArgument (a ValueError) naming the parameter; the GIL is released while C++ runs.
    """
def hardware_threads() -> int:
    """The number of hardware threads, which a sweep uses when threads is None or 0."""
def grid_size(n_frequency: int, n_phase: int, n_amplitude: int, n_cycles: int, n_robots: int = 0) -> int:
    """The number of cases of a grid with these list sizes (n_robots = 0: one robot)."""
def _sweep(
    frequency: Sequence[float],
    phase: Sequence[float],
    amplitude: Sequence[float],
    cycles: Sequence[float],
    robots: Optional[Sequence[Robot]] = None,
    method: str = "auto",
    threads: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    progress: Optional[Callable[[int, int], None]] = None,
    first: int = 0,
    count: Optional[int] = None,
) -> dict[str, Any]: ...
def _batch(
    waveforms: Sequence[Waveform],
    robots: Optional[Sequence[Robot]] = None,
    method: str = "auto",
    threads: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    progress: Optional[Callable[[int, int], None]] = None,
) -> dict[str, Any]: ...
def _min_amplitude(
    frequency: Sequence[float],
    phase: float,
    cycles: float,
    robot: Optional[Robot] = None,
    resolution: float = 6.25e-6,
    amplitude_max: float = 0.0064,
    method: str = "auto",
    threads: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    progress: Optional[Callable[[int, int], None]] = None,
) -> dict[str, Any]: ...
def _validate_limits(
    stroke: Optional[tuple[float, float]],
    max_speed: Optional[float],
    max_acceleration: Optional[float],
    max_force: Optional[float],
    max_power: Optional[float],
) -> None: ...
def _check_limits(
    waveform: Waveform,
    robot: Optional[Robot],
    method: str,
    stroke: Optional[tuple[float, float]],
    max_speed: Optional[float],
    max_acceleration: Optional[float],
    max_force: Optional[float],
    max_power: Optional[float],
) -> list[dict[str, Any]]: ...
