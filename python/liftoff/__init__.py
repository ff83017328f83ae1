"""liftoff: fast, exact hybrid dynamics of a simple jumping robot.

The model is Eq. 1 of Aguilar, Lesov, Wiesenfeld and Goldman, "Lift-off dynamics in a
simple jumping robot", PRL 2012: a mass-spring robot whose actuator runs N sine cycles
from rest. The integration is C++ (SUNDIALS CVODE, or closed forms); this package adds
sweeps as pandas DataFrames, plots and a command-line tool.
"""

from ._core import (
    Event,
    Flight,
    InvalidArgument,
    Result,
    Robot,
    SolverError,
    State,
    Substrate,
    Trajectory,
    __version__,
    natural_frequency,
    simulate,
)
from .sweep import min_amplitude, sweep, sweep_chunks
from .waveform import Waveform
from .limits import ActuatorLimits, LimitReport, check_limits
from .store import read_sweep, write_sweep
from .optimize import OptimizeResult, optimize  # cma and pymoo load only when a search runs
from . import plots  # noqa: E402  (liftoff.plots: the paper's figures; matplotlib loads on first use)

__all__ = [
    "ActuatorLimits",
    "Event",
    "Flight",
    "InvalidArgument",
    "LimitReport",
    "OptimizeResult",
    "Result",
    "Robot",
    "SolverError",
    "State",
    "Substrate",
    "Trajectory",
    "Waveform",
    "__version__",
    "check_limits",
    "min_amplitude",
    "optimize",
    "natural_frequency",
    "read_sweep",
    "simulate",
    "sweep",
    "sweep_chunks",
    "write_sweep",
]
