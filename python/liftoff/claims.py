"""The paper's claims (MODEL.md, "What the paper reports"), each checked against a study's results."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pandas as pd

from .analysis import best_per_phase, deformation_power_formula, format_phase
from .study import StudyResults

__all__ = ["Claim", "evaluate_claims"]

#: "Nearly 10 A": within 25 % of 10 A.
NEAR_TEN = (7.5, 12.5)
#: "Nearly an order of magnitude": a ratio of at least 5.
NEAR_ORDER = 5.0
#: "At f0": within this fraction of f0 (several scan steps).
AT_F0 = 0.05


@dataclass
class Claim:
    """One row of the claims table."""

    claim: str
    """The paper's statement, as the report words it."""
    computed: str
    """What this run computed for it, in words and numbers."""
    holds: bool
    """Whether the computed numbers meet the criterion."""
    criterion: str
    """The test applied, e.g. "ratio single / stutter >= 5"."""


def _phi(phase: float) -> str:
    return f"φ = {format_phase(phase)}"


def _circular_maxima(values: np.ndarray) -> np.ndarray:
    """Indices of strict local maxima of a periodic sequence (at least half the global maximum)."""
    left, right = np.roll(values, 1), np.roll(values, -1)
    peaks = (values > left) & (values >= right) & (values >= 0.5 * values.max())
    return np.flatnonzero(peaks)


def _argmin_range(group: pd.DataFrame, f0: float) -> tuple[float, float, float]:
    """(lowest A_min, lowest f/f0 attaining it, highest f/f0 attaining it) of one A_min curve."""
    valid = group.dropna(subset=["amplitude_min"])
    lowest = valid["amplitude_min"].min()
    at = valid.loc[np.isclose(valid["amplitude_min"], lowest, rtol=0, atol=1e-12), "frequency"] / f0
    return float(lowest), float(at.min()), float(at.max())


def evaluate_claims(results: StudyResults) -> list[Claim]:
    """Every claim of the paper, computed from this study's tables."""
    checks: list[Callable[[StudyResults], list[Claim]]] = [
        _two_maxima, _modes_by_phase, _ten_amplitudes, _half_pi_optimum, _lift_off_time, _peak_power,
        _multi_jumps, _amin_continuous, _amin_single, _amin_below_4mm,
    ]
    return [claim for check in checks for claim in check(results)]


def _best(results: StudyResults) -> pd.DataFrame:
    return best_per_phase(results.scan, f0=results.f0, robot=results.robot)


def _maxima(results: StudyResults) -> tuple[pd.DataFrame, pd.Series | None, pd.Series | None]:
    """The per-phase optima, and the stutter and single maxima of h*(φ) (the highest one of each mode)."""
    best = _best(results)
    peaks = best.iloc[_circular_maxima(best["h_max"].to_numpy())]
    tops = []
    for mode in ("stutter", "single"):
        of_mode = peaks[peaks["mode"].astype(str) == mode]
        tops.append(of_mode.loc[of_mode["h_max"].idxmax()] if len(of_mode) else None)
    return best, tops[0], tops[1]


def _describe(row: pd.Series | None, results: StudyResults) -> str:
    if row is None:
        return "none"
    a = results.config.amplitude
    return f"{row['mode']} at {_phi(row['phase'])}, f/f0 = {row['f_ratio']:.3f}, h = {row['h_max'] / a:.2f} A"


def _two_maxima(results: StudyResults) -> list[Claim]:
    best = _best(results)
    peaks = best.iloc[_circular_maxima(best["h_max"].to_numpy())]
    text = "; ".join(_describe(row, results) for _, row in peaks.iterrows()) or "no maximum"
    modes = set(peaks["mode"].astype(str))
    holds = len(peaks) == 2 and modes == {"single", "stutter"} and bool((abs(peaks["f_ratio"] - 1) > AT_F0).all())
    return [Claim(
        "A = 4 mm, N = 1: two broad maxima of jump height, neither at f0",
        f"{len(peaks)} maxima of the best height over phase: {text}",
        holds,
        f"exactly two local maxima of h*(φ) (≥ half the highest), one stutter and one single, "
        f"each with |f*/f0 - 1| > {AT_F0}",
    )]


def _modes_by_phase(results: StudyResults) -> list[Claim]:
    best = _best(results)
    modes = best["mode"].astype(str)
    low = best["phase"] < math.pi
    stutter, single = best[modes == "stutter"], best[modes == "single"]
    claims = [Claim(
        "stutter jumps are the best jumps at low φ",
        f"{int((modes[low] == 'stutter').sum())} of {int(low.sum())} phases φ < π have a stutter jump as their "
        f"highest jump",
        bool(low.any() and (modes[low] == "stutter").all()),
        "every phase φ < π",
    )]
    if len(single):
        span = f"single jumps are the best at {len(single)} phases, {_phi(single['phase'].min())} to " \
               f"{_phi(single['phase'].max())}"
    else:
        span = "no phase has a single jump as its best"
    claims.append(Claim(
        "single jumps are the best jumps at large φ",
        span,
        bool(len(single) and (single["phase"] > math.pi).all()),
        "some phases, all with φ > π",
    ))
    below = stutter["f_ratio"] < 1
    worst = stutter.loc[stutter["f_ratio"].idxmax()] if len(stutter) else None
    claims.append(Claim(
        "the optimal f of stutter jumps is below f0",
        f"{int(below.sum())} of {len(stutter)} stutter-optimal phases have f*/f0 < 1; highest f*/f0 = "
        + (f"{worst['f_ratio']:.3f} at {_phi(worst['phase'])}" if worst is not None else "n/a"),
        bool(len(stutter) and below.all()),
        "f*/f0 < 1 at every phase whose best jump is a stutter jump",
    ))
    above = single["f_ratio"] > 1
    lowest = single.loc[single["f_ratio"].idxmin()] if len(single) else None
    claims.append(Claim(
        "the optimal f of single jumps is above f0",
        f"{int(above.sum())} of {len(single)} single-optimal phases have f*/f0 > 1; lowest f*/f0 = "
        + (f"{lowest['f_ratio']:.3f} at {_phi(lowest['phase'])}" if lowest is not None else "n/a"),
        bool(len(single) and above.all()),
        "f*/f0 > 1 at every phase whose best jump is a single jump",
    ))
    persist = stutter[(stutter["phase"] > math.pi) & (stutter["phase"] < 1.5 * math.pi)]
    last = float(persist["phase"].max()) if len(persist) else float("nan")
    claims.append(Claim(
        "stutter jumps persist to phases somewhat above π",
        f"highest phase in (π, 3π/2) whose best jump is a stutter jump: "
        + (f"{_phi(last)} ({last / math.pi:.3f} π)" if len(persist) else "none"),
        bool(len(persist)),
        "some phase in (π, 3π/2) has a stutter jump as its best",
    ))
    return claims


def _ten_amplitudes(results: StudyResults) -> list[Claim]:
    best, top_stutter, top_single = _maxima(results)
    a = results.config.amplitude
    lo, hi = NEAR_TEN
    tops = [row for row in (top_stutter, top_single) if row is not None]
    ratios = [row["h_max"] / a for row in tops]
    per_phase = best["h_max"] / a
    return [
        Claim(
            "the maximum jump heights (the two maxima of h*(φ)) are nearly 10 A",
            ", ".join(f"{row['mode']}: h = {row['h_max'] * 1e3:.2f} mm = {row['h_max'] / a:.2f} A" for row in tops),
            bool(ratios) and all(lo <= r <= hi for r in ratios),
            f"both maxima within {lo:g} A to {hi:g} A",
        ),
        Claim(
            "maximum h at each phase is nearly 10 A (literal reading)",
            f"h*(φ)/A ranges from {per_phase.min():.2f} ({_phi(best.loc[per_phase.idxmin(), 'phase'])}) to "
            f"{per_phase.max():.2f} over {len(best)} phases",
            bool((per_phase >= lo).all() and (per_phase <= hi).all()),
            f"every phase within {lo:g} A to {hi:g} A",
        ),
    ]


def _half_pi_optimum(results: StudyResults) -> list[Claim]:
    scan = results.half_pi
    stutter = scan[scan["mode"].astype(str) == "stutter"]
    if not len(stutter):
        return [Claim("at φ = π/2 the optimal stutter jump is at f/f0 ≈ 0.72", "no stutter jump in the scan", False,
                      "|f*/f0 - 0.72| ≤ 0.02")]
    row = stutter.loc[stutter["h_max"].idxmax()]
    ratio = row["frequency"] / results.f0
    step = float(np.diff(results.config.half_pi_ratios).mean()) if len(results.config.half_pi_ratios) > 1 else 0.0
    return [Claim(
        "at φ = π/2 the optimal stutter jump is at f/f0 ≈ 0.72",
        f"f*/f0 = {ratio:.3f} (f = {row['frequency']:.3f} Hz, h = {row['h_max'] * 1e3:.2f} mm; "
        f"scan step {step:.4f} f0)",
        bool(abs(ratio - 0.72) <= 0.02),
        "|f*/f0 - 0.72| ≤ 0.02",
    )]


def _lift_off_time(results: StudyResults) -> list[Claim]:
    best, top_stutter, top_single = _maxima(results)
    modes = best["mode"].astype(str)
    single_t = best.loc[modes == "single", "t_liftoff"]
    stutter_t = best.loc[modes == "stutter", "t_liftoff"]
    if top_stutter is None or top_single is None:
        return [Claim("time to lift-off is shorter for single jumps than for stutter jumps",
                      "no stutter or no single maximum of h*(φ)", False, "both maxima exist")]
    return [Claim(
        "time to lift-off is shorter for single jumps than for stutter jumps",
        f"at the maxima: single {top_single['t_liftoff'] * 1e3:.1f} ms, stutter {top_stutter['t_liftoff'] * 1e3:.1f} ms;"
        f" over the per-phase optima: single {single_t.min() * 1e3:.1f}-{single_t.max() * 1e3:.1f} ms, "
        f"stutter {stutter_t.min() * 1e3:.1f}-{stutter_t.max() * 1e3:.1f} ms",
        bool(single_t.max() < stutter_t.min()),
        "every single-jump optimum lifts off before every stutter-jump optimum",
    )]


def _peak_power(results: StudyResults) -> list[Claim]:
    _, top_stutter, top_single = _maxima(results)
    if top_stutter is None or top_single is None:
        return [Claim("the stutter jump needs nearly an order of magnitude less peak power",
                      "no stutter or no single maximum of h*(φ)", False, "both maxima exist")]
    ratio = top_single["peak_power"] / top_stutter["peak_power"]
    lab = top_single["peak_power_lab"] / top_stutter["peak_power_lab"]
    a = results.config.amplitude
    p_single = float(deformation_power_formula(top_single["frequency"], a, results.robot))
    p_stutter = float(deformation_power_formula(top_stutter["frequency"], a, results.robot))
    worst = max(abs(top_single["peak_power"] / p_single - 1.0), abs(top_stutter["peak_power"] / p_stutter - 1.0))
    return [
        Claim(
            "the stutter jump needs nearly an order of magnitude less peak power (P_def in the centre-of-mass "
            "frame, MODEL.md)",
            f"peak P_def at the two maxima: single {top_single['peak_power']:.3f} W, stutter "
            f"{top_stutter['peak_power']:.3f} W; ratio {ratio:.2f} (with lab-frame velocities: "
            f"{top_single['peak_power_lab']:.3f} W and {top_stutter['peak_power_lab']:.3f} W, ratio {lab:.2f})",
            bool(ratio >= NEAR_ORDER),
            f"ratio single / stutter ≥ {NEAR_ORDER:g}",
        ),
        Claim(
            "the peak power is the paper's closed form 4π³ (m_a m_p/m) A² f³",
            f"single {p_single:.3f} W (f = {top_single['frequency']:.2f} Hz), stutter {p_stutter:.3f} W "
            f"(f = {top_stutter['frequency']:.2f} Hz); largest relative difference from peak_power {worst:.1e}",
            bool(worst <= 1e-12),
            "relative difference ≤ 1e-12 (exact for N ≥ 1/2: the drive then spans a maximum)",
        ),
    ]


def _multi_jumps(results: StudyResults) -> list[Claim]:
    grid = results.grid
    multi = grid[grid["mode"].astype(str) == "multi"]
    ratio = multi["frequency"] / results.f0
    return [Claim(
        "multi-jumps occur at low f (sub-resonant harmonics)",
        f"{len(multi)} of {len(grid)} Fig. 2 cases are multi-jumps"
        + (f", at f/f0 = {ratio.min():.3f} to {ratio.max():.3f} (f = {multi['frequency'].min():.2f}-"
           f"{multi['frequency'].max():.2f} Hz)" if len(multi) else ""),
        bool(len(multi) and (ratio < 0.5).all()),
        "some multi-jumps, all at f < f0/2",
    )]


def _curves(results: StudyResults, cycles: float) -> list[tuple[float, float, float, float]]:
    """(phase, lowest A_min, f/f0 range attaining it) per phase of the A_min curves at `cycles`."""
    table = results.amin[np.isclose(results.amin["cycles"], cycles)]
    return [(float(phase),) + _argmin_range(group, results.f0) for phase, group in table.groupby("phase")]


def _spacing(frequencies: np.ndarray, f0: float) -> float:
    """The largest step of a frequency grid, as a fraction of f0."""
    return float(np.diff(np.sort(frequencies)).max() / f0) if len(frequencies) > 1 else 0.0


def _amin_continuous(results: StudyResults) -> list[Claim]:
    config = results.config
    curves = _curves(results, config.continuous_cycles)
    half_step = 0.5 * _spacing(config.continuous_frequencies[np.abs(config.continuous_frequencies / results.f0 - 1)
                                                               < 0.2], results.f0)
    text = "; ".join(f"{_phi(p)}: {a * 1e6:.2f} µm at f/f0 = {lo:.3f}-{hi:.3f}" for p, a, lo, hi in curves)
    at_f0 = all(lo - half_step - AT_F0 / 5 <= 1 <= hi + half_step + AT_F0 / 5 for _, _, lo, hi in curves)
    lows = [a for _, a, _, _ in curves]
    spread = max(lows) - min(lows) if lows else float("nan")
    overlap = max(lo for _, _, lo, _ in curves) <= min(hi for _, _, _, hi in curves) if curves else False
    return [
        Claim(
            f"continuous driving (N = {config.continuous_cycles:g}): the minimum of A_min over f sits at f0",
            text,
            bool(curves) and at_f0,
            f"f0 inside the range of f attaining the lowest A_min (± half a grid step + {AT_F0 / 5:g} f0) at every "
            f"phase",
        ),
        Claim(
            f"continuous driving (N = {config.continuous_cycles:g}): that minimum does not depend on φ",
            f"lowest A_min spread over {len(curves)} phases: {spread * 1e6:.2f} µm "
            f"(resolution {config.resolution * 1e6:.2f} µm); argmin ranges "
            + ("overlap" if overlap else "do not overlap"),
            bool(curves) and spread <= config.resolution + 1e-12 and overlap,
            "spread ≤ one encoder step and the argmin ranges overlap",
        ),
    ]


def _amin_single(results: StudyResults) -> list[Claim]:
    config = results.config
    curves = _curves(results, config.cycles)
    half_step = 0.5 * _spacing(config.amin_frequencies, results.f0)
    text = "; ".join(f"{_phi(p)}: {a * 1e3:.4f} mm at f/f0 = {lo:.3f}-{hi:.3f}" for p, a, lo, hi in curves)
    not_f0 = all(not (lo - half_step <= 1 <= hi + half_step) for _, _, lo, hi in curves)
    middles = [(lo + hi) / 2 for _, _, lo, hi in curves]
    lows = [a for _, a, _, _ in curves]
    moves = (max(middles) - min(middles) > 4 * half_step) or (max(lows) - min(lows) > config.resolution + 1e-12)
    return [
        Claim(
            f"N = {config.cycles:g}: the smallest A_min(f) is not at f0",
            text,
            bool(curves) and not_f0,
            "f0 outside the range of f attaining the lowest A_min (± half a grid step) at every phase",
        ),
        Claim(
            f"N = {config.cycles:g}: the smallest A_min(f) varies with φ",
            f"centres of the argmin ranges: {', '.join(f'{m:.3f}' for m in middles)} f0; lowest values "
            f"{min(lows) * 1e3:.4f}-{max(lows) * 1e3:.4f} mm",
            bool(curves) and moves,
            "argmin centres differ by more than two grid steps, or the lowest values by more than one encoder step",
        ),
    ]


def _amin_below_4mm(results: StudyResults) -> list[Claim]:
    config = results.config
    table = results.amin[np.isclose(results.amin["cycles"], config.cycles) & (results.amin["frequency"] > 3.5)]
    worst = table["amplitude_min"].max()
    missing = int(table["amplitude_min"].isna().sum())
    return [Claim(
        "(paper text) A = 4 mm is above A_min(f) for f > 3.5 Hz",
        f"highest A_min at f > 3.5 Hz over {table['phase'].nunique()} phases: {worst * 1e3:.3f} mm"
        + (f"; {missing} cases no lift-off at A = {config.amplitude_max * 1e3:g} mm" if missing else ""),
        bool(len(table) and missing == 0 and worst < config.amplitude),
        f"A_min < {config.amplitude * 1e3:g} mm at every f > 3.5 Hz and phase of the A_min curves",
    )]
