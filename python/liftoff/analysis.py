"""Small reductions of sweep tables shared by the figures and the paper's claims."""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Optional

import numpy as np
import pandas as pd

from ._core import MODES, Robot

__all__ = [
    "MODES",
    "best_per_phase",
    "contact_state",
    "deformation_power_formula",
    "format_phase",
    "mode_codes",
]


def mode_codes(mode: pd.Series) -> np.ndarray:
    """Integer codes of a `mode` column (strings or categorical) in the order of liftoff.MODES."""
    return pd.Categorical(mode, categories=list(MODES)).codes.astype(int)


def deformation_power_formula(frequency: np.ndarray | float, amplitude: np.ndarray | float,
                              robot: Optional[Robot] = None) -> np.ndarray:
    """The paper's closed form of the peak deformation power, 4 pi^3 (m_a m_p / m) A^2 f^3 [W]."""
    robot = robot or Robot()
    f = np.asarray(frequency, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    return 4 * math.pi**3 * (robot.m_a * robot.m_p / robot.m) * a**2 * f**3


def best_per_phase(df: pd.DataFrame, f0: Optional[float] = None, robot: Optional[Robot] = None) -> pd.DataFrame:
    """One row per phase: the case with the highest h_max over frequency, plus f/f0 and the P_def formula.

    Rows of `df` with several amplitudes or cycles should be filtered first. Phases where nothing
    lifts off keep their best (zero-height) row.
    """
    missing = {"frequency", "phase", "h_max"} - set(df.columns)
    if missing:
        raise ValueError(f"df: missing columns {sorted(missing)}")
    robot = robot or Robot()
    f0 = robot.f0 if f0 is None else f0
    best = df.loc[df.groupby("phase", sort=True)["h_max"].idxmax()].reset_index(drop=True)
    best["f_ratio"] = best["frequency"] / f0
    if "amplitude" in best.columns:
        best["p_def_formula"] = deformation_power_formula(best["frequency"], best["amplitude"], robot)
    return best


def contact_state(x: np.ndarray, robot: Optional[Robot] = None) -> np.ndarray:
    """0 aerial (x > 0), 1 negative-force ground state (-m g/k < x <= 0), 2 positive-force ground state."""
    robot = robot or Robot()
    x = np.asarray(x, dtype=float)
    x_static = -robot.m * robot.g / robot.k
    return np.where(x > 0, 0, np.where(x > x_static, 1, 2))


def format_phase(phase: float) -> str:
    """A phase as a readable multiple of pi, e.g. 'π/2', '3π/2', '0', or '1.23π'."""
    ratio = phase / math.pi
    frac = Fraction(ratio).limit_denominator(12)
    if abs(float(frac) - ratio) > 1e-9:
        return f"{ratio:.3g}π"
    if frac == 0:
        return "0"
    num = "" if frac.numerator == 1 else str(frac.numerator)
    return f"{num}π" if frac.denominator == 1 else f"{num}π/{frac.denominator}"
