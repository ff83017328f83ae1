"""How the best jump depends on the spring: the paper's robot with seven spring stiffnesses k.

One liftoff.sweep call takes a list of Robots (here the paper's robot with k from 2000 to
15000 N/m, damping ratio zeta = 0.01 kept) and sweeps each over the same drive frequencies and
phases (A = 4 mm, N = 1, exact method); the result has a `robot` column, the index into the list.
For every stiffness the script reports the best jump: its height, f/f0 (f0 = sqrt(k/m)/2 pi is
the robot's own natural frequency), phase and mode, and the best stutter and single jumps.

Run:   python examples/stiffness_sweep.py [--out DIR] [--small]
Writes DIR/stiffness_sweep.csv (one row per k) and DIR/stiffness_sweep.png (DIR defaults to
out/examples). --small, or LIFTOFF_EXAMPLES_SMALL=1, uses a coarser frequency and phase grid.
"""

import argparse
import math
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # draw into files, no window needed
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import liftoff

parser = argparse.ArgumentParser(description="Best jump per spring stiffness: a CSV table and a figure.")
parser.add_argument("--out", type=Path, default=Path("out/examples"), help="output folder (default out/examples)")
parser.add_argument("--small", action="store_true", default=os.environ.get("LIFTOFF_EXAMPLES_SMALL") == "1",
                    help="a coarser grid, for CI")
args = parser.parse_args()

AMPLITUDE = 0.004                                           # A [m]
stiffness = [2000.0, 3000.0, 4000.0, 5800.0, 8000.0, 11000.0, 15000.0]   # k [N/m]; 5800 is the paper's
robots = [liftoff.Robot(k=k) for k in stiffness]           # every other parameter: the paper's
f0 = np.array([robot.f0 for robot in robots])              # 6.6 to 18.0 Hz

# One frequency grid in Hz for all robots: 2 to 50 Hz covers f/f0 from 0.31 or less to 2.78 or more for each.
n_frequency, n_phase = (97, 24) if args.small else (481, 120)
frequency = np.linspace(2.0, 50.0, n_frequency)
phase = 2 * math.pi * np.arange(n_phase) / n_phase
df = liftoff.sweep(frequency, phase, amplitude=AMPLITUDE, robot=robots, method="exact")
df["k"] = np.take(stiffness, df["robot"])                   # robot index -> its stiffness and f0
df["f_ratio"] = df["frequency"] / np.take(f0, df["robot"])

# One row per stiffness: the best jump, and the best jump of each of the paper's two modes.
rows = []
for (k, group), robot_f0 in zip(df.groupby("k"), f0):
    best = group.loc[group["h_max"].idxmax()]
    row = {"k": k, "f0": robot_f0, "h_max_mm": best["h_max"] * 1e3, "h_over_A": best["h_max"] / AMPLITUDE,
           "frequency": best["frequency"], "f_over_f0": best["f_ratio"], "phase": best["phase"],
           "phase_over_pi": best["phase"] / math.pi, "mode": best["mode"], "n_flights": best["n_flights"]}
    for mode in ("stutter", "single"):
        of_mode = group[group["mode"] == mode]
        top = of_mode.loc[of_mode["h_max"].idxmax()]
        row |= {f"{mode}_h_mm": top["h_max"] * 1e3, f"{mode}_f_over_f0": top["f_ratio"],
                f"{mode}_phase_over_pi": top["phase"] / math.pi}
    rows.append(row)
table = pd.DataFrame(rows)

args.out.mkdir(parents=True, exist_ok=True)
table.to_csv(args.out / "stiffness_sweep.csv", index=False, float_format="%.6g")

# The figure: (a) the best height at each phase (over all f) per k; (b) the best jump of each mode
# per k; (c) where the best jump is: its f/f0, coloured by its mode, labelled with its phase.
fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.6), layout="constrained")
colours = plt.colormaps["viridis"](np.linspace(0, 0.9, len(stiffness)))
for (k, group), colour in zip(df.groupby("k"), colours):
    per_phase = group.groupby("phase")["h_max"].max()
    a.plot(per_phase.index / math.pi, per_phase * 1e3, color=colour, label=f"k = {k:g} N/m")
a.set(xlabel=r"phase offset $\phi$ / $\pi$", ylabel="best height over f [mm]", title="(a) best height per phase")
a.legend(fontsize=8)
for mode in ("stutter", "single"):
    b.plot(table["k"], table[f"{mode}_h_mm"], "o-", color=liftoff.plots.MODE_COLOURS[mode], label=f"best {mode} jump")
    mine = table["mode"] == mode
    c.plot(table["k"][mine], table["f_over_f0"][mine], "o", ms=8, color=liftoff.plots.MODE_COLOURS[mode],
           label=f"best jump is {mode}")
b.plot(table["k"], table["h_max_mm"], "k*", ms=11, fillstyle="none", label="best jump")
c.plot(table["k"], table["f_over_f0"], color="grey", lw=0.8, zorder=0)
for k, ratio, phi in zip(table["k"], table["f_over_f0"], table["phase_over_pi"]):
    c.annotate(rf"$\phi$ = {phi:.2f}$\pi$", (k, ratio), textcoords="offset points", xytext=(0, 9 if ratio > 1 else -15),
               ha="center", fontsize=8)
c.set_xlim(0, 17000)
for ax in (b, c):
    ax.axvline(5800, color="grey", ls=":", lw=1)
c.axhline(1.0, color="k", ls="-.", lw=1, label="$f = f_0$")
b.set(xlabel="spring stiffness k [N/m]", ylabel="jump height [mm]", title="(b) best jump per mode (dotted: paper's k)")
c.set(xlabel="spring stiffness k [N/m]", ylabel="$f^*/f_0$ of the best jump", title="(c) where the best jump is")
c.set_ylim(0.5, 2.0)
for ax in (b, c):
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left" if ax is c else "lower right")
fig.suptitle(f"Paper's robot with other springs: A = {AMPLITUDE * 1e3:g} mm, N = 1, "
             f"{n_frequency} f x {n_phase} phi per k, exact method")
fig.savefig(args.out / "stiffness_sweep.png", dpi=130)

print(f"{len(df)} cases: {len(robots)} stiffnesses x {n_frequency} f x {n_phase} phi")
with pd.option_context("display.width", 160, "display.precision", 3):
    print(table[["k", "f0", "h_max_mm", "h_over_A", "f_over_f0", "phase_over_pi", "mode",
                 "stutter_h_mm", "single_h_mm"]].to_string(index=False))
print(f"wrote {args.out / 'stiffness_sweep.csv'}")
print(f"wrote {args.out / 'stiffness_sweep.png'}")
