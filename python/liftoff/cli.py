"""The liftoff command-line tool: reproduce the paper, simulate a case, sweep, find A_min."""

from __future__ import annotations

import argparse
import ast
import json
import math
import operator
import os
import sys
import time
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

from ._core import InvalidArgument, Substrate, natural_frequency, simulate
from .store import DEFAULT_CHUNK

SHOWCASE_FIELDS = (
    ("h_max", "m"),
    ("mode", ""),
    ("n_flights", ""),
    ("t_liftoff", "s"),
    ("v_takeoff", "m/s"),
    ("flight_time", "s"),
    ("h_tof", "m"),
    ("peak_power", "W"),
    ("peak_power_lab", "W"),
    ("work", "J"),
    ("peak_force", "N"),
    ("peak_motor_power", "W"),
    ("motor_work", "J"),
    ("positive_work", "J"),
    ("efficiency", ""),
    ("n_impulses", ""),
    ("status", ""),
)
METHODS = ("cvode", "exact", "auto")
SUBSTRATE_KEYS = {
    "rigid": ("e",),
    "compliant": ("m_s", "k_s", "zeta_s", "c_s", "e"),
    "granular": ("k_g", "b_g", "m_f", "alpha", "m_add_max", "e"),
}
"""The keys --substrate takes for each kind (each a Substrate constructor's argument)."""
SUBSTRATE_FIELDS = ("z_max", "substrate_work", "platform_peak")
"""The result fields that only a compliant or granular substrate gives meaning to."""

_OPERATORS: dict[type, Callable[..., float]] = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
    ast.Pow: operator.pow, ast.USub: operator.neg, ast.UAdd: operator.pos,
}


def _evaluate(node: ast.AST) -> float:
    """A number, pi, f0 and + - * / ** of them; ValueError for anything else."""
    if isinstance(node, ast.Expression):
        return _evaluate(node.body)
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id in ("pi", "f0"):
        return math.pi if node.id == "pi" else natural_frequency()
    if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
        return _OPERATORS[type(node.op)](_evaluate(node.left), _evaluate(node.right))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _OPERATORS:
        return _OPERATORS[type(node.op)](_evaluate(node.operand))
    raise ValueError("not a number")


def number(text: str) -> float:
    """A finite float from text such as '0.004', '3*pi/2' or '0.72*f0'."""
    try:
        value = float(text)
    except ValueError:
        try:
            value = _evaluate(ast.parse(text.strip(), mode="eval"))
        except (SyntaxError, ValueError, ZeroDivisionError, OverflowError, TypeError):
            raise argparse.ArgumentTypeError(f"{text!r} is not a number (use e.g. 0.004, 3*pi/2 or 0.72*f0)") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not finite")
    return value


def values(text: str) -> np.ndarray:
    """A value, a comma list, or START:STOP:COUNT (an inclusive linspace), as a float array."""
    text = text.strip()
    if not text:
        raise argparse.ArgumentTypeError("empty value")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise argparse.ArgumentTypeError(f"{text!r}: a range is START:STOP:COUNT")
        try:
            count = int(parts[2])
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: COUNT must be a whole number") from None
        if count < 1:
            raise argparse.ArgumentTypeError(f"{text!r}: COUNT must be at least 1")
        return np.linspace(number(parts[0]), number(parts[1]), count)
    return np.array([number(part) for part in text.split(",")], dtype=float)


def positive_int(text: str) -> int:
    """A whole number >= 0 (0: every hardware thread)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 0")
    return value


def _chunk_size(text: str) -> int:
    """A whole number >= 1."""
    value = positive_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 1")
    return value


def _table_path(text: str) -> Path:
    """An output file for a table: .parquet, .pq or .csv."""
    path = Path(text)
    if path.suffix.lower() not in (".parquet", ".pq", ".csv"):
        raise argparse.ArgumentTypeError(f"{text!r}: the file name must end in .parquet or .csv")
    return path


def harmonic_terms(text: str) -> list:
    """'A1:phi1,A2:phi2,...': the harmonics' amplitudes [m] and phases [rad], term k = 1, 2, ..."""
    terms = []
    for part in text.split(","):
        pieces = part.split(":")
        if len(pieces) != 2:
            raise argparse.ArgumentTypeError(f"{part!r}: each term is AMPLITUDE:PHASE, e.g. 0.004:pi/2")
        terms.append((number(pieces[0]), number(pieces[1])))
    return terms


def waveform_file(text: str):
    """A waveform file: JSON as Waveform.save / to_dict writes it, or a CSV of samples t,x (a clamped spline)."""
    from .waveform import Waveform

    path = Path(text)
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{text!r}: no such file")
    try:
        if path.suffix.lower() == ".csv":
            import pandas as pd

            table = pd.read_csv(path)
            if not {"t", "x"} <= set(table.columns):
                raise ValueError(f"{text}: a waveform CSV needs the columns t and x, found {list(table.columns)}")
            return Waveform.from_samples(table["t"].to_numpy(float), table["x"].to_numpy(float))
        return Waveform.load(path)
    except (ValueError, TypeError) as error:
        raise argparse.ArgumentTypeError(str(error).splitlines()[0]) from None


def _write_table(frame, path: Path) -> None:
    """A DataFrame to CSV or Parquet by the file name."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".csv":
        frame.to_csv(path, index=frame.index.name is not None)
    else:
        frame = frame.copy()
        frame.attrs = {}
        frame.to_parquet(path)


def _jsonable(value: Any) -> Any:
    """NaN and infinities to None, numpy scalars to Python, recursively."""
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def _use_agg() -> None:
    import matplotlib

    matplotlib.use("Agg")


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


def _simulate_drive(args: argparse.Namespace):
    """The Waveform of --waveform or --harmonics, or None for the sine of --frequency and --phase."""
    from .waveform import Waveform

    if args.waveform is not None:
        if args.harmonics is not None or args.frequency is not None or args.phase is not None:
            args.parser.error("--waveform describes the whole drive: give no --frequency, --phase or --harmonics")
        return args.waveform
    if args.harmonics is not None:
        if args.frequency is None or args.phase is not None:
            args.parser.error("--harmonics needs --frequency (the base frequency) and takes no --phase")
        amplitudes, phases = zip(*args.harmonics)
        return Waveform.harmonics(args.frequency, amplitudes, phases, cycles=args.cycles)
    if args.frequency is None or args.phase is None:
        args.parser.error("give --frequency and --phase (a sine), --harmonics with --frequency, or --waveform")
    return None


def run_simulate(args: argparse.Namespace) -> int:
    """Prints one case as JSON; --plot draws its trajectory."""
    common = dict(rtol=args.rtol, atol=args.atol, substrate=args.substrate)
    wave = _simulate_drive(args)
    f0 = natural_frequency()
    if wave is None:
        result = simulate(args.frequency, args.phase, amplitude=args.amplitude, cycles=args.cycles, method=args.method,
                          trajectory=args.plot is not None, **common)
        record = {"frequency": args.frequency, "phase": args.phase, "amplitude": args.amplitude, "cycles": args.cycles,
                  "method": args.method, "f_over_f0": args.frequency / f0}
        duration = args.cycles / args.frequency
    else:
        result = simulate(waveform=wave, method=args.method, trajectory=args.plot is not None, **common)
        record = {"waveform": wave.to_dict(), "method": args.method}
        duration = wave.duration
    fields = result.to_dict()
    fields["method_used"] = fields.pop("method")  # what ran ("auto" resolved); "method" is what was asked
    if result.substrate.kind == "rigid":  # the output of rigid ground as before substrates existed
        for name in SUBSTRATE_FIELDS + ("substrate",):
            fields.pop(name)
    else:
        record["substrate"] = (args.substrate or result.substrate).to_dict()
        fields.pop("substrate")
    record.update(fields)
    print(json.dumps(_jsonable(record), indent=2, allow_nan=False))
    if args.plot is not None:
        _use_agg()
        import matplotlib.pyplot as plt

        from .analysis import format_phase
        from .plots import case_figure

        if wave is None:
            title = (f"f = {args.frequency:.4g} Hz (f/f0 = {args.frequency / f0:.3f}), φ = {format_phase(args.phase)}, "
                     f"A = {args.amplitude * 1e3:g} mm, N = {args.cycles:g}: {result.mode}, h = {result.h_max * 1e3:.2f} mm")
        else:
            title = f"{wave!r}: {result.mode}, h = {result.h_max * 1e3:.2f} mm"
        if result.substrate.kind != "rigid":
            title += f"\non {result.substrate!r}"
        fig = case_figure(result, t_stop=duration, title=title)
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.plot, dpi=150)
        plt.close(fig)
        print(f"trajectory plot: {args.plot}", file=sys.stderr)
    return 0


def _dask_spec(text: str) -> str:
    """--dask: tcp://HOST:PORT (a running scheduler) or local:N (a LocalCluster of N workers)."""
    from .distributed import parse_spec

    try:
        parse_spec(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    return text


def run_sweep(args: argparse.Namespace) -> int:
    """Writes a sweep over the outer product of the arguments to a Parquet dataset or a CSV file."""
    if args.dask is None:
        return _run_sweep(args, None)
    from .distributed import check_memory, connect

    if args.out.suffix.lower() == ".csv":  # the rows come back to this process: refuse before starting
        check_memory(math.prod(len(v) for v in (args.frequency, args.phase, args.amplitude, args.cycles))
                     * len(args.substrate or [None]))
    try:
        with connect(args.dask) as client:
            return _run_sweep(args, client)
    except ConnectionError as error:
        raise ValueError(f"--dask {error}") from None


def _run_sweep(args: argparse.Namespace, client: Any) -> int:
    from .sweep import sweep

    start = time.perf_counter()
    if args.out.suffix.lower() == ".csv":
        for flag, given in (("--resume", args.resume), ("--chunk", args.chunk is not None)):
            if given:
                raise ValueError(f"{flag}: only for .parquet output (a dataset directory written in chunks)")
        frame = sweep(args.frequency, args.phase, amplitude=args.amplitude, cycles=args.cycles, method=args.method,
                      threads=args.threads, rtol=args.rtol, atol=args.atol, progress=not args.quiet, client=client,
                      substrate=args.substrate)
        _write_table(frame, args.out)
        print(f"{len(frame)} cases in {time.perf_counter() - start:.2f} s -> {args.out}", file=sys.stderr)
        return 0
    from .store import write_sweep

    try:
        report = write_sweep(args.out, args.frequency, args.phase, amplitude=args.amplitude, cycles=args.cycles,
                             method=args.method, threads=args.threads, rtol=args.rtol, atol=args.atol,
                             progress=not args.quiet, chunk_size=args.chunk, resume=args.resume, client=client,
                             substrate=args.substrate)
    except KeyboardInterrupt:
        print(f"the finished parts are kept in {args.out}: rerun with --resume to go on", file=sys.stderr)
        raise
    kept = f", {report.skipped} kept" if args.resume else ""
    redone = f", {report.redone} incomplete redone" if report.redone else ""
    print(f"{report.total} cases in {time.perf_counter() - start:.2f} s -> {args.out}/ "
          f"({report.parts} parts: {report.computed} computed{kept}{redone})", file=sys.stderr)
    return 0


def run_amin(args: argparse.Namespace) -> int:
    """Writes (or prints) the minimum lift-off amplitude over the outer product of the arguments."""
    from .sweep import min_amplitude

    frame = min_amplitude(args.frequency, args.phase, cycles=args.cycles, resolution=args.resolution,
                          amplitude_max=args.amplitude_max, method=args.method, threads=args.threads, rtol=args.rtol,
                          atol=args.atol, progress=not args.quiet, substrate=args.substrate)
    if args.out is None:
        print(frame.to_csv(index=False), end="")
    else:
        _write_table(frame, args.out)
        print(f"{len(frame)} points -> {args.out}", file=sys.stderr)
    return 0


def run_paper(args: argparse.Namespace) -> int:
    """Runs the paper's study and writes its figures, tables and report.md."""
    start = time.perf_counter()
    _use_agg()
    from .report import write_paper
    from .study import StudyConfig

    overrides = dict(method=args.method, threads=args.threads)
    config = StudyConfig.quick(**overrides) if args.quick else StudyConfig.paper(**overrides)

    def log(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    _, claims, wall = write_paper(args.out, config, progress=not args.quiet, log=log, start=start)
    print(f"{sum(c.holds for c in claims)} of {len(claims)} claims hold; wall time {wall:.1f} s; "
          f"report: {Path(args.out) / 'report.md'}")
    return 0


def family_spec(text: str) -> tuple:
    """'sine', 'harmonics[:K]' or 'spline[:KNOTS]' as (family, count or None)."""
    from .optimize import FAMILIES

    name, _, count = text.partition(":")
    if name not in FAMILIES:
        raise argparse.ArgumentTypeError(f"{text!r}: the family is one of {', '.join(FAMILIES)} (harmonics:K, spline:N)")
    if not count:
        return name, None
    if name == "sine":
        raise argparse.ArgumentTypeError(f"{text!r}: the sine takes no count")
    try:
        return name, int(count)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: the count after ':' must be a whole number") from None


def substrate_spec(text: str) -> Substrate:
    """KIND or KIND:KEY=VALUE,... as a Substrate: rigid, compliant (m_s and k_s required) or granular."""
    kind, sep, rest = text.strip().partition(":")
    if kind not in SUBSTRATE_KEYS:
        raise argparse.ArgumentTypeError(f"{text!r}: unknown substrate {kind!r} (use {', '.join(SUBSTRATE_KEYS)}, "
                                         "e.g. compliant:m_s=0.5,k_s=2000)")
    keys = SUBSTRATE_KEYS[kind]
    given: dict = {}
    for item in rest.split(",") if sep else ():
        key, eq, value = (part.strip() for part in item.partition("="))
        if not eq or not key:
            raise argparse.ArgumentTypeError(f"{text!r}: {item!r} is not KEY=VALUE (keys of {kind}: {', '.join(keys)})")
        if key not in keys:
            raise argparse.ArgumentTypeError(f"{text!r}: unknown key {key!r} for {kind} (its keys: {', '.join(keys)})")
        if key in given:
            raise argparse.ArgumentTypeError(f"{text!r}: {key} is given twice")
        try:
            given[key] = number(value)
        except argparse.ArgumentTypeError as error:
            raise argparse.ArgumentTypeError(f"{text!r}: {key}: {error}") from None
    missing = [key for key in ("m_s", "k_s") if kind == "compliant" and key not in given]
    if missing:
        raise argparse.ArgumentTypeError(f"{text!r}: a compliant substrate needs {' and '.join(missing)} "
                                         "(e.g. compliant:m_s=0.5,k_s=2000)")
    try:
        return getattr(Substrate, kind)(**given)
    except ValueError as error:  # the core's check, naming the parameter and its value
        raise argparse.ArgumentTypeError(f"{text!r}: {str(error).splitlines()[0]}") from None


def _substrate_option(p: argparse.ArgumentParser, sweep: bool = False) -> None:
    """--substrate KIND[:KEY=VALUE,...] (repeatable for a sweep: each robot runs on each)."""
    p.add_argument("--substrate", type=substrate_spec, default=None, action="append" if sweep else "store",
                   metavar="KIND[:KEY=VALUE,...]",
                   help="what the robot stands on: rigid, compliant:m_s=M,k_s=K[,zeta_s=Z|c_s=C] or "
                        "granular[:k_g=..,b_g=..]; any of them may set e=E, the contact's restitution "
                        "(default rigid)" + ("; repeat it to sweep several (a substrate column)" if sweep else ""))


def interval(text: str) -> tuple:
    """LO:HI as a pair of numbers."""
    parts = text.split(":")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"{text!r}: expected LO:HI, e.g. -4e-3:4e-3")
    return number(parts[0]), number(parts[1])


def bound_spec(text: str) -> tuple:
    """NAME=LO:HI, one parameter's search bounds."""
    name, sep, rest = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=LO:HI, e.g. frequency=4:12")
    return name.strip(), interval(rest)


def run_optimize(args: argparse.Namespace) -> int:
    """Searches a waveform family and writes optimum.json, report.md and the figures into --out."""
    from .limits import ActuatorLimits

    _use_agg()
    try:
        from .optimize import optimize
        from .optimize_report import write_optimize

        import cma  # noqa: F401  (the optional extra: fail here with one line, not mid-search)
        if args.objective == "pareto":
            import pymoo  # noqa: F401
    except ImportError as error:
        print(f"liftoff optimize needs cma and pymoo ({error.name} is missing): pip install 'liftoff[optimize]'",
              file=sys.stderr)
        return 2
    family, count = args.family
    sizes = {}
    if count is not None:
        sizes["terms" if family == "harmonics" else "knots"] = count
    try:
        limits = ActuatorLimits(stroke=args.stroke, max_speed=args.max_speed, max_acceleration=args.max_acceleration,
                                max_force=args.max_force, max_power=args.max_power)
    except (TypeError, ValueError) as error:
        raise ValueError(f"limits: {error}") from None
    bounds = dict(args.bound or [])
    opt = optimize(args.objective, family, limits=limits, bounds=bounds, start_at_rest=not args.allow_impulses,
                   target=args.target, seed=args.seed, budget=args.budget, threads=args.threads, method=args.method,
                   progress=not args.quiet, substrate=args.substrate, **sizes)
    command = "liftoff " + " ".join(sys.argv[1:]) if sys.argv and Path(sys.argv[0]).name == "liftoff" else None
    files = write_optimize(opt, args.out, command=command)
    print(opt.summary())
    print(f"-> {args.out}/ ({', '.join(files)})", file=sys.stderr)
    return 0


def _port(text: str) -> int:
    """A TCP port, 0 to 65535 (0: any free port)."""
    value = positive_int(text)
    if value > 65535:
        raise argparse.ArgumentTypeError(f"{text!r} must be <= 65535")
    return value


def run_explore(args: argparse.Namespace) -> int:
    """Serves the explore page (the optional extra liftoff[explore]) until Ctrl-C."""
    try:
        from .explore import serve
    except ImportError as error:
        if error.name and error.name.split(".")[0] in ("dash", "plotly", "flask", "werkzeug"):
            print(f"liftoff explore needs Dash ({error.name} is missing): pip install 'liftoff[explore]'",
                  file=sys.stderr)
            return 2
        raise
    try:
        return serve(host=args.host, port=args.port)
    except OSError as error:  # a busy port, an unknown host: one line, no traceback
        print(f"liftoff explore: {error.strerror or error}", file=sys.stderr)
        return 1


def _solver_options(p: argparse.ArgumentParser, method_default: str = "auto") -> None:
    p.add_argument("--method", choices=METHODS, default=method_default, help=f"integration method (default {method_default})")
    p.add_argument("--rtol", type=number, default=None, help="CVODE relative tolerance (default: the core's 3e-10)")
    p.add_argument("--atol", type=number, default=None, help="CVODE absolute tolerance (default: the core's 1e-12)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="liftoff", description=__doc__,
        epilog="Numbers accept pi and f0, e.g. --phase 3*pi/2 --frequency 0.72*f0. Run 'liftoff COMMAND --help'.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("paper", help="reproduce the paper: figures, Parquet tables and report.md (under 2 minutes)",
                       description="Runs the paper's study (Fig. 2 grid 112 f x 60 phi at A = 4 mm, N = 1; a finer "
                                   "f scan per phase for Fig. 3; A_min curves; Fig. 4 trajectories), then 'Beyond "
                                   "the sine' (the optimiser) and 'Softer ground' (Fig. 2's grid on a compliant "
                                   "platform and a granular bed), and writes the figures, the Parquet tables and "
                                   "report.md into DIR.")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--method", choices=METHODS, default="exact", help="integration method (default exact)")
    p.add_argument("--threads", type=positive_int, default=None, help="worker threads (default: all)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--quick", action="store_true", help=argparse.SUPPRESS)
    p.set_defaults(run=run_paper, parser=p)

    p = sub.add_parser("simulate", help="simulate one case and print its results as JSON",
                       description="Simulates one case and prints its results as JSON (NaN as null).")
    p.add_argument("--frequency", type=number, default=None, metavar="F",
                   help="drive frequency f [Hz] (the base frequency with --harmonics)")
    p.add_argument("--phase", type=number, default=None, metavar="P", help="phase offset phi [rad] of the sine")
    p.add_argument("--amplitude", type=number, default=0.004, metavar="A", help="amplitude A [m] (default 0.004)")
    p.add_argument("--cycles", type=number, default=1.0, metavar="N", help="drive cycles N (default 1)")
    p.add_argument("--harmonics", type=harmonic_terms, default=None, metavar="A1:P1,A2:P2,...",
                   help="a harmonics waveform of base --frequency: term k has amplitude Ak [m] and phase Pk [rad]")
    p.add_argument("--waveform", type=waveform_file, default=None, metavar="FILE",
                   help="a waveform file: JSON (Waveform.save, to_dict) or a CSV of samples t,x (a clamped spline)")
    _solver_options(p)
    _substrate_option(p)
    p.add_argument("--plot", metavar="FILE", default=None, help="also draw the trajectory into this image file")
    p.set_defaults(run=run_simulate, parser=p)

    p = sub.add_parser("sweep", help="simulate a grid of cases into a Parquet or CSV file",
                       description="Simulates the outer product of the arguments (each a value, a comma list or "
                                   "START:STOP:COUNT, an inclusive linspace) and writes one row per case.")
    p.add_argument("--frequency", type=values, required=True, metavar="F", help="drive frequencies f [Hz]")
    p.add_argument("--phase", type=values, required=True, metavar="P", help="phase offsets phi [rad]")
    p.add_argument("--amplitude", type=values, default=np.array([0.004]), metavar="A",
                   help="amplitudes A [m] (default 0.004)")
    p.add_argument("--cycles", type=values, default=np.array([1.0]), metavar="N", help="drive cycles N (default 1)")
    _solver_options(p)
    _substrate_option(p, sweep=True)
    p.add_argument("--threads", type=positive_int, default=None, help="worker threads (default: all)")
    p.add_argument("--out", type=_table_path, required=True, metavar="FILE",
                   help="output: FILE.parquet, a dataset directory of part files written as chunks finish "
                        "(read it with liftoff.store.read_sweep or pandas.read_parquet), or FILE.csv, one CSV file")
    p.add_argument("--chunk", type=_chunk_size, default=None, metavar="N",
                   help=f"cases per part file (default {DEFAULT_CHUNK}; on --resume, the dataset's)")
    p.add_argument("--resume", action="store_true",
                   help="go on with the sweep already in --out (it must be the same sweep): keep its complete "
                        "parts, compute the rest")
    p.add_argument("--dask", type=_dask_spec, default=None, metavar="ADDRESS",
                   help="run on a Dask cluster: tcp://HOST:PORT of a running scheduler (with .parquet output the "
                        "workers write the parts, so they must share the filesystem), or local:N for N worker "
                        "processes on this machine; --threads is then the threads of one task (default 1)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run_sweep, parser=p)

    p = sub.add_parser("amin", help="minimum lift-off amplitude by the experiment's bisection on A",
                       description="A_min(f, phi, N): bisection on A in [0, --amplitude-max] to --resolution.")
    p.add_argument("--frequency", type=values, required=True, metavar="F", help="drive frequencies f [Hz]")
    p.add_argument("--phase", type=values, required=True, metavar="P", help="phase offsets phi [rad]")
    p.add_argument("--cycles", type=values, default=np.array([1.0]), metavar="N", help="drive cycles N (default 1)")
    p.add_argument("--resolution", type=number, default=6.25e-6, help="bisection resolution [m] (default 6.25e-6)")
    p.add_argument("--amplitude-max", type=number, default=0.0064, help="upper end of the bracket [m] (default 0.0064)")
    _solver_options(p)
    _substrate_option(p)
    p.add_argument("--threads", type=positive_int, default=None, help="worker threads (default: all)")
    p.add_argument("--out", type=_table_path, default=None, metavar="FILE",
                   help="output file: .parquet or .csv (default: CSV to stdout)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run_amin, parser=p)

    p = sub.add_parser("optimize", help="the waveform that jumps highest, soonest or cheapest under actuator limits",
                       description="Searches a waveform family (CMA-ES with IPOP restarts; NSGA-II for pareto) "
                                   "under actuator limits and compares the optimum with the best sine under the "
                                   "same limits. Writes optimum.json (liftoff simulate --waveform reads it), "
                                   "baseline.json, report.md, optimum.png, history.csv and, for pareto, "
                                   "pareto.png and front.csv into DIR. Needs pip install 'liftoff[optimize]'.")
    p.add_argument("--objective", choices=("height", "liftoff_time", "positive_work", "efficiency", "pareto"),
                   default="height", help="what to optimise (default height)")
    p.add_argument("--family", type=family_spec, default=("harmonics", None), metavar="FAMILY",
                   help="sine, harmonics[:K] (default K = 4) or spline[:KNOTS] (default 8)")
    p.add_argument("--stroke", type=interval, default=None, metavar="LO:HI", help="stroke limit of x_a [m]")
    p.add_argument("--max-speed", type=number, default=None, metavar="V", help="limit of |x_a'| [m/s]")
    p.add_argument("--max-acceleration", type=number, default=None, metavar="A", help="limit of |x_a''| [m/s^2]")
    p.add_argument("--max-force", type=number, default=None, metavar="F", help="limit of the motor force |F_m| [N]")
    p.add_argument("--max-power", type=number, default=None, metavar="P", help="limit of the motor power |P_m| [W]")
    p.add_argument("--target", type=number, default=None, metavar="H",
                   help="height to reach for liftoff_time, positive_work, efficiency [m] (default: the best sine's)")
    p.add_argument("--bound", type=bound_spec, action="append", metavar="NAME=LO:HI",
                   help="a parameter's search bounds, repeatable (e.g. frequency=4:12, amplitude=-4e-3:4e-3)")
    p.add_argument("--allow-impulses", action="store_true",
                   help="do not force the waveform to start and stop at rest (no force or power limit then)")
    p.add_argument("--budget", type=_chunk_size, default=20000, metavar="N", help="evaluations (default 20000)")
    p.add_argument("--seed", type=positive_int, default=0, help="the search's seed (default 0)")
    p.add_argument("--method", choices=METHODS, default="auto", help="the batches' method (default auto)")
    _substrate_option(p)
    p.add_argument("--threads", type=positive_int, default=None, help="worker threads (default: all)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(run=run_optimize, parser=p)

    p = sub.add_parser("explore", help="a local web page: the paper's map redraws as you move the sliders",
                       description="Serves a page where sliders set the drive and the robot and the jump-height "
                                   "map, its mode regions and optima redraw at once; clicking a cell shows that "
                                   "jump. Needs the optional extra: pip install 'liftoff[explore]'.")
    p.add_argument("--port", type=_port, default=8050, help="TCP port (default 8050; 0: any free port)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1, this machine only)")
    p.set_defaults(run=run_explore, parser=p)

    p = sub.add_parser("showcase", help="simulate the paper's stutter and single jumps and print them")
    p.add_argument("--method", choices=METHODS, default="auto", help="integration method")
    p.set_defaults(run=showcase, parser=p)
    return parser


def _join_negative(argv: list) -> list:
    """`--stroke -4e-3:4e-3` as `--stroke=-4e-3:4e-3`: argparse would take the range for an option."""
    out: list = []
    for arg in argv:
        if out and out[-1] == "--stroke" and arg.startswith("-") and ":" in arg:
            out[-1] = f"--stroke={arg}"
        else:
            out.append(arg)
    return out


def main(argv: Optional[list[str]] = None) -> int:
    """Entry point of the console script."""
    parser = build_parser()
    args = parser.parse_args(_join_negative(sys.argv[1:] if argv is None else list(argv)))
    # The core's InvalidArgument (and sweep's ValueError) name the argument: report them as usage errors.
    # `paper` builds its own arguments, so there only InvalidArgument (e.g. an unavailable method) counts.
    caught = InvalidArgument if args.run is run_paper else ValueError
    try:
        return args.run(args)
    except caught as error:
        args.parser.error(str(error).splitlines()[0] if str(error) else type(error).__name__)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (`liftoff showcase | head`): the Python docs' idiom, so that the
        # exit's own flush of stdout raises no second error and no traceback is printed.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    return 1


if __name__ == "__main__":
    sys.exit(main())
