"""Fig. 2 of Aguilar et al., PRL 2012: jump height over drive frequency and phase.

Sweeps the paper's grid (112 frequencies in [2, 30] Hz x 60 phases in [0, 2 pi), amplitude
A = 4 mm, N = 1 drive cycle, the paper's robot) with the closed-form "exact" method and draws
the height map with liftoff.plots.height_map. The best jumps, about 10 A = 40 mm, are off
resonance: the *stutter* jump below f0 at low phase, the *single* jump above f0 at large phase.

Run:   python examples/fig2_map.py [--out DIR] [--small]
Writes DIR/fig2_map.png (DIR defaults to out/examples). --small, or the environment variable
LIFTOFF_EXAMPLES_SMALL=1, uses a 56 x 30 grid instead.
"""

import argparse
import math
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # draw into files, no window needed
import numpy as np

import liftoff

parser = argparse.ArgumentParser(description="Fig. 2: jump height over (f/f0, phase), written as a PNG.")
parser.add_argument("--out", type=Path, default=Path("out/examples"), help="output folder (default out/examples)")
parser.add_argument("--small", action="store_true", default=os.environ.get("LIFTOFF_EXAMPLES_SMALL") == "1",
                    help="a coarser grid, for CI")
args = parser.parse_args()

# --- the example itself: one sweep, one plot --------------------------------------------------
n_frequency, n_phase = (56, 30) if args.small else (112, 60)
frequency = np.linspace(2.0, 30.0, n_frequency)          # drive frequency f [Hz]
phase = 2 * math.pi * np.arange(n_phase) / n_phase       # phase offset phi [rad]
df = liftoff.sweep(frequency, phase, amplitude=0.004, cycles=1, method="exact")  # one row per case

ax = liftoff.plots.height_map(df)                        # f0 of the paper's robot: 11.17 Hz
args.out.mkdir(parents=True, exist_ok=True)
ax.figure.savefig(args.out / "fig2_map.png", dpi=150)
# ----------------------------------------------------------------------------------------------

f0 = liftoff.natural_frequency()
print(f"{len(df)} cases ({n_frequency} f x {n_phase} phi), A = 4 mm, N = 1, f0 = {f0:.3f} Hz")
# The highest jump of the map, and the highest below f0 at phi < pi: the paper's two showcase optima.
low_left = (df["frequency"] < f0) & (df["phase"] < math.pi)
for name, where in (("overall", np.full(len(df), True)), ("below f0, phi < pi", low_left)):
    best = df.loc[df.loc[where, "h_max"].idxmax()]
    print(f"  best jump {name}: {best['h_max'] * 1e3:.2f} mm = {best['h_max'] / 0.004:.1f} A, {best['mode']}, "
          f"f/f0 = {best['frequency'] / f0:.3f}, phi = {best['phase'] / math.pi:.3f} pi")
print(f"wrote {args.out / 'fig2_map.png'}")
