"""The paper's study: the sweeps, scans, A_min curves and trajectories behind its figures."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
import pandas as pd

from ._core import Result, Robot, simulate
from .softer_ground import SofterGroundConfig
from .sweep import min_amplitude, sweep

__all__ = ["StudyConfig", "StudyResults", "run_study"]

#: The encoder resolution of the experiment's bisection on A [m].
ENCODER_RESOLUTION = 6.25e-6


@dataclass
class StudyConfig:
    """Grids and settings of the study; paper() is the full one, quick() a reduced one for tests."""

    grid_frequencies: np.ndarray
    """Fig. 2 frequencies [Hz]."""
    grid_phases: np.ndarray
    """Fig. 2 phases [rad]."""
    scan_frequencies: np.ndarray
    """The finer frequency scan behind Fig. 3 (best jump per phase) [Hz]."""
    scan_phases: np.ndarray
    """Phases of the Fig. 3 scan [rad]."""
    half_pi_ratios: np.ndarray
    """f/f0 of the scan at phi = pi/2 (the 0.72 f0 optimum)."""
    amin_frequencies: np.ndarray
    """Frequencies of the A_min curves at `cycles` [Hz]."""
    amin_phases: np.ndarray
    """Phases of the A_min curves at `cycles` [rad]."""
    continuous_frequencies: np.ndarray
    """Frequencies of the A_min curves for continuous driving [Hz]."""
    continuous_phases: np.ndarray
    """Phases of the A_min curves for continuous driving [rad]."""
    continuous_cycles: float = 40.0
    """N of continuous driving."""
    amplitude: float = 0.004
    """A of the grid and the scans [m]."""
    cycles: float = 1.0
    """N of the grid, the scans, Fig. 4 and the first A_min curves."""
    fig4_phase: float = math.pi / 2
    """Phase of the Fig. 4 trajectories [rad]."""
    fig4_ratios: tuple = (0.54, 0.72, 1.0)
    """f/f0 of the Fig. 4 trajectories."""
    method: str = "exact"
    """'exact' or 'cvode'."""
    rtol: Optional[float] = 1e-10
    """CVODE's relative tolerance (used only with method 'cvode')."""
    atol: Optional[float] = 1e-12
    """CVODE's absolute tolerance (used only with method 'cvode')."""
    threads: Optional[int] = None
    """Worker threads; None: every hardware thread."""
    resolution: float = ENCODER_RESOLUTION
    """Width at which the A_min bisection stops [m] (the experiment's encoder step)."""
    amplitude_max: float = 0.0064
    """Upper end of the A_min bisection [m]."""
    name: str = "paper"
    """The study's name in the report ('paper' or 'quick')."""
    beyond_budgets: Optional[dict] = None
    """Evaluations of each "Beyond the sine" search (None: optimize_report.BEYOND_BUDGETS; {}: skip it)."""
    softer_ground: Optional[SofterGroundConfig] = field(default_factory=SofterGroundConfig.paper)
    """The "Softer ground" section's grids (None: skip it)."""

    @classmethod
    def paper(cls, **overrides) -> "StudyConfig":
        """The paper's grids: Fig. 2 is 112 frequencies x 60 phases at A = 4 mm, N = 1."""
        f0 = Robot().f0
        phases = 2 * math.pi * np.arange(60) / 60
        args = dict(
            grid_frequencies=np.linspace(2.0, 30.0, 112),
            grid_phases=phases,
            scan_frequencies=np.linspace(2.0, 30.0, 561),
            scan_phases=phases,
            half_pi_ratios=np.linspace(0.4, 1.0, 601),
            amin_frequencies=np.linspace(2.0, 30.0, 113),
            amin_phases=np.array([0.0, 0.5, 1.0, 1.5]) * math.pi,
            continuous_frequencies=np.unique(np.concatenate([np.linspace(3.0, 30.0, 28),
                                                              f0 * np.linspace(0.9, 1.1, 21)])),
            continuous_phases=np.array([0.0, 0.5, 1.0, 1.5]) * math.pi,
        )
        args.update(overrides)
        return cls(**args)

    @classmethod
    def quick(cls, **overrides) -> "StudyConfig":
        """A reduced grid of the same study (a few seconds), for tests."""
        f0 = Robot().f0
        phases = 2 * math.pi * np.arange(12) / 12
        args = dict(
            grid_frequencies=np.linspace(2.0, 30.0, 29),
            grid_phases=phases,
            scan_frequencies=np.linspace(2.0, 30.0, 113),
            scan_phases=phases,
            half_pi_ratios=np.linspace(0.6, 0.85, 51),
            amin_frequencies=np.linspace(3.0, 30.0, 28),
            amin_phases=np.array([0.5, 1.5]) * math.pi,
            continuous_frequencies=f0 * np.linspace(0.7, 1.3, 13),
            continuous_phases=np.array([0.0, 1.0]) * math.pi,
            continuous_cycles=10.0,
            name="quick",
            beyond_budgets={"height": 60, "liftoff_time": 40, "positive_work": 40, "pareto": 80},
            softer_ground=SofterGroundConfig.quick(),
        )
        args.update(overrides)
        return cls(**args)


@dataclass
class StudyResults:
    """Everything the figures and the claims are computed from."""

    config: StudyConfig
    """The StudyConfig that ran."""
    method: str
    """The integration method used."""
    f0: float
    """The robot's natural frequency [Hz]."""
    robot: Robot
    """The robot simulated (the paper's)."""
    grid: pd.DataFrame
    """The Fig. 2 sweep, as liftoff.sweep returns it."""
    scan: pd.DataFrame
    """The Fig. 3 scan."""
    half_pi: pd.DataFrame
    """The scan at phi = pi/2."""
    amin: pd.DataFrame
    """Both A_min tables, one after the other (columns frequency, phase, cycles, amplitude_min)."""
    trajectories: list = field(default_factory=list)  # (f/f0, Result) at fig4_phase
    """(f/f0, Result with its trajectory) for each Fig. 4 case."""
    timings: dict = field(default_factory=dict)  # stage -> seconds
    """Seconds per stage, by stage name."""


def run_study(config: StudyConfig, progress: bool = True, log: Callable[[str], None] = print) -> StudyResults:
    """Runs every simulation of the study and returns the tables; `log` gets one line per stage."""
    robot = Robot()
    f0 = robot.f0
    method = config.method
    tolerances = dict(rtol=config.rtol, atol=config.atol) if method == "cvode" else {}
    common = dict(method=method, threads=config.threads, progress=progress, **tolerances)
    timings: dict[str, float] = {}

    def stage(name: str, what: str, run: Callable[[], object]):
        log(f"[{len(timings) + 1}/6] {what}")
        start = time.perf_counter()
        value = run()
        timings[name] = time.perf_counter() - start
        return value

    grid = stage("grid", f"Fig. 2 grid: {len(config.grid_frequencies)} f x {len(config.grid_phases)} phi ({method})",
                 lambda: sweep(config.grid_frequencies, config.grid_phases, config.amplitude, config.cycles, **common))
    scan = stage("scan", f"Fig. 3 scan: {len(config.scan_frequencies)} f x {len(config.scan_phases)} phi",
                 lambda: sweep(config.scan_frequencies, config.scan_phases, config.amplitude, config.cycles, **common))
    half_pi = stage("half_pi", f"phi = pi/2 scan: {len(config.half_pi_ratios)} f",
                    lambda: sweep(config.half_pi_ratios * f0, math.pi / 2, config.amplitude, config.cycles, **common))
    bisection = dict(resolution=config.resolution, amplitude_max=config.amplitude_max, **common)
    amin_single = stage("amin_single", f"A_min, N = {config.cycles:g}: {len(config.amin_frequencies)} f x "
                        f"{len(config.amin_phases)} phi",
                        lambda: min_amplitude(config.amin_frequencies, config.amin_phases, config.cycles, **bisection))
    amin_continuous = stage(
        "amin_continuous", f"A_min, N = {config.continuous_cycles:g}: {len(config.continuous_frequencies)} f x "
        f"{len(config.continuous_phases)} phi",
        lambda: min_amplitude(config.continuous_frequencies, config.continuous_phases, config.continuous_cycles,
                              **bisection))
    trajectories = stage("fig4", f"Fig. 4 trajectories at f/f0 = {', '.join(f'{r:g}' for r in config.fig4_ratios)}",
                         lambda: [(r, _trajectory_case(r * f0, config, method, tolerances)) for r in config.fig4_ratios])
    return StudyResults(config=config, method=method, f0=f0, robot=robot, grid=grid, scan=scan, half_pi=half_pi,
                        amin=pd.concat([amin_single, amin_continuous], ignore_index=True),
                        trajectories=trajectories, timings=timings)


def _trajectory_case(frequency: float, config: StudyConfig, method: str, tolerances: dict) -> Result:
    """One Fig. 4 case with its sampled trajectory."""
    return simulate(frequency, config.fig4_phase, amplitude=config.amplitude, cycles=config.cycles, method=method,
                    trajectory=True, **tolerances)
