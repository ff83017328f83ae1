"""A million cases into a resumable Parquet store, read back with pandas and summarised.

Sweeps 1000 drive frequencies in [2, 30] Hz x 1000 phases in [0, 2 pi) (A = 4 mm, N = 1, the
paper's robot, exact method; 6 to 11 s on two busy cores, about 90 MB on disk) with liftoff.write_sweep,
the store behind `liftoff sweep --out X.parquet`: a folder of Parquet parts, each written
whole as soon as its chunk of cases is done. The run is resumable: stop it (Ctrl-C, a kill, a
lost machine) and run the same command again, and it keeps the finished parts and computes the
rest; a finished store is kept whole and nothing is recomputed. --restart starts over.

The store is then read back with plain pandas.read_parquet (no liftoff needed to read it) and
summarised: how many cases jump in each mode, and the best jump of each mode.

Run:   python examples/million_cases.py [--out DIR] [--small] [--restart]
Writes DIR/million_cases.parquet/ (the store), DIR/million_cases_summary.csv (one row per mode)
and DIR/million_cases_summary.md (DIR defaults to out/examples). --small, or
LIFTOFF_EXAMPLES_SMALL=1, sweeps 200 x 100 = 20 000 cases in parts of 1000.
"""

import argparse
import math
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

import liftoff

parser = argparse.ArgumentParser(description="A million-case sweep into a resumable Parquet store, summarised.")
parser.add_argument("--out", type=Path, default=Path("out/examples"), help="output folder (default out/examples)")
parser.add_argument("--small", action="store_true", default=os.environ.get("LIFTOFF_EXAMPLES_SMALL") == "1",
                    help="20 000 cases instead of a million, for CI")
parser.add_argument("--restart", action="store_true", help="ignore the store on disk and compute every part again")
args = parser.parse_args()

n_frequency, n_phase, chunk = (200, 100, 1000) if args.small else (1000, 1000, 50_000)
frequency = np.linspace(2.0, 30.0, n_frequency)            # drive frequency f [Hz]
phase = 2 * math.pi * np.arange(n_phase) / n_phase         # phase offset phi [rad]
store = args.out / "million_cases.parquet"                 # a folder: _manifest.json + part-*.parquet
sweep = dict(frequency=frequency, phase=phase, amplitude=0.004, cycles=1, method="exact", chunk_size=chunk)

# --- 1. the sweep, written part by part; resume=True keeps the complete parts already on disk ---
start = time.perf_counter()
try:
    report = liftoff.write_sweep(store, **sweep, resume=not args.restart)
except liftoff.store.DatasetMismatch as error:
    if not liftoff.store.is_dataset(store):                # a folder of other files: never overwrite it
        raise SystemExit(f"million_cases.py: {error}")
    print(f"{error}\n  -> starting over")                   # another sweep's store (e.g. the other size)
    report = liftoff.write_sweep(store, **sweep, resume=False)
except KeyboardInterrupt:
    raise SystemExit(f"interrupted: the finished parts are kept in {store}; run the same command again to resume")
seconds = time.perf_counter() - start
print(f"{report.total} cases ({n_frequency} f x {n_phase} phi) in {seconds:.2f} s -> {store}/: "
      f"{report.parts} parts, {report.computed} computed, {report.skipped} kept from an earlier run"
      + (f", {report.redone} incomplete ones redone" if report.redone else ""))

# --- 2. read it back with plain pandas (pyarrow reads the folder as one dataset) ---------------
start = time.perf_counter()
df = pd.read_parquet(store)                                # one row per case, index "case" = grid index
print(f"read back {len(df)} rows x {len(df.columns)} columns in {time.perf_counter() - start:.2f} s")
assert len(df) == n_frequency * n_phase and (df["status"] == "ok").all()

# --- 3. summarise: cases per mode and the best jump of each --------------------------------------
f0 = liftoff.natural_frequency()
rows = []
for mode in ("none", "single", "stutter", "multi"):
    of_mode = df[df["mode"] == mode]
    row = {"mode": mode, "cases": len(of_mode), "share_percent": 100 * len(of_mode) / len(df)}
    if len(of_mode) and mode != "none":
        best = of_mode.loc[of_mode["h_max"].idxmax()]
        row |= {"mean_h_mm": of_mode["h_max"].mean() * 1e3, "best_h_mm": best["h_max"] * 1e3,
                "best_f_over_f0": best["frequency"] / f0, "best_phase_over_pi": best["phase"] / math.pi,
                "best_n_flights": int(best["n_flights"])}
    rows.append(row)
summary = pd.DataFrame(rows)
summary.to_csv(args.out / "million_cases_summary.csv", index=False, float_format="%.6g")

best = df.loc[df["h_max"].idxmax()]
lines = [
    "# A sweep of the paper's robot, read back from its Parquet store",
    "",
    f"{len(df)} cases: {n_frequency} frequencies in [2, 30] Hz x {n_phase} phases in [0, 2 pi), A = 4 mm, N = 1, "
    f"exact method, f0 = {f0:.4f} Hz. Store: `{store.name}/`, {report.parts} parts of {chunk} cases "
    f"({report.computed} computed in this run, {report.skipped} kept from an earlier one, {seconds:.2f} s).",
    "",
    f"Best jump: **{best['h_max'] * 1e3:.2f} mm** ({best['h_max'] / 0.004:.2f} A), {best['mode']}, "
    f"f = {best['frequency']:.3f} Hz (f/f0 = {best['frequency'] / f0:.3f}), phi = {best['phase'] / math.pi:.3f} pi.",
    "",
    "| mode | cases | share [%] | mean h [mm] | best h [mm] | its f/f0 | its phi / pi | its flights |",
    "|---|---:|---:|---:|---:|---:|---:|---:|",
]
for row in rows:
    cells = [row["mode"], f"{row['cases']}", f"{row['share_percent']:.2f}"]
    cells += ([f"{row['mean_h_mm']:.2f}", f"{row['best_h_mm']:.2f}", f"{row['best_f_over_f0']:.3f}",
               f"{row['best_phase_over_pi']:.3f}", f"{row['best_n_flights']}"] if "best_h_mm" in row else ["-"] * 5)
    lines.append("| " + " | ".join(cells) + " |")
(args.out / "million_cases_summary.md").write_text("\n".join(lines) + "\n", encoding="utf-8")

print(summary.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
print(f"best jump: {best['h_max'] * 1e3:.2f} mm, {best['mode']}, f/f0 = {best['frequency'] / f0:.3f}, "
      f"phi = {best['phase'] / math.pi:.3f} pi")
print(f"wrote {store}/")
print(f"wrote {args.out / 'million_cases_summary.csv'}")
print(f"wrote {args.out / 'million_cases_summary.md'}")
