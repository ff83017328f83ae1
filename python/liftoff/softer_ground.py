"""`liftoff paper`'s "Softer ground": Fig. 2's map and Fig. 3's optima on a compliant platform and a granular bed.

The paper's second open question ("animals jump off compliant surfaces ... and from deformable
substrates"), asked of the model (MODEL.md, "Substrates"): the same drive (A, N) on the paper's
robot standing on rigid ground, on a platform of its own mass and stiffness (zeta_s = 0.05), and
on the default granular bed. The report states how the optimal frequency, phase and height of
the single and the stutter jumps move, the comparisons Aguilar & Goldman (Nat. Phys. 2016) make.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np
import pandas as pd

from ._core import Robot, Substrate
from .analysis import format_phase
from .sweep import sweep

__all__ = ["SofterGroundConfig", "softer_ground"]

FIGURES = {
    "softer_ground_maps.png": "Softer ground: jump height over f/f0 and φ on rigid ground, on a platform of the "
                              "robot's mass and stiffness (ζ_s = 0.05) and on the default granular bed.",
    "softer_ground_optima.png": "Softer ground: at each phase, the highest jump over f and the f/f0 where it occurs, "
                                "on each ground.",
}
"""The figure files of the section, with their captions."""
TABLE = "softer_ground.parquet"
"""The section's table: every ground's map, one after the other (column `ground`)."""
MODES = ("single", "stutter")
"""The jump modes whose optima the section compares."""
PAPER_PHASES = (math.pi / 2, 3 * math.pi / 2)
"""The paper's two phases of Fig. 3's discussion: its stutter jump (0.72 f0) and its best single jump (1.55 f0)."""


@dataclass
class SofterGroundConfig:
    """The section's grids: a map per ground, then a local refinement around each optimum."""

    frequencies: np.ndarray
    """The map's frequencies [Hz]."""
    phases: np.ndarray
    """The map's phases [rad]."""
    refine: int = 9
    """Points per axis of the local grid around each map optimum (one map cell either side)."""
    amplitude: float = 0.004
    """A [m]."""
    cycles: float = 1.0
    """N."""

    @classmethod
    def paper(cls) -> "SofterGroundConfig":
        """The paper's Fig. 2 grid (112 f x 60 phi): about 20 s of the main job on 2 cores."""
        return cls(frequencies=np.linspace(2.0, 30.0, 112), phases=2 * math.pi * np.arange(60) / 60)

    @classmethod
    def quick(cls) -> "SofterGroundConfig":
        """A coarse grid for tests (a few seconds)."""
        return cls(frequencies=np.linspace(4.0, 28.0, 13), phases=2 * math.pi * np.arange(8) / 8, refine=3)


def grounds(robot: Robot) -> list[tuple[str, Optional[Substrate]]]:
    """The section's grounds: rigid (None), the robot's own platform and the default bed."""
    return [("rigid", None),
            ("compliant", Substrate.compliant(m_s=robot.m, k_s=robot.k, zeta_s=0.05)),
            ("granular", Substrate.granular())]


def _run(frequency, phase, config: SofterGroundConfig, robot: Robot, substrate: Optional[Substrate],
         threads: Optional[int], progress: bool) -> pd.DataFrame:
    """One sweep on one ground: the exact method on rigid ground, CVODE (auto) on a substrate."""
    kwargs = {} if substrate is None else {"substrate": substrate}
    return sweep(frequency, phase, config.amplitude, config.cycles, robot=robot, threads=threads, progress=progress,
                 method="auto", **kwargs)


def _optimum(frame: pd.DataFrame, mode: str) -> Optional[pd.Series]:
    """The highest case of `mode` in `frame`, or None where no case has that mode."""
    rows = frame[frame["mode"].astype(str) == mode]
    return None if rows.empty else rows.loc[rows["h_max"].idxmax()]


def _refined(best: Optional[pd.Series], mode: str, config: SofterGroundConfig, robot: Robot,
             substrate: Optional[Substrate], threads: Optional[int]) -> tuple[Optional[pd.Series], int]:
    """The optimum of `mode` on a finer grid one map cell around the map's; returns it and the cases run."""
    if best is None:
        return None, 0
    df = float(np.diff(config.frequencies).mean())
    dphi = float(np.diff(config.phases).mean())
    f = np.linspace(max(best["frequency"] - df, 1e-3), best["frequency"] + df, config.refine)
    phi = np.linspace(best["phase"] - dphi, best["phase"] + dphi, config.refine)
    local = _run(f, phi, config, robot, substrate, threads, progress=False)
    found = _optimum(local, mode)
    # The map's own cell stays a candidate (the local grid always holds it, up to round-off).
    if found is None or found["h_max"] < best["h_max"]:
        found = best
    return found, len(local)


def _at_phase(frame: pd.DataFrame, phase: float, config: SofterGroundConfig, robot: Robot,
              substrate: Optional[Substrate], threads: Optional[int]) -> tuple[pd.Series, int]:
    """Fig. 3's optimum at one phase: the best jump over f at the map's phase nearest `phase`,
    refined on a finer f grid one map cell either side; returns it and the cases run."""
    phases = np.unique(frame["phase"].to_numpy())
    nearest = float(phases[np.argmin(np.abs(phases - phase))])
    rows = frame[frame["phase"] == nearest]
    best = rows.loc[rows["h_max"].idxmax()]
    df = float(np.diff(config.frequencies).mean())
    f = np.linspace(max(best["frequency"] - df, 1e-3), best["frequency"] + df, 2 * config.refine + 1)
    local = _run(f, nearest, config, robot, substrate, threads, progress=False)
    found = local.loc[local["h_max"].idxmax()]
    return (found if found["h_max"] >= best["h_max"] else best), len(local)


def _draw(maps: dict, f0: float, robot: Robot, out: Path) -> None:
    """The section's two figures into `out`."""
    import matplotlib.pyplot as plt

    from . import plots

    fig, axes = plt.subplots(1, len(maps), figsize=(6.0 * len(maps), 4.8), layout="constrained")
    for ax, (name, frame) in zip(axes, maps.items()):
        plots.height_map(frame, f0=f0, ax=ax, robot=robot)
        ax.set_title(f"{name} ground")
    fig.savefig(out / "softer_ground_maps.png", dpi=120)
    plt.close(fig)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True, layout="constrained")
    for name, frame in maps.items():
        best = frame.loc[frame.groupby("phase", sort=True)["h_max"].idxmax()]
        top.plot(best["phase"], best["h_max"] * 1e3, marker="o", ms=3, label=name)
        bottom.plot(best["phase"], best["frequency"] / f0, marker="o", ms=3, label=name)
    top.set_ylabel("best $h$ over $f$ [mm]")
    bottom.set_ylabel("its $f/f_0$ [-]")
    bottom.set_xlabel("phase offset $\\phi$ [rad]")
    top.legend(fontsize=8)
    fig.savefig(out / "softer_ground_optima.png", dpi=120)
    plt.close(fig)


def _describe(name: str, mode: str, rigid: Optional[pd.Series], other: Optional[pd.Series], f0: float) -> str:
    """One sentence: how the optimum of `mode` moves from rigid ground to `name`."""
    if rigid is None:
        return f"- No {mode} jump on rigid ground at this resolution."
    if other is None:
        return f"- On the {name} ground no case is a {mode} jump: the mode is gone from the map."
    ratio = other["h_max"] / rigid["h_max"]
    return (f"- {mode.capitalize()} jump on the {name} ground: f/f0 {rigid['frequency'] / f0:.3f} → "
            f"{other['frequency'] / f0:.3f}, φ {rigid['phase'] / math.pi:.3f}π → {other['phase'] / math.pi:.3f}π, "
            f"h {rigid['h_max'] * 1e3:.2f} → {other['h_max'] * 1e3:.2f} mm ({ratio:.2f}×).")


def softer_ground(robot: Robot, config: SofterGroundConfig, out: Path, threads: Optional[int] = None,
                  log: Callable[[str], None] = print, progress: bool = True) -> dict:
    """Runs the section into `out` (figures, table); returns {"markdown", "optima", "seconds"}."""
    out = Path(out)
    f0 = robot.f0
    maps: dict[str, pd.DataFrame] = {}
    optima: dict[tuple[str, str], Optional[pd.Series]] = {}
    cases: dict[str, int] = {}
    seconds: dict[str, float] = {}
    ground_list = grounds(robot)
    for name, substrate in ground_list:
        log(f"[softer ground] {name}: {len(config.frequencies)} f x {len(config.phases)} phi, then each optimum refined")
        start = time.perf_counter()
        frame = _run(config.frequencies, config.phases, config, robot, substrate, threads, progress)
        maps[name] = frame
        cases[name] = len(frame)
        for mode in MODES:
            best, n = _refined(_optimum(frame, mode), mode, config, robot, substrate, threads)
            optima[(name, mode)] = best
            cases[name] += n
        for phase in PAPER_PHASES:
            best, n = _at_phase(frame, phase, config, robot, substrate, threads)
            optima[(name, phase)] = best
            cases[name] += n
        seconds[name] = time.perf_counter() - start
    table = pd.concat([m.assign(ground=name) for name, m in maps.items()], ignore_index=True)
    table.attrs = {}
    table.to_parquet(out / TABLE)
    _draw(maps, f0, robot, out)
    markdown = _markdown(robot, config, ground_list, optima, cases, seconds, f0)
    return {"markdown": markdown, "optima": optima, "seconds": sum(seconds.values())}


def _cell(row: Optional[pd.Series], f0: float) -> str:
    """f/f0, φ and h of an optimum, or dashes."""
    if row is None:
        return "– | – | –"
    return f"{row['frequency'] / f0:.3f} | {format_phase(row['phase'])} | {row['h_max'] * 1e3:.2f}"


def _markdown(robot: Robot, config: SofterGroundConfig, ground_list: list, optima: dict, cases: dict,
              seconds: dict, f0: float) -> str:
    """The report's section."""
    platform, bed = ground_list[1][1], ground_list[2][1]
    lines = [
        "## Softer ground",
        "",
        "The paper asks how jumping changes on compliant and deformable ground. Here the same drive "
        f"(A = {config.amplitude * 1e3:g} mm, N = {config.cycles:g}) runs on three grounds (MODEL.md, \"Substrates\"):",
        "",
        "- rigid ground, as in the paper (the exact method);",
        f"- a compliant platform of the robot's mass and stiffness: m_s = {platform.m_s:.4g} kg, "
        f"k_s = {platform.k_s:.4g} N/m, ζ_s = {platform.zeta_s:g} (CVODE);",
        f"- the default granular bed: k_g = {bed.k_g:g} N/m, b_g = {bed.b_g:g} kg/m, a massless foot (CVODE).",
        "",
        f"Each map is {len(config.frequencies)} frequencies in [{config.frequencies[0]:g}, "
        f"{config.frequencies[-1]:g}] Hz × {len(config.phases)} phases (the paper's Fig. 2 grid is 112 × 60 over "
        "[2, 30] Hz). Each optimum is then refined on a "
        f"{config.refine} × {config.refine} grid spanning one map cell either side. The restitution at touchdown is "
        f"the robot's, e = {robot.e:g}.",
        "",
        "The best case of each mode anywhere on the map:",
        "",
        "| ground | single f/f0 | single φ | single h [mm] | stutter f/f0 | stutter φ | stutter h [mm] | cases | time [s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, _ in ground_list:
        lines.append(f"| {name} | {_cell(optima[(name, 'single')], f0)} | {_cell(optima[(name, 'stutter')], f0)} | "
                     f"{cases[name]} | {seconds[name]:.1f} |")
    lines += ["", "Fig. 3's optima at the paper's two phases (the best jump over f at each, refined on "
              f"{2 * config.refine + 1} frequencies one map cell either side):", "",
              "| ground | φ = π/2: f/f0 | h [mm] | mode | φ = 3π/2: f/f0 | h [mm] | mode |", "|---|---|---|---|---|---|---|"]
    for name, _ in ground_list:
        cells = []
        for phase in PAPER_PHASES:
            row = optima[(name, phase)]
            cells.append(f"{row['frequency'] / f0:.3f} | {row['h_max'] * 1e3:.2f} | {row['mode']}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", "How each mode's best case on the map moves from rigid ground:", ""]
    for name, _ in ground_list[1:]:
        for mode in MODES:
            lines.append(_describe(name, mode, optima[("rigid", mode)], optima[(name, mode)], f0))
    rigid_single, bed_single = optima[("rigid", "single")], optima[("granular", "single")]
    if rigid_single is not None and bed_single is not None and bed_single["h_max"] < 0.5 * rigid_single["h_max"]:
        lines += ["", "On the bed the foot rests at its yield under the robot's weight, so every push past that "
                  "weight sinks it: the single jump, whose stroke starts by pushing the rod down, loses "
                  f"{1 - bed_single['h_max'] / rigid_single['h_max']:.0%} of its height. MODEL.md quotes 35.9 mm for "
                  "it from its reference, the rigid height less the foot's rest depth, as for a foot that never "
                  "sinks; docs/substrates-solver.md says why liftoff does not reproduce that figure."]
    lines.append("")
    for name, caption in FIGURES.items():
        lines += [f"![{name}]({name})", "", caption, ""]
    lines += [f"Table: `{TABLE}` (every ground's map, column `ground`).", ""]
    return "\n".join(lines)
