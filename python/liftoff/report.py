"""`liftoff paper`: run the study, draw the figures, write the tables and report.md into a folder."""

from __future__ import annotations

import math
import platform
import time
from pathlib import Path
from typing import Callable, Optional

import numpy as np
import pandas as pd

from . import __version__, plots
from .analysis import format_phase
from .claims import Claim, evaluate_claims
from .study import StudyConfig, StudyResults, run_study

__all__ = ["FIGURES", "TABLES", "write_paper"]

FIGURES = {
    "fig2_height_map.png": "Fig. 2: jump height over drive frequency and phase offset (A = {A} mm, N = {N}), jump-mode "
                           "regions outlined.",
    "fig3_optima.png": "Fig. 3: at each phase, the highest jump over f, the f/f0 where it occurs, its time to "
                       "lift-off and its peak deformation power in the centre-of-mass frame (dashed: the paper's "
                       "closed form; grey: with lab-frame velocities).",
    "fig4_trajectories.png": "Fig. 4: |absolute actuator velocity| and power input by external forces at φ = {phi}.",
    "amin.png": "Minimum lift-off amplitude A_min(f) for N = {N} and for continuous driving (N = {Nc}).",
}
"""The figure files `liftoff paper` writes, in report order, with their captions."""
TABLES = ("sweep.parquet", "scan.parquet", "amin.parquet")
"""The tables `liftoff paper` writes as Parquet: the Fig. 2 sweep, the Fig. 3 scan, the A_min curves."""


def _write_table(frame: pd.DataFrame, path: Path) -> None:
    """A DataFrame to Parquet, keeping its categoricals."""
    frame = frame.copy()
    frame.attrs = {}
    frame.to_parquet(path)


def _save(fig, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=150)
    plt.close(fig)


def draw_figures(results: StudyResults, out: Path) -> None:
    """The four PNG figures of the study into `out`."""
    f0, robot = results.f0, results.robot
    config = results.config
    ax = plots.height_map(results.grid, f0=f0, robot=robot)
    _save(ax.figure, out / "fig2_height_map.png")
    _save(plots.optima(results.scan, f0=f0, robot=robot), out / "fig3_optima.png")
    cases = []
    horizon = 0.0
    for ratio, result in results.trajectories:
        t_stop = config.cycles / (ratio * f0)
        lift = result.t_liftoff if math.isfinite(result.t_liftoff) else t_stop
        horizon = max(horizon, 1.2 * max(t_stop, lift))
        title = (f"f/f0 = {ratio:g} (f = {ratio * f0:.2f} Hz): {result.mode} jump, "
                 f"h = {result.h_max * 1e3:.1f} mm")
        cases.append((title, result.trajectory.to_pandas(), t_stop))
    fig = plots.trajectories(cases, robot=robot, t_max=horizon)
    fig.suptitle(f"φ = {format_phase(config.fig4_phase)}, A = {config.amplitude * 1e3:g} mm, N = {config.cycles:g}")
    _save(fig, out / "fig4_trajectories.png")
    ax = plots.amin_curves(results.amin, f0=f0, robot=robot, continuous_from=min(10.0, config.continuous_cycles))
    _save(ax.figure, out / "amin.png")


def _grid_line(name: str, values: np.ndarray, unit: str, scale: float = 1.0) -> str:
    values = np.asarray(values, dtype=float)
    if len(values) == 1:
        return f"| {name} | {values[0] * scale:.6g} {unit} |"
    steps = np.diff(values)
    kind = "evenly spaced" if np.allclose(steps, steps[0]) else "union of two even grids"
    unit = f" {unit}" if unit else ""
    return (f"| {name} | {len(values)} values, {values.min() * scale:.6g} to {values.max() * scale:.6g}{unit} "
            f"({kind}) |")


def _phase_line(name: str, values: np.ndarray) -> str:
    values = np.asarray(values, dtype=float)
    if len(values) <= 6:
        return f"| {name} | {', '.join(format_phase(v) for v in values)} |"
    return f"| {name} | {len(values)} values 2πj/{len(values)}, j = 0..{len(values) - 1} |" if np.allclose(
        values, 2 * math.pi * np.arange(len(values)) / len(values)) else f"| {name} | {len(values)} values |"


def _cell(text: str) -> str:
    """Text safe inside a Markdown table cell (pipes and emphasis markers escaped)."""
    for char in ("\\", "|", "*", "_"):
        text = text.replace(char, "\\" + char)
    return text


def render_report(results: StudyResults, claims: list[Claim], wall_time: float, stage_times: dict,
                  beyond: Optional[str] = None) -> str:
    """The text of report.md."""
    config, robot, f0 = results.config, results.robot, results.f0
    n_hold = sum(c.holds for c in claims)
    lines = [
        "# liftoff: the paper's study, recomputed",
        "",
        "Aguilar, Lesov, Wiesenfeld, Goldman, \"Lift-off dynamics in a simple jumping robot\", PRL 2012, "
        "reproduced from the model in MODEL.md. Every number below was computed in this run.",
        "",
        f"- study: **{config.name}**; method: **{results.method}**"
        + (f" (rtol = {config.rtol:g}, atol = {config.atol:g})" if results.method == "cvode" else
           " (closed forms; CVODE tolerances not used)"),
        f"- wall time: **{wall_time:.1f} s** for the whole command (simulations, figures and files)",
        f"- liftoff {__version__}, Python {platform.python_version()}, {platform.machine()}",
        f"- claims holding: **{n_hold} of {len(claims)}**",
        "",
        "## The paper's claims",
        "",
        "| # | claim | computed | holds | criterion |",
        "|---|---|---|---|---|",
    ]
    for i, c in enumerate(claims, 1):
        lines.append(f"| {i} | {_cell(c.claim)} | {_cell(c.computed)} | {'yes' if c.holds else 'no'} | "
                     f"{_cell(c.criterion)} |")
    lines += [
        "",
        "## Robot",
        "",
        f"m_a = {robot.m_a:g} kg, m_p = {robot.m_p:g} kg, m = {robot.m:g} kg, k = {robot.k:g} N/m, "
        f"ζ = {robot.zeta:g} (c = {robot.c:.4g} N s/m), g = {robot.g:.5g} m/s², e = {robot.e:g}; "
        f"f0 = √(k/m)/2π = {f0:.4f} Hz; static compression m g/k = {robot.m * robot.g / robot.k * 1e3:.4f} mm.",
        "",
        "## Grids",
        "",
        "| what | values |",
        "|---|---|",
        f"| drive | A = {config.amplitude * 1e3:g} mm, N = {config.cycles:g} |",
        _grid_line("Fig. 2 frequencies", config.grid_frequencies, "Hz"),
        _phase_line("Fig. 2 phases", config.grid_phases),
        _grid_line("Fig. 3 scan frequencies", config.scan_frequencies, "Hz"),
        _phase_line("Fig. 3 scan phases", config.scan_phases),
        _grid_line("φ = π/2 scan, f/f0", config.half_pi_ratios, ""),
        _grid_line(f"A_min (N = {config.cycles:g}) frequencies", config.amin_frequencies, "Hz"),
        _phase_line(f"A_min (N = {config.cycles:g}) phases", config.amin_phases),
        _grid_line(f"A_min (N = {config.continuous_cycles:g}) frequencies", config.continuous_frequencies, "Hz"),
        _phase_line(f"A_min (N = {config.continuous_cycles:g}) phases", config.continuous_phases),
        f"| A_min bisection | bracket [0, {config.amplitude_max * 1e3:g} mm], resolution "
        f"{config.resolution * 1e6:g} µm |",
        f"| Fig. 4 | φ = {format_phase(config.fig4_phase)}, f/f0 = "
        f"{', '.join(f'{r:g}' for r in config.fig4_ratios)} |",
        "",
        _status_line(results),
        "",
        "## Time per stage",
        "",
        "| stage | cases | seconds |",
        "|---|---|---|",
    ]
    counts = {
        "grid": len(results.grid), "scan": len(results.scan), "half_pi": len(results.half_pi),
        "amin_single": int(np.isclose(results.amin["cycles"], config.cycles).sum()),
        "amin_continuous": int(np.isclose(results.amin["cycles"], config.continuous_cycles).sum()),
        "fig4": len(results.trajectories),
    }
    for name, seconds in stage_times.items():
        lines.append(f"| {name} | {counts.get(name, '')} | {seconds:.2f} |")
    lines += ["", "(A_min rows count frequencies x phases; each is a bisection of about 10 simulations.)", "",
              "## Figures", ""]
    captions = dict(A=f"{config.amplitude * 1e3:g}", N=f"{config.cycles:g}", Nc=f"{config.continuous_cycles:g}",
                    phi=format_phase(config.fig4_phase))
    for name, caption in FIGURES.items():
        lines += [f"![{name}]({name})", "", caption.format(**captions), ""]
    if beyond:
        lines += [beyond, ""]
    lines += ["## Files", "", "- " + ", ".join(f"`{t}`" for t in TABLES)
              + ": the Fig. 2 sweep, the Fig. 3 scan and the A_min curves (read with `pandas.read_parquet`).", ""]
    return "\n".join(lines)


def _beyond(results: StudyResults, out: Path, log: Callable[[str], None], stage_times: dict) -> Optional[str]:
    """The "Beyond the sine" section (liftoff.optimize) under the best single jump's stroke and force."""
    budgets = results.config.beyond_budgets
    if budgets == {}:
        return None
    try:
        import cma  # noqa: F401
        import pymoo  # noqa: F401
    except ImportError as error:
        return f"## Beyond the sine\n\nSkipped: {error.name} is missing (pip install 'liftoff[optimize]')."
    from .optimize_report import beyond_the_sine

    scan = results.scan
    single = scan[np.isclose(scan["phase"], 1.5 * math.pi)]
    best = single.loc[single["h_max"].idxmax()].copy()
    best["amplitude"] = results.config.amplitude
    t = time.perf_counter()
    section = beyond_the_sine(best, results.robot, out, threads=results.config.threads, log=log, budgets=budgets)
    stage_times["beyond"] = time.perf_counter() - t
    return section["markdown"]


def _softer(results: StudyResults, out: Path, log: Callable[[str], None], stage_times: dict,
            progress: bool) -> Optional[str]:
    """The "Softer ground" section: the map and the optima on a compliant platform and a granular bed."""
    config = results.config.softer_ground
    if config is None:
        return None
    from .softer_ground import softer_ground

    t = time.perf_counter()
    section = softer_ground(results.robot, config, out, threads=results.config.threads, log=log, progress=progress)
    stage_times["softer_ground"] = time.perf_counter() - t
    return section["markdown"]


def _status_line(results: StudyResults) -> str:
    frames = {"Fig. 2 grid": results.grid, "Fig. 3 scan": results.scan, "φ = π/2 scan": results.half_pi}
    parts = []
    for name, frame in frames.items():
        bad = frame[frame["status"].astype(str) != "ok"]
        parts.append(f"{name}: {len(frame) - len(bad)} of {len(frame)} cases ok"
                     + (f" ({bad['status'].astype(str).value_counts().to_dict()})" if len(bad) else ""))
    return "Case status: " + "; ".join(parts) + "."


def write_paper(out: Path, config: StudyConfig, progress: bool = True, log: Callable[[str], None] = print,
                start: Optional[float] = None) -> tuple[StudyResults, list[Claim], float]:
    """Runs the study and writes figures, Parquet tables and report.md into `out`; returns what it computed.

    The wall time is counted from `start` (a time.perf_counter() value; default: now).
    """
    start = time.perf_counter() if start is None else start
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = run_study(config, progress=progress, log=log)
    stage_times = dict(results.timings)
    t = time.perf_counter()
    claims = evaluate_claims(results)
    stage_times["claims"] = time.perf_counter() - t
    log("[+] figures and tables")
    t = time.perf_counter()
    draw_figures(results, out)
    stage_times["figures"] = time.perf_counter() - t
    t = time.perf_counter()
    _write_table(results.grid, out / "sweep.parquet")
    _write_table(results.scan, out / "scan.parquet")
    _write_table(results.amin, out / "amin.parquet")
    stage_times["parquet"] = time.perf_counter() - t
    beyond = _beyond(results, out, log, stage_times)
    softer = _softer(results, out, log, stage_times, progress)
    sections = "\n".join(part for part in (beyond, softer) if part)
    wall = time.perf_counter() - start
    (out / "report.md").write_text(render_report(results, claims, wall, stage_times, sections or None),
                                   encoding="utf-8")
    return results, claims, wall
