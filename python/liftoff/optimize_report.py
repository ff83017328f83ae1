"""Figures, report.md and files of an optimisation (`liftoff optimize --out DIR`), and the main
job's "Beyond the sine" section (`liftoff paper`)."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

from .optimize import OptimizeResult, optimize

__all__ = ["optimum_figure", "pareto_figure", "render_optimize", "write_optimize", "beyond_the_sine",
           "BEYOND_BUDGETS"]

_LABELS = {"height": ("h_max", "jump height h_max", 1e3, "mm"),
           "liftoff_time": ("t_liftoff", "time to lift-off t_liftoff", 1e3, "ms"),
           "positive_work": ("positive_work", "positive work", 1.0, "J"),
           "efficiency": ("efficiency", "efficiency m g h / W+", 1.0, ""),
           "pareto": ("h_max", "highest jump on the front", 1e3, "mm")}


def _save(fig: Any, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=130)
    plt.close(fig)


def optimum_figure(opt: OptimizeResult, title: Optional[str] = None):
    """x_a, F_m, P_m and x(t) of the optimum (left) and the baseline (right), side by side; returns the Figure."""
    import matplotlib.pyplot as plt

    from . import plots

    cases = [(f"optimum ({opt.family})", opt.result), ("baseline (best sine)", opt.baseline_result)]
    cases = [(name, r) for name, r in cases if r is not None]
    fig = plt.figure(figsize=(5.2 * len(cases), 8.6), layout="constrained")
    axes = np.atleast_2d(fig.subplots(4, len(cases), sharex="col", squeeze=False))
    for j, (name, r) in enumerate(cases):
        plots.waveform(r, ax=list(axes[:3, j]))
        traj = r.trajectory.to_pandas()
        ax = axes[3, j]
        ax.plot(traj["t"], traj["x"] * 1e3, color="k", lw=1.2)
        ax.axhline(0, color="k", lw=0.4)
        ax.set_ylabel("$x$ [mm]")
        ax.set_xlabel("time $t$ [s]")
        ax.set_xlim(0, float(traj["t"].iloc[-1]))
        axes[0, j].set_title(f"{name}: h = {r.h_max * 1e3:.2f} mm, lift-off {r.t_liftoff * 1e3:.1f} ms\n"
                             f"peak |F_m| {r.peak_force:.3g} N, W+ {r.positive_work:.3g} J", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def pareto_figure(opt: OptimizeResult, title: Optional[str] = None):
    """The front of h_max against positive work, every feasible evaluation grey, the best sine marked."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.6), layout="constrained")
    h = opt.history
    feasible = h[h["feasible"] & (h["h_max"] > 0)]
    ax.scatter(feasible["positive_work"], feasible["h_max"] * 1e3, s=4, color="0.75", label="feasible evaluations")
    if opt.front is not None and len(opt.front):
        front = opt.front.sort_values("positive_work")
        ax.plot(front["positive_work"], front["h_max"] * 1e3, "o-", ms=3, color="#1b6ac9",
                label=f"front ({opt.family}, {len(front)} points)")
    if opt.baseline_result is not None:
        b = opt.baseline_result
        ax.plot([b.positive_work], [b.h_max * 1e3], "*", ms=12, color="#d95f02", label="best sine (height)")
    ax.set_xlabel("positive work $W_+$ [J]")
    ax.set_ylabel("jump height $h_{max}$ [mm]")
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return fig


def _limits_text(opt: OptimizeResult) -> str:
    d = opt.limits.to_dict()
    parts = []
    if d["stroke"] is not None:
        parts.append(f"stroke [{d['stroke'][0] * 1e3:g}, {d['stroke'][1] * 1e3:g}] mm")
    for key, label, unit in (("max_speed", "|x_a'|", "m/s"), ("max_acceleration", "|x_a''|", "m/s²"),
                             ("max_force", "|F_m|", "N"), ("max_power", "|P_m|", "W")):
        if d[key] is not None:
            parts.append(f"{label} <= {d[key]:.6g} {unit}")
    return ", ".join(parts) if parts else "none"


def _case_rows(opt: OptimizeResult) -> list:
    rows = ["| | optimum | best sine | ratio |", "|---|---|---|---|"]
    if opt.result is None:
        return rows[:0]
    for name, label, scale, unit in (("h_max", "h_max", 1e3, "mm"), ("t_liftoff", "t_liftoff", 1e3, "ms"),
                                     ("positive_work", "positive work", 1.0, "J"),
                                     ("efficiency", "efficiency", 1.0, ""),
                                     ("peak_force", "peak \\|F_m\\|", 1.0, "N"),
                                     ("peak_motor_power", "peak P_m", 1.0, "W"), ("n_impulses", "impulses", 1, "")):
        a = getattr(opt.result, name)
        b = getattr(opt.baseline_result, name) if opt.baseline_result is not None else math.nan
        ratio = a / b if b not in (0,) and math.isfinite(b) and name != "n_impulses" else math.nan
        fmt = (lambda v: f"{v * scale:.5g} {unit}".strip()) if name != "n_impulses" else (lambda v: f"{v:g}")
        rows.append(f"| {label} | {fmt(a)} | {fmt(b) if math.isfinite(b) else '-'} | "
                    f"{f'{ratio:.4f}' if math.isfinite(ratio) else '-'} |")
    return rows


def _waveform_text(w: Any) -> str:
    d = w.to_dict()
    if d["family"] == "sine":
        return (f"sine: A = {d['amplitude'] * 1e3:.6g} mm, f = {d['frequency']:.8g} Hz, φ = {d['phase']:.6g} rad, "
                f"N = {d['cycles']:g}")
    if d["family"] == "harmonics":
        terms = ", ".join(f"{a * 1e3:.4g} mm @ {p:.4g}" for a, p in zip(d["amplitudes"], d["phases"]))
        return (f"harmonics: f = {d['frequency']:.6g} Hz, N = {d['cycles']:g} (T = {w.duration * 1e3:.2f} ms), "
                f"offset {d['offset'] * 1e3:.4g} mm; terms (A_k @ φ_k): {terms}")
    return f"cubic spline: {w.pieces} pieces over T = {w.duration * 1e3:.2f} ms (optimum.json has its coefficients)"


def render_optimize(opt: OptimizeResult, command: Optional[str] = None, figures: tuple = ("optimum.png",),
                    heading: str = "#") -> str:
    """report.md of one optimisation: the objective, the limits, the optimum against the baseline,
    the search's history and the time taken."""
    name, label, scale, unit = _LABELS[opt.objective]
    s = opt.settings
    lines = [f"{heading} liftoff optimize: {opt.objective} over {opt.family}", ""]
    if command:
        lines += [f"`{command}`", ""]
    lines += [
        f"- objective: **{opt.objective}** ({label})"
        + (f", subject to h_max >= {opt.target * 1e3:.5g} mm" if opt.target is not None else ""),
        f"- family: **{opt.family}** (parameters {', '.join(s.get('parameters', []))}); start at rest: "
        f"{s.get('start_at_rest')}",
        f"- limits: {_limits_text(opt)}",
    ]
    if opt.substrate is not None and opt.substrate.kind != "rigid":
        lines.append(f"- substrate: `{opt.substrate!r}` (CVODE: no closed forms on it)")
    lines += [
        f"- search: {'NSGA-II (pymoo)' if opt.objective == 'pareto' else 'CMA-ES (cma) with IPOP restarts'}, "
        f"seed {s.get('seed')}, budget {s.get('budget')}, {opt.evaluations} evaluations"
        + ("" if opt.objective == "pareto" else f", {opt.runs} CMA-ES runs")
        + f"; baseline: {len(opt.baseline_history)} evaluations over the sine family",
        f"- status: **{opt.status}**" + (f": {opt.message}" if opt.message else ""),
        "",
    ]
    if opt.waveform is not None:
        lines += [f"Optimum: {_waveform_text(opt.waveform)}.", ""]
    if opt.baseline is not None:
        lines += [f"Baseline: {_waveform_text(opt.baseline)}.", ""]
    lines += _case_rows(opt)
    if opt.result is not None:
        lines += ["", f"Both re-simulated with CVODE at rtol 1e-11 and checked with `check_limits` on the robot. "
                      f"Ratio of the objective: **{opt.ratio:.4f}**.", ""]
    h = opt.history
    if len(h):
        feasible = h["feasible"].to_numpy()
        best = h["best"].to_numpy()
        marks = sorted({min(len(h), n) for n in (len(h) // 20, len(h) // 10, len(h) // 4, len(h) // 2, len(h))
                        if n > 0})
        lines += ["History (best feasible objective after n evaluations):", "", "| evaluations | best |", "|---|---|"]
        for n in marks:
            v = best[n - 1]
            value = -v if opt.objective in ("height", "pareto", "efficiency") else v
            lines.append(f"| {n} | {value * scale:.6g} {unit} |" if math.isfinite(v) else f"| {n} | none feasible |")
        lines += ["", f"{int(feasible.sum())} of {len(h)} evaluations met the limits"
                      + (" and the target" if opt.target is not None else "") + ".", ""]
    if opt.front is not None and len(opt.front):
        lines += [f"Front: {len(opt.front)} non-dominated feasible jumps, h_max from "
                  f"{opt.front['h_max'].min() * 1e3:.4g} to {opt.front['h_max'].max() * 1e3:.4g} mm, positive work "
                  f"{opt.front['positive_work'].min():.4g} to {opt.front['positive_work'].max():.4g} J.", ""]
    elif opt.front is not None:
        lines += ["Front: empty (no feasible jump).", ""]
    t = opt.timings
    lines += ["Time [s]:", "", "| total | baseline search | candidates (waveforms, limit checks) | simulation (batches) "
              "| search's own (CMA-ES / NSGA-II, Python) | verification |", "|---|---|---|---|---|---|",
              f"| {t['total']:.2f} | {t['baseline']:.2f} | {t['candidates']:.2f} | {t['simulation']:.2f} | "
              f"{t['search']:.2f} | {t['verification']:.2f} |", ""]
    for fig in figures:
        lines += [f"![{fig}]({fig})", ""]
    return "\n".join(lines)


def write_optimize(opt: OptimizeResult, out: Path, command: Optional[str] = None) -> list:
    """Writes optimum.json (the waveform; `liftoff simulate --waveform` reads it), report.md,
    optimum.png, history.csv and, for pareto, pareto.png and front.csv into `out`; returns the names."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    if opt.waveform is not None:
        opt.waveform.save(out / "optimum.json")
        written.append("optimum.json")
    if opt.baseline is not None:
        opt.baseline.save(out / "baseline.json")
        written.append("baseline.json")
    figures = []
    if opt.result is not None or opt.baseline_result is not None:
        _save(optimum_figure(opt, title=f"{opt.objective} over {opt.family}; limits: {_limits_text(opt)}"),
              out / "optimum.png")
        figures.append("optimum.png")
    if opt.objective == "pareto":
        _save(pareto_figure(opt, title=f"h_max against positive work ({opt.family})"), out / "pareto.png")
        figures.append("pareto.png")
        front = opt.front.copy()
        front["waveform"] = [json.dumps(w) for w in front["waveform"]]
        front.to_csv(out / "front.csv")
        written.append("front.csv")
    opt.history.to_csv(out / "history.csv")
    (out / "report.md").write_text(render_optimize(opt, command, tuple(figures)), encoding="utf-8")
    return written + figures + ["history.csv", "report.md"]


# --- the main job's section ----------------------------------------------------------------------

BEYOND_BUDGETS = {"height": 3000, "liftoff_time": 1500, "positive_work": 1500, "pareto": 1200}
"""Evaluations of each search in `liftoff paper`'s "Beyond the sine" (the baseline sine searches take
at most as many again each)."""
BEYOND_FAMILY = dict(family="harmonics", terms=6, bounds={"frequency": (3.0, 12.0)})
"""The family of "Beyond the sine": a 6-term cosine series on [0, T] that starts and stops at rest,
with T = 1/(2f) from 42 to 167 ms (base f in [3, 12] Hz): it brackets the best sine's 58 ms, and a
drive much shorter than the jump's ~35 ms to lift-off has no time to load the spring."""


def beyond_the_sine(best_single: Any, robot: Any, out: Path, threads: Optional[int] = None,
                    log: Callable[[str], None] = print, budgets: Optional[dict] = None) -> dict:
    """Runs the four searches of "Beyond the sine" under the best single jump's own stroke (±A) and
    peak motor force, writes their figures into `out`; returns the section's markdown and timings.

    `best_single` is a Result row (a pandas Series with frequency, amplitude, phase, h_max,
    peak_force) of the paper's best single jump, as measured in the run.
    """
    from .limits import ActuatorLimits

    budgets = dict(BEYOND_BUDGETS if budgets is None else budgets)
    amplitude = float(best_single["amplitude"])
    limits = ActuatorLimits(stroke=(-amplitude, amplitude), max_force=float(best_single["peak_force"]))
    runs = {}
    timings = {}
    for objective in ("height", "liftoff_time", "positive_work", "pareto"):
        log(f"[beyond] {objective} over a 6-term cosine series, budget {budgets[objective]}")
        t = time.perf_counter()
        runs[objective] = optimize(objective, limits=limits, robot=robot, budget=budgets[objective], seed=0,
                                   threads=threads, progress=False, **BEYOND_FAMILY)
        timings[objective] = time.perf_counter() - t
    out = Path(out)
    for objective, opt in runs.items():
        if opt.result is not None:
            _save(optimum_figure(opt, title=f"{objective}: optimum against the best sine"),
                  out / f"beyond_{objective}.png")
    _save(pareto_figure(runs["pareto"], title="h_max against positive work"), out / "beyond_front.png")
    for objective, opt in runs.items():
        if opt.waveform is not None:
            opt.waveform.save(out / f"beyond_{objective}.json")
    f = float(best_single["frequency"])
    lines = [
        "## Beyond the sine",
        "",
        "The paper's open question, \"a non-sinusoidal actuation could improve jump height, take off time, or "
        "efficiency\", asked under the actuator limits of its best single jump (φ = "
        f"{float(best_single['phase']):.4g} rad, f = {f:.4g} Hz, h = {float(best_single['h_max']) * 1e3:.2f} mm), "
        f"measured in this run: stroke ±{amplitude * 1e3:g} mm and peak motor force "
        f"{limits.max_force:.4f} N. The family is a 6-term cosine series on [0, T] "
        "(`harmonics` with N = 1/2 and phases π/2 or 3π/2, base f in [3, 12] Hz: T from 42 to 167 ms), which "
        "starts and stops at rest; each search is "
        "seeded with 0 and compared with the best sine under the same limits, found by the same search over "
        "the sine family. Budgets (evaluations): "
        + ", ".join(f"{k} {v}" for k, v in budgets.items()) + "; the baseline sine searches take at most as many "
        "again. Every optimum is re-simulated with CVODE at rtol 1e-11 and checked with `check_limits`.",
        "",
        "| search | optimum | best sine | ratio | evaluations | seconds |",
        "|---|---|---|---|---|---|",
    ]
    for objective, opt in runs.items():
        name, label, scale, unit = _LABELS[objective]
        if opt.result is None:
            lines.append(f"| {objective} | {opt.status} | - | - | {opt.evaluations} | {timings[objective]:.1f} |")
            continue
        base = opt.baseline_value
        lines.append(f"| {label}{' at the best sine height' if opt.target is not None else ''} | "
                     f"{opt.value * scale:.5g} {unit} | {base * scale:.5g} {unit} | {opt.ratio:.4f} | "
                     f"{opt.evaluations} | {timings[objective]:.1f} |")
    h = runs["height"]
    if h.result is not None:
        r, b = h.result, h.baseline_result
        lines += ["", f"The highest jump lifts off at {r.t_liftoff * 1e3:.1f} ms against {b.t_liftoff * 1e3:.1f} ms "
                      f"and needs {r.positive_work:.4f} J of positive work against {b.positive_work:.4f} J "
                      f"(peak force {r.peak_force:.3f} N). Its waveform: {_waveform_text(h.waveform)}."]
    front = runs["pareto"].front
    if front is not None and len(front):
        lines += ["", f"The front has {len(front)} verified non-dominated jumps from {front['h_max'].min() * 1e3:.3g} "
                      f"to {front['h_max'].max() * 1e3:.3g} mm, at {front['positive_work'].min():.3g} to "
                      f"{front['positive_work'].max():.3g} J of positive work."]
    lines += [""]
    for objective in runs:
        if (out / f"beyond_{objective}.png").exists():
            lines += [f"![beyond_{objective}.png](beyond_{objective}.png)", "",
                      f"{objective}: x_a, F_m, P_m and x(t) of the optimum (left) and the best sine (right).", ""]
    lines += ["![beyond_front.png](beyond_front.png)", "", "h_max against positive work: the front (NSGA-II), "
              "every feasible evaluation, and the best sine.", ""]
    return {"markdown": "\n".join(lines), "timings": timings, "runs": runs}
