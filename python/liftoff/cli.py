"""The ``liftoff`` command-line tool."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from ._core import natural_frequency, simulate

SHOWCASE_FIELDS = (
    ("h_max", "m"),
    ("mode", ""),
    ("n_flights", ""),
    ("t_liftoff", "s"),
    ("v_takeoff", "m/s"),
    ("flight_time", "s"),
    ("h_tof", "m"),
    ("peak_power", "W"),
    ("work", "J"),
    ("status", ""),
)


def best_frequency(phase: float, lo: float, hi: float, count: int = 561) -> float:
    """Frequency [Hz] in [lo, hi] with the highest jump at this phase (a grid scan)."""
    frequencies = np.linspace(lo, hi, count)
    heights = [simulate(f, phase).h_max for f in frequencies]
    return float(frequencies[int(np.argmax(heights))])


def showcase(args: argparse.Namespace) -> int:
    """Prints the paper's two showcase jumps: the stutter jump and the single jump."""
    f0 = natural_frequency()
    single_f = best_frequency(1.5 * math.pi, f0, 2.5 * f0)
    cases = [
        ("stutter jump, phi = pi/2, f = 0.72 f0", 0.72 * f0, 0.5 * math.pi),
        ("single jump, phi = 3 pi/2, best f", single_f, 1.5 * math.pi),
    ]
    print(f"robot: paper defaults, f0 = {f0:.4f} Hz; A = 4 mm, N = 1, method = {args.method}")
    for title, f, phase in cases:
        r = simulate(f, phase, method=args.method)
        print(f"\n{title}: f = {f:.4f} Hz (f/f0 = {f / f0:.3f})")
        for name, unit in SHOWCASE_FIELDS:
            value = getattr(r, name)
            text = f"{value:.6g}" if isinstance(value, float) else str(value)
            print(f"  {name:<12} {text} {unit}".rstrip())
        print(f"  h_max / A    {r.h_max / 0.004:.3f}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = argparse.ArgumentParser(prog="liftoff", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("showcase", help="simulate the paper's stutter and single jumps and print them")
    p.add_argument("--method", choices=("cvode", "exact"), default="cvode", help="integration method")
    p.set_defaults(run=showcase)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    args = build_parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
