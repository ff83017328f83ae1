"""The paper's figures as matplotlib functions on your own DataFrames and axes.

Each function takes a DataFrame (a sweep, a min_amplitude table or a trajectory from
``Result.trajectory.to_pandas()``) and an optional ``ax``/``fig``, draws, and returns the
Axes or Figure. pyplot is imported only when a function has to make a new figure.
"""

from __future__ import annotations

import math
from typing import Any, Optional, Sequence

import numpy as np
import pandas as pd

from ._core import Robot
from .analysis import MODES, best_per_phase, contact_state, deformation_power_formula, format_phase, mode_codes

__all__ = [
    "MODE_COLOURS",
    "amin_curves",
    "case_figure",
    "height_map",
    "optima",
    "power_panel",
    "shade_contact_states",
    "trajectories",
    "waveform",
]

MODE_COLOURS = {"none": "#999999", "single": "#d95f02", "stutter": "#1b6ac9", "multi": "#1b9e77"}
"""Marker colours of the jump modes."""
#: Fill colours of the contact states: aerial, negative-force ground, positive-force ground.
STATE_COLOURS = ("#e3e3e3", "#a9a9a9", "#ffffff")
STATE_LABELS = ("aerial ($x>0$)", "ground, negative force ($-mg/k<x\\leq 0$)", "ground, positive force ($x\\leq -mg/k$)")


def _new_axes(ax: Any, **subplots: Any):
    """`ax` if given, else a fresh figure's single Axes."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(**subplots)
    return ax


def _new_figure(fig: Any, **kwargs: Any):
    """`fig` (cleared) if given, else a fresh pyplot figure."""
    if fig is not None:
        fig.clear()
        return fig
    import matplotlib.pyplot as plt

    return plt.figure(**kwargs)


def _phase_axis(axis: Any, upper: float = 2 * math.pi) -> None:
    """Ticks at multiples of pi/2 labelled as such."""
    ticks = np.arange(0, upper + 1e-9, math.pi / 2)
    axis.set_ticks(ticks)
    axis.set_ticklabels([format_phase(t) for t in ticks])


def _trajectory_frame(trajectory: Any) -> pd.DataFrame:
    """A trajectory as a DataFrame (accepts a liftoff Trajectory, a Result or a DataFrame)."""
    if hasattr(trajectory, "trajectory") and not isinstance(trajectory, pd.DataFrame):
        trajectory = trajectory.trajectory
    if hasattr(trajectory, "to_pandas"):
        trajectory = trajectory.to_pandas()
    if not isinstance(trajectory, pd.DataFrame):
        raise ValueError("trajectory: give a DataFrame, a Trajectory or a Result simulated with trajectory=True")
    return trajectory


def _spring_extension(traj: pd.DataFrame) -> np.ndarray:
    """The spring's extension past its rest length, which sets the contact state: x on rigid
    ground, x - y_s on a compliant platform, x + z on a granular bed (foot at depth z)."""
    x = traj["x"].to_numpy()
    if "y_s" in traj.columns:
        return x - traj["y_s"].to_numpy()
    if "z" in traj.columns:
        return x + traj["z"].to_numpy()
    return x


def height_map(df: pd.DataFrame, f0: Optional[float] = None, ax: Any = None, robot: Optional[Robot] = None,
               cmap: str = "viridis"):
    """Fig. 2: h_max [mm] over (f/f0, phi), jump-mode regions outlined, f0 marked; returns the Axes."""
    from matplotlib.lines import Line2D

    robot = robot or Robot()
    f0 = robot.f0 if f0 is None else f0
    if df.duplicated(["frequency", "phase"]).any():
        raise ValueError("df: several rows per (frequency, phase); filter to one amplitude, cycles and robot")
    ax = _new_axes(ax, figsize=(7.5, 5.2), layout="constrained")
    height = df.pivot(index="phase", columns="frequency", values="h_max")
    codes = pd.Series(mode_codes(df["mode"]), index=df.index)
    code_grid = pd.DataFrame({"phase": df["phase"], "frequency": df["frequency"], "code": codes}).pivot(
        index="phase", columns="frequency", values="code")
    ratio = height.columns.to_numpy() / f0
    phase = height.index.to_numpy()
    mesh = ax.pcolormesh(ratio, phase, height.to_numpy() * 1e3, shading="nearest", cmap=cmap, rasterized=True)
    colourbar = ax.figure.colorbar(mesh, ax=ax, pad=0.02)
    colourbar.set_label("jump height $h$ [mm]")
    grid = code_grid.to_numpy()
    for code, name in enumerate(MODES):
        inside = (grid == code).astype(float)
        if name != "none" and inside.any() and not inside.all() and min(inside.shape) >= 2:
            ax.contour(ratio, phase, inside, levels=[0.5], colors="white", linewidths=1.3)
        if name != "none":
            for i, j in _label_positions(grid == code):
                ax.text(ratio[j], phase[i], name, ha="center", va="center", fontsize=9, fontweight="bold",
                        bbox=dict(boxstyle="round,pad=0.2", facecolor="white", edgecolor="none", alpha=0.8))
    ax.axvline(1.0, color="k", lw=1.0, ls="-.")
    handles = [Line2D([], [], color="white", lw=1.3, label="mode boundaries"),
               Line2D([], [], color="k", lw=1.0, ls="-.", label=f"$f_0$ = {f0:.2f} Hz")]
    legend = ax.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.8)
    legend.get_frame().set_facecolor("#bbbbbb")
    ax.set_xlabel("drive frequency $f/f_0$ [-]")
    ax.set_ylabel("phase offset $\\phi$ [rad]")
    _phase_axis(ax.yaxis, phase.max())
    ax.set_title("Jump height, one drive cycle" if (df.get("cycles", pd.Series([1])) == 1).all() else "Jump height")
    return ax


def _components(mask: np.ndarray) -> list[np.ndarray]:
    """The 4-connected components of a boolean grid, as boolean masks, largest first."""
    seen = np.zeros(mask.shape, dtype=bool)
    parts = []
    rows, cols = mask.shape
    for start in zip(*np.nonzero(mask)):
        if seen[start]:
            continue
        part = np.zeros(mask.shape, dtype=bool)
        stack = [start]
        seen[start] = True
        while stack:
            i, j = stack.pop()
            part[i, j] = True
            for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
                if 0 <= a < rows and 0 <= b < cols and mask[a, b] and not seen[a, b]:
                    seen[a, b] = True
                    stack.append((a, b))
        parts.append(part)
    return sorted(parts, key=lambda p: -int(p.sum()))


def _deepest_cell(mask: np.ndarray) -> tuple[int, int]:
    """The cell of a boolean grid that survives the most 4-neighbour erosions (a label position)."""
    depth = np.zeros(mask.shape, dtype=int)
    current = mask.copy()
    level = 0
    while current.any():
        depth[current] = level
        shrunk = current.copy()
        shrunk[1:, :] &= current[:-1, :]
        shrunk[:-1, :] &= current[1:, :]
        shrunk[:, 1:] &= current[:, :-1]
        shrunk[:, :-1] &= current[:, 1:]
        shrunk[0, :] = shrunk[-1, :] = False
        shrunk[:, 0] = shrunk[:, -1] = False
        current = shrunk
        level += 1
    masked = np.where(mask, depth, -1)
    i, j = np.unravel_index(int(np.argmax(masked)), mask.shape)
    return int(i), int(j)


def _label_positions(mask: np.ndarray, min_share: float = 0.03) -> list[tuple[int, int]]:
    """Where to write a region's name: the deepest cell of each large component, else the median cell."""
    parts = [p for p in _components(mask) if p.sum() >= min_share * mask.size]
    if parts:
        return [_deepest_cell(p) for p in parts]
    rows, cols = np.nonzero(mask)
    return [(int(np.median(rows)), int(np.median(cols)))] if len(rows) else []


def optima(df: pd.DataFrame, f0: Optional[float] = None, fig: Any = None, robot: Optional[Robot] = None):
    """Fig. 3: best h per phase, its f/f0, its time to lift-off and its peak P_def (log); returns the Figure."""
    robot = robot or Robot()
    f0 = robot.f0 if f0 is None else f0
    best = best_per_phase(df, f0=f0, robot=robot)
    fig = _new_figure(fig, figsize=(7.5, 8.0), layout="constrained")
    axes = fig.subplots(4, 1, sharex=True)
    phase = best["phase"].to_numpy()
    modes = best["mode"].astype(str).to_numpy() if "mode" in best else np.full(len(best), "none")
    columns = [
        (best["h_max"].to_numpy() * 1e3, "best height $h^*$ [mm]"),
        (best["f_ratio"].to_numpy(), "optimal $f^*/f_0$ [-]"),
        (best["t_liftoff"].to_numpy() * 1e3, "time to lift-off [ms]"),
        (best["peak_power"].to_numpy(), "peak $P_{def}$ [W]"),
    ]
    for ax, (values, label) in zip(axes, columns):
        ax.plot(phase, values, color="#555555", lw=0.8, zorder=1)
        for name in MODES:
            sel = modes == name
            if sel.any():
                ax.scatter(phase[sel], values[sel], s=16, color=MODE_COLOURS[name], label=f"{name} jump", zorder=2)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if "amplitude" in best.columns:
        amplitude = float(best["amplitude"].iloc[0])
        axes[0].axhline(10 * amplitude * 1e3, color="k", ls=":", lw=1, label="$10A$")
        axes[3].plot(phase, best["p_def_formula"], color="k", ls="--", lw=1,
                     label="$4\\pi^3 (m_a m_p/m) A^2 f^{*3}$")
    if "peak_power_lab" in best.columns:
        axes[3].plot(phase, best["peak_power_lab"].to_numpy(), color="#999999", lw=1, label="lab-frame velocities")
    axes[1].axhline(1.0, color="k", ls="-.", lw=1, label="$f_0$")
    axes[3].set_yscale("log")
    for ax in axes:
        handles, labels = ax.get_legend_handles_labels()
        keep = [(h, l) for h, l in zip(handles, labels) if ax is axes[0] or not l.endswith(" jump")]
        if keep:
            ax.legend(*zip(*keep), fontsize=8, loc="best", ncol=len(keep) if ax is axes[0] else 1)
    axes[-1].set_xlabel("phase offset $\\phi$ [rad]")
    upper = 2 * math.pi if phase.max() > 1.5 * math.pi else phase.max()
    _phase_axis(axes[-1].xaxis, upper)
    axes[-1].set_xlim(min(0.0, phase.min()) - 0.05, upper + 0.05)
    fig.suptitle("Optimal jump at each phase")
    return fig


def shade_contact_states(ax: Any, t: np.ndarray, x: np.ndarray, robot: Optional[Robot] = None) -> None:
    """Shades the aerial, negative-force and positive-force ground states of x(t) behind the curves
    (on a substrate, pass the spring's extension: x - y_s on a platform, x + z on a granular bed)."""
    t = np.asarray(t, dtype=float)
    state = contact_state(x, robot)
    if len(t) == 0:
        return
    edges = np.flatnonzero(np.diff(state)) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [len(t) - 1]])
    for s, e in zip(starts, ends):
        colour = STATE_COLOURS[state[s]]
        if colour != "#ffffff":
            ax.axvspan(t[s], t[e], color=colour, lw=0, zorder=0)


def power_panel(trajectory: Any, ax: Any = None, t_stop: Optional[float] = None, robot: Optional[Robot] = None,
                title: Optional[str] = None, t_max: Optional[float] = None):
    """One Fig. 4 panel: |x_A'| (black, left) and P_ext (red, right) against t, states shaded; returns the Axes."""
    traj = _trajectory_frame(trajectory)
    if t_max is not None:
        traj = traj[traj["t"] <= t_max]
    ax = _new_axes(ax, figsize=(7.5, 3.0), layout="constrained")
    t = traj["t"].to_numpy()
    shade_contact_states(ax, t, _spring_extension(traj), robot)
    ax.plot(t, np.abs(traj["xA_dot"].to_numpy()), color="k", lw=1.3, label="$|\\dot x_A|$")
    ax.set_ylabel("$|\\dot x_A|$ [m/s]")
    ax.set_xlabel("time $t$ [s]")
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(bottom=0)
    power = ax.twinx()
    power.plot(t, traj["p_ext"].to_numpy(), color="#d62728", lw=1.1, label="$P_{ext}$")
    power.axhline(0, color="#d62728", lw=0.5, alpha=0.5)
    power.set_ylabel("$P_{ext}$ [W]", color="#d62728")
    power.tick_params(axis="y", colors="#d62728")
    if t_stop is not None:
        ax.axvline(t_stop, color="k", ls=":", lw=1.4)
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def _state_patches() -> list:
    """Legend patches of the three contact states."""
    from matplotlib.patches import Patch

    return [Patch(facecolor=c, edgecolor="#777777", lw=0.5, label=l) for c, l in zip(STATE_COLOURS, STATE_LABELS)]


def trajectories(cases: Sequence[tuple[str, Any, Optional[float]]], fig: Any = None, robot: Optional[Robot] = None,
                 t_max: Optional[float] = None):
    """Fig. 4: a power_panel per (title, trajectory, t_stop), stacked, times up to t_max; returns the Figure."""
    from matplotlib.lines import Line2D

    fig = _new_figure(fig, figsize=(7.5, 2.6 * len(cases) + 0.8), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(cases), 1))
    for ax, (title, trajectory, t_stop) in zip(axes, cases):
        power_panel(trajectory, ax=ax, t_stop=t_stop, robot=robot, title=title, t_max=t_max)
        if ax is not axes[-1]:
            ax.set_xlabel("")
    handles = _state_patches() + [
        Line2D([], [], color="k", lw=1.3, label="$|\\dot x_A|$ (left axis)"),
        Line2D([], [], color="#d62728", lw=1.1, label="$P_{ext}$ (right axis)"),
        Line2D([], [], color="k", ls=":", lw=1.4, label="actuator stops, $t=N/f$"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    return fig


def amin_curves(df: pd.DataFrame, f0: Optional[float] = None, ax: Any = None, robot: Optional[Robot] = None,
                continuous_from: float = 10):
    """A_min [mm] against f/f0 (log), one curve per (cycles, phase); N >= continuous_from dashed; returns the Axes."""
    import matplotlib as mpl

    robot = robot or Robot()
    f0 = robot.f0 if f0 is None else f0
    ax = _new_axes(ax, figsize=(7.5, 6.0), layout="constrained")
    palette = mpl.colormaps["tab10"]
    phases = sorted(df["phase"].unique())
    for (cycles, phase), g in df.groupby(["cycles", "phase"], sort=True):
        g = g.sort_values("frequency")
        colour = palette(phases.index(phase) % 10)
        label = f"N = {cycles:g}, $\\phi$ = {format_phase(phase)}"
        if cycles >= continuous_from:
            ax.plot(g["frequency"] / f0, g["amplitude_min"] * 1e3, color=colour, ls="--", lw=1.0, marker="o", ms=3,
                    mfc="none", label=label + " (continuous)")
        else:
            ax.plot(g["frequency"] / f0, g["amplitude_min"] * 1e3, color=colour, lw=1.6, label=label)
    ax.axvline(1.0, color="#555555", ls="-.", lw=1.0, label=f"$f_0$ = {f0:.2f} Hz")
    ax.set_yscale("log")
    ax.set_xlabel("drive frequency $f/f_0$ [-]")
    ax.set_ylabel("minimum lift-off amplitude $A_{min}$ [mm]")
    ax.grid(alpha=0.3, which="major")
    ax.grid(alpha=0.12, which="minor")
    ax.legend(fontsize=8, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False)
    ax.set_title("Minimum amplitude for lift-off")
    return ax


def case_figure(trajectory: Any, t_stop: Optional[float] = None, fig: Any = None, robot: Optional[Robot] = None,
                title: Optional[str] = None):
    """One case's trajectory: positions, the substrate's state (a platform's y_s or a granular
    bed's foot depth z, when the case ran on one), velocities, powers and the motor's force
    against t, states shaded; returns the Figure."""
    traj = _trajectory_frame(trajectory)
    rows = [
        ((("x", "$x$ (spring top)"), ("x_a", "$x_a$ (actuator)")), 1e3, "position [mm]"),
        ((("y_s", "$y_s$ (platform)"),), 1e3, "platform [mm]"),
        ((("z", "$z$ (foot depth)"),), 1e3, "foot depth [mm]"),
        ((("v", "$v = \\dot x$"), ("xA_dot", "$\\dot x_A$"), ("xa_dot", "$\\dot x_a$")), 1.0, "velocity [m/s]"),
        ((("p_def", "$P_{def}$"), ("p_ext", "$P_{ext}$"), ("p_motor", "$P_m$ (motor)")), 1.0, "power [W]"),
        ((("f_motor", "$F_m$ (motor force)"),), 1.0, "force [N]"),
    ]
    rows = [(tuple(c for c in columns if c[0] in traj.columns), scale, label) for columns, scale, label in rows]
    rows = [row for row in rows if row[0]]
    fig = _new_figure(fig, figsize=(7.5, 2.3 * len(rows) + 0.1), layout="constrained")
    axes = fig.subplots(len(rows), 1, sharex=True)
    t = traj["t"].to_numpy()
    extension = _spring_extension(traj)
    for ax, (columns, scale, label) in zip(axes, rows):
        shade_contact_states(ax, t, extension, robot)
        for name, text in columns:
            ax.plot(t, traj[name].to_numpy() * scale, lw=1.1, label=text)
        if t_stop is not None:
            ax.axvline(t_stop, color="k", ls=":", lw=1.2, label="actuator stops")
        ax.axhline(0, color="k", lw=0.4)
        ax.set_ylabel(label)
        ax.legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("time $t$ [s]")
    axes[-1].set_xlim(t[0], t[-1])
    if title:
        fig.suptitle(title)
    return fig


def waveform(result_or_waveform: Any, ax: Any = None, robot: Optional[Robot] = None):
    """The actuation and what the motor delivers: x_a, F_m and P_m against t over [0, T] on three
    stacked Axes (or the three given in ``ax``); returns them. A Waveform is simulated first (on
    ``robot``, the paper's by default) for its force and power."""
    from ._core import Result, Waveform

    if isinstance(result_or_waveform, Waveform):
        import liftoff

        duration = result_or_waveform.duration
        result = liftoff.simulate(waveform=result_or_waveform, robot=robot, trajectory=True,
                                  sample_interval=duration / 2000, time_after_stop=duration / 2000)
    elif isinstance(result_or_waveform, Result):
        result = result_or_waveform
    else:
        raise TypeError(f"waveform(): give a Result or a Waveform, got {type(result_or_waveform).__name__}")
    if result.trajectory is None:
        raise ValueError("waveform(): the Result has no trajectory; simulate with trajectory=True")
    traj = result.trajectory.to_pandas()
    stop = next((e.t for e in result.events if e.kind == "actuator_stop"), float(traj["t"].iloc[-1]))
    traj = traj[traj["t"] <= stop]
    if ax is None:
        fig = _new_figure(None, figsize=(7.0, 6.0), layout="constrained")
        axes = fig.subplots(3, 1, sharex=True)
    else:
        axes = list(ax)
        if len(axes) != 3:
            raise ValueError(f"waveform(): ax must hold 3 Axes (x_a, F_m, P_m), got {len(axes)}")
    t = traj["t"].to_numpy()
    extension = _spring_extension(traj)
    for axis, (column, scale, label, colour) in zip(axes, [("x_a", 1e3, "$x_a$ [mm]", "#1b6ac9"),
                                                            ("f_motor", 1.0, "$F_m$ [N]", "#d95f02"),
                                                            ("p_motor", 1.0, "$P_m$ [W]", "#1b9e77")]):
        shade_contact_states(axis, t, extension, robot)
        axis.plot(t, traj[column].to_numpy() * scale, color=colour, lw=1.2)
        axis.axhline(0, color="k", lw=0.4)
        axis.set_ylabel(label)
    axes[0].set_title(f"peak force {result.peak_force:.3g} N, peak power {result.peak_motor_power:.3g} W, "
                      f"positive work {result.positive_work:.3g} J, {result.n_impulses} impulses", fontsize=9)
    axes[-1].set_xlabel("time $t$ [s]")
    axes[-1].set_xlim(t[0], t[-1])
    return axes
