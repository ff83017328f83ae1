#!/usr/bin/env python3
"""liftoff's rigid-ground CVODE path against heyoka.py on the paper's grid, side by side.

The paper's model (MODEL.md in shared/, summed up in docs/model.md: Eq. 1, the events, the end
rules) with the sine actuator is written a second time as a heyoka.py hybrid event loop; both
engines run the same cases in one process, and both are checked against liftoff's closed-form
method ("exact"). heyoka.py is an
optional dependency of this benchmark only (pip install heyoka): without it the script exits
with status 2.

Usage: python bench/bench_heyoka.py [--f-step 2 --phi-step 2] [--blocks 5] [--tol auto]
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
import time
from typing import Any, Callable, Optional

import numpy as np

try:
    import heyoka as hy
except ImportError:  # an optional benchmark dependency, never a core one
    hy = None

import liftoff

# heyoka reports the terminal event i that stopped propagate_until as the outcome -(i + 1).
_EV_LIFTOFF, _EV_TOUCHDOWN, _EV_ENERGY = -1, -2, -3
# The heyoka tolerances tried by --tol auto, largest (cheapest) first.
AUTO_TOLS = (1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 1e-9, 1e-10, 1e-12, 1e-14)


def paper_grid(f_step: int = 1, phi_step: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The paper's grid (112 frequencies in [2, 30] Hz x 60 phases 2 pi j / 60), every n-th of each."""
    frequency = np.linspace(2.0, 30.0, 112)[::f_step]
    phase = (2.0 * np.pi * np.arange(60) / 60.0)[::phi_step]
    return frequency, phase


class _ApexMeter:
    """The non-terminal apex event's callback: the highest x at a v = 0 in the air."""

    def __init__(self) -> None:
        """Starts with no apex (h = 0, the height without lift-off)."""
        self.h = 0.0

    def __deepcopy__(self, memo: dict) -> "_ApexMeter":
        """heyoka deep-copies callbacks; this one must stay shared with HeyokaRigid."""
        return self

    def __call__(self, ta: Any, t: float, d_sgn: int) -> None:
        """Reads x at the apex time from the step's dense output."""
        ta.update_d_output(t)
        x = ta.d_output[0]
        if x > self.h:
            self.h = x


class HeyokaRigid:
    """The rigid-ground sine model as one heyoka integrator, compiled once, reused for every case.

    State (x, v); runtime parameters par[0..5] = (w = 2 pi f, phi, A, on_ground, running,
    energy_gate). The phase flags switch the spring-damper and the drive on and off, so that
    one compiled integrator serves every phase: ground (x < 0) and air, with the actuator
    running or stopped. Terminal events: lift-off (x crosses 0 upward), touchdown (x crosses
    0 downward), energy exhausted (E crosses 0 downward, gated to the ground after T);
    non-terminal: apex (v crosses 0 downward, gated to the air).
    """

    def __init__(self, robot: Optional[liftoff.Robot] = None, tol: Optional[float] = None) -> None:
        """Builds and JIT-compiles the integrator (tol None: heyoka's default, machine epsilon)."""
        r = robot or liftoff.Robot()
        self.m, self.m_a, self.k, self.c, self.g, self.e = r.m, r.m_a, r.k, r.c, r.g, r.e
        self.mu = r.m_a / r.m  # m_a / m: the share of x_a'' and of the jumps of x_a' that the rod feels
        m, k, c, g = self.m, self.k, self.c, self.g
        x, v = hy.make_vars("x", "v")
        w, phi, amp, ground, running, egate = (hy.par[i] for i in range(6))
        # Eq. 1: x'' = -(m_a/m) x_a'' - [ground] (c v + k x) / m - g, x_a'' = -A w^2 sin(w t + phi).
        accel = running * self.mu * amp * w**2 * hy.sin(w * hy.time + phi) - ground * ((c / m) * v + (k / m) * x) - g
        energy = 0.5 * m * v**2 + 0.5 * k * x**2 + m * g * x
        self.apex = _ApexMeter()
        t_events = [
            hy.t_event(x, direction=hy.event_direction.positive),  # lift-off
            hy.t_event(x, direction=hy.event_direction.negative),  # touchdown
            # E <= 0 on the ground after T: it can never lift off again (a constant 1 elsewhere).
            hy.t_event(egate * energy + (1.0 - egate), direction=hy.event_direction.negative),
        ]
        nt_events = [hy.nt_event(v * (1.0 - ground) + ground, callback=self.apex, direction=hy.event_direction.negative)]
        kwargs: dict[str, Any] = {"t_events": t_events, "nt_events": nt_events, "pars": [0.0] * 6}
        if tol is not None:
            kwargs["tol"] = tol
        t0 = time.perf_counter()
        self.ta = hy.taylor_adaptive([(x, v), (v, accel)], [0.0, 0.0], **kwargs)
        self.compile_s = time.perf_counter() - t0
        self.tol = self.ta.tol
        self.order = self.ta.order
        self._state = self.ta.state  # views on the integrator's own buffers, valid for its lifetime
        self._pars = self.ta.pars
        self._time_limit = int(hy.taylor_outcome.time_limit)
        self.steps = 0  # heyoka steps taken since the last reset, all cases together
        self.segments = 0  # propagate_until calls (one per phase segment)

    def _ballistic_end(self, t: float, x: float, v: float) -> float:
        """Airborne with the actuator stopped: adds the flight's apex, returns its touchdown time."""
        if x > self.apex.h:
            self.apex.h = x
        if v > 0.0:
            top = x + 0.5 * v * v / self.g
            if top > self.apex.h:
                self.apex.h = top
        height = x if x > 0.0 else 0.0
        root = math.sqrt(v * v + 2.0 * self.g * height)
        return t + ((v + root) / self.g if v >= 0.0 else 2.0 * height / (root - v))

    def run(
        self, f: float, phi: float, amplitude: float = 0.004, cycles: float = 1.0, time_after_stop: float = 5.0
    ) -> tuple[float, int, float, str]:
        """One case from rest: (h_max, n_flights, t_end, status) as liftoff reports them."""
        ta, st, pars, apex = self.ta, self._state, self._pars, self.apex
        m, k, g, mu = self.m, self.k, self.g, self.mu
        w = 2.0 * math.pi * f
        T = cycles / f
        x = -m * g / k  # at rest in static equilibrium
        v = -mu * amplitude * w * math.cos(phi)  # the start impulse: v jumps by -(m_a/m) x_a'(0+)
        ground = x < 0.0 or (x == 0.0 and v <= 0.0)
        running = True
        apex.h = 0.0
        n_flights = 0
        t = 0.0
        ta.reset_cooldowns()
        while True:
            ta.time = t
            st[0] = x
            st[1] = v
            pars[0] = w
            pars[1] = phi
            pars[2] = amplitude
            pars[3] = 1.0 if ground else 0.0
            pars[4] = 1.0 if running else 0.0
            pars[5] = 1.0 if (ground and not running) else 0.0
            res = ta.propagate_until(T if running else T + time_after_stop)
            self.segments += 1
            self.steps += res[3]
            oc = int(res[0])
            t = ta.time
            x = float(st[0])
            v = float(st[1])
            if oc == _EV_LIFTOFF:
                n_flights += 1
                ground = False
                if not running:  # the first touchdown after T ends the case (rule 1)
                    t_end = self._ballistic_end(t, x, v)  # before reading apex.h: it adds this flight's
                    return apex.h, n_flights, t_end, "ok"
            elif oc == _EV_TOUCHDOWN:
                v = self.e * v
                ground = True
            elif oc == _EV_ENERGY:  # rule 2, found by the gated energy event
                return apex.h, n_flights, t, "ok"
            elif oc == self._time_limit:
                if not running:  # rule 3
                    return apex.h, n_flights, t, "time_limit"
                # The actuator stops at T: v jumps by +(m_a/m) x_a'(T-).
                t = T
                v = v + mu * amplitude * w * math.cos(w * T + phi)
                running = False
                if not ground:
                    t_end = self._ballistic_end(t, x, v)
                    return apex.h, n_flights, t_end, "ok"
                if 0.5 * m * v * v + 0.5 * k * x * x + m * g * x <= 0.0:  # rule 2 at T itself
                    return apex.h, n_flights, t, "ok"
            else:
                return apex.h, n_flights, t, f"heyoka outcome {oc}"

    def run_grid(
        self, frequency: np.ndarray, phase: np.ndarray, progress: Optional[Callable[[int], None]] = None
    ) -> dict[str, np.ndarray]:
        """Every (f, phi) of the outer product, phase fastest (liftoff.sweep's row order)."""
        n = len(frequency) * len(phase)
        h = np.empty(n)
        nf = np.empty(n, dtype=np.int64)
        te = np.empty(n)
        ok = np.empty(n, dtype=bool)
        i = 0
        for f in frequency:
            for p in phase:
                h[i], nf[i], te[i], status = self.run(float(f), float(p))
                ok[i] = status == "ok"
                i += 1
            if progress:
                progress(len(phase))
        return {"h_max": h, "n_flights": nf, "t_end": te, "ok": ok}


def liftoff_grid(frequency: np.ndarray, phase: np.ndarray, method: str, rtol: Optional[float]) -> Any:
    """liftoff.sweep of the grid on one C++ thread (the per-case time with little Python around it)."""
    return liftoff.sweep(frequency, phase, method=method, threads=1, progress=False, rtol=rtol)


def errors(values: dict[str, np.ndarray], exact: Any) -> dict[str, float]:
    """Max |h_max - exact|, the n_flights mismatches and max |t_end - exact| over the cases."""
    return {
        "h_max_abs": float(np.max(np.abs(values["h_max"] - exact["h_max"].to_numpy()))),
        "n_flights_mismatch": int(np.sum(values["n_flights"] != exact["n_flights"].to_numpy())),
        "t_end_abs": float(np.max(np.abs(values["t_end"] - exact["t_end"].to_numpy()))),
    }


def frame_values(df: Any) -> dict[str, np.ndarray]:
    """The compared columns of a liftoff.sweep frame as arrays."""
    return {"h_max": df["h_max"].to_numpy(), "n_flights": df["n_flights"].to_numpy(), "t_end": df["t_end"].to_numpy()}


def choose_tol(frequency: np.ndarray, phase: np.ndarray, exact: Any, target: float, say: Callable[[str], None]) -> float:
    """The largest heyoka tol in AUTO_TOLS whose max |h_max - exact| is <= target (liftoff cvode's)."""
    chosen = AUTO_TOLS[-1]
    for tol in AUTO_TOLS:
        model = HeyokaRigid(tol=tol)
        err = errors(model.run_grid(frequency, phase), exact)
        say(f"  tol {tol:8.1e}  order {model.order:2d}  compiled in {model.compile_s:.2f} s  "
            f"max |dh| {err['h_max_abs']:.2e} m  n_flights mismatches {err['n_flights_mismatch']}")
        if err["h_max_abs"] <= target and err["n_flights_mismatch"] == 0:
            chosen = tol
            break
    return chosen


def main(argv: Optional[list[str]] = None) -> int:
    """Parses the options, checks both engines against the exact method and times them interleaved."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0] + " Exits 2 if heyoka.py is missing.")
    ap.add_argument("--f-step", type=int, default=1, help="every n-th of the 112 frequencies (default 1: all)")
    ap.add_argument("--phi-step", type=int, default=1, help="every n-th of the 60 phases (default 1: all)")
    ap.add_argument("--blocks", type=int, default=5, help="timed blocks of each engine, alternating (default 5)")
    ap.add_argument("--tol", default="auto",
                    help="heyoka tolerance, or 'auto': the largest whose h_max error against the exact method "
                         "is at most liftoff cvode's (default auto)")
    ap.add_argument("--rtol", type=float, default=None, help="liftoff CVODE rtol (default: liftoff's, 3e-10)")
    ap.add_argument("--json", metavar="FILE", help="also write the results as JSON to FILE")
    ap.add_argument("--progress", action="store_true", help="a tqdm progress bar for the timed heyoka blocks")
    args = ap.parse_args(argv)
    if hy is None:
        print("bench_heyoka.py: heyoka.py is not installed (pip install heyoka); nothing to compare", file=sys.stderr)
        return 2
    if args.f_step < 1 or args.phi_step < 1 or args.blocks < 1:
        ap.error("--f-step, --phi-step and --blocks must be positive")
    say = lambda s: print(s, flush=True)  # noqa: E731

    frequency, phase = paper_grid(args.f_step, args.phi_step)
    n = len(frequency) * len(phase)
    say(f"bench_heyoka: {len(frequency)} frequencies x {len(phase)} phases = {n} cases, A = 4 mm, N = 1, rigid ground")
    say(f"  liftoff {getattr(liftoff, '__version__', '?')}, heyoka {hy.__version__}, numpy {np.__version__}, "
        f"{platform.machine()} {platform.processor() or ''}".rstrip())

    exact = liftoff_grid(frequency, phase, "exact", None)
    cv = liftoff_grid(frequency, phase, "cvode", args.rtol)
    cv_err = errors(frame_values(cv), exact)
    say(f"liftoff cvode (rtol {args.rtol or 3e-10:g}) against exact: max |dh| {cv_err['h_max_abs']:.2e} m, "
        f"n_flights mismatches {cv_err['n_flights_mismatch']}, max |dt_end| {cv_err['t_end_abs']:.2e} s")
    if args.tol == "auto":
        say("heyoka tolerance matched to that error:")
        tol = choose_tol(frequency, phase, exact, cv_err["h_max_abs"], say)
    else:
        tol = float(args.tol)
    model = HeyokaRigid(tol=tol)
    hv = model.run_grid(frequency, phase)
    hy_err = errors(hv, exact)
    # heyoka keeps compiled integrators in an in-memory cache: a tolerance the scan built comes back at once.
    say(f"heyoka tol {tol:g} (order {model.order}, built once in {model.compile_s:.2f} s) against exact: "
        f"max |dh| {hy_err['h_max_abs']:.2e} m, n_flights mismatches {hy_err['n_flights_mismatch']}, "
        f"max |dt_end| {hy_err['t_end_abs']:.2e} s, cases not ok {int(np.sum(~hv['ok']))}")

    # Counters: liftoff's per-case CVODE statistics on a sample, heyoka's steps and segments.
    model.steps = model.segments = 0
    model.run_grid(frequency, phase)
    hy_steps, hy_segments = model.steps / n, model.segments / n
    stats = [liftoff.simulate(float(f), float(p), method="cvode", rtol=args.rtol).stats for f in frequency for p in phase]
    cv_counts = {key: float(np.mean([s[key] for s in stats])) for key in stats[0]}
    say("per case: liftoff cvode " + ", ".join(f"{k} {v:.1f}" for k, v in cv_counts.items()))
    say(f"per case: heyoka steps {hy_steps:.1f}, segments (propagate_until calls) {hy_segments:.1f}")

    # heyoka's time inside propagate_until against the Python event loop around it (one untimed pass).
    inner = [0.0]
    propagate = model.ta.propagate_until

    def timed_propagate(t_stop: float) -> Any:
        t0 = time.perf_counter()
        out = propagate(t_stop)
        inner[0] += time.perf_counter() - t0
        return out

    class _Timed:
        def __init__(self, ta: Any) -> None:
            self._ta = ta

        def __getattr__(self, name: str) -> Any:
            return timed_propagate if name == "propagate_until" else getattr(self._ta, name)

        def __setattr__(self, name: str, value: Any) -> None:
            if name == "_ta":
                object.__setattr__(self, name, value)
            else:
                setattr(self._ta, name, value)

    real_ta = model.ta
    model.ta = _Timed(real_ta)
    t0 = time.perf_counter()
    model.run_grid(frequency, phase)
    wrapped_total = time.perf_counter() - t0
    model.ta = real_ta

    # Timed blocks, alternating: liftoff cvode (the whole grid, one thread), liftoff exact, heyoka.
    bar = None
    if args.progress:
        try:
            from tqdm import tqdm

            bar = tqdm(total=args.blocks * n, desc="heyoka", unit="case", leave=False)
        except ImportError:
            bar = None
    t_lo, t_hy, t_ex = [], [], []
    for _ in range(args.blocks):
        t0 = time.perf_counter()
        liftoff_grid(frequency, phase, "cvode", args.rtol)
        t_lo.append((time.perf_counter() - t0) / n)
        t0 = time.perf_counter()
        liftoff_grid(frequency, phase, "exact", None)  # a reference row: liftoff's closed-form path
        t_ex.append((time.perf_counter() - t0) / n)
        t0 = time.perf_counter()
        model.run_grid(frequency, phase, progress=bar.update if bar else None)
        t_hy.append((time.perf_counter() - t0) / n)
    if bar:
        bar.close()
    ratios = [a / b for a, b in zip(t_lo, t_hy)]
    us = lambda xs: " ".join(f"{1e6 * x:7.1f}" for x in xs)  # noqa: E731
    say(f"\ntimed, {args.blocks} alternating blocks of {n} cases, one thread (us per case):")
    say(f"  liftoff cvode   {us(t_lo)}   median {1e6 * statistics.median(t_lo):7.1f}")
    say(f"  heyoka          {us(t_hy)}   median {1e6 * statistics.median(t_hy):7.1f}")
    say(f"  liftoff exact   {us(t_ex)}   median {1e6 * statistics.median(t_ex):7.1f}   (reference)")
    say(f"  ratio liftoff/heyoka per block  {' '.join(f'{r:5.2f}' for r in ratios)}   "
        f"median {statistics.median(ratios):.2f}  (target <= 1.5)")
    share = inner[0] / wrapped_total
    say(f"  heyoka's share inside propagate_until {100 * share:.0f}% (the rest is this script's Python event loop): "
        f"about {1e6 * statistics.median(t_hy) * share:.1f} us per case of integration")

    if args.json:
        out = {
            "cases": n, "frequencies": len(frequency), "phases": len(phase), "heyoka": hy.__version__,
            "heyoka_tol": tol, "heyoka_order": model.order, "heyoka_compile_s": model.compile_s,
            "errors_vs_exact": {"liftoff_cvode": cv_err, "heyoka": hy_err},
            "per_case_counts": {"liftoff_cvode": cv_counts, "heyoka_steps": hy_steps, "heyoka_segments": hy_segments},
            "us_per_case": {"liftoff_cvode": [1e6 * x for x in t_lo], "heyoka": [1e6 * x for x in t_hy],
                            "liftoff_exact": [1e6 * x for x in t_ex]},
            "ratio_liftoff_over_heyoka": ratios, "heyoka_share_in_propagate": share,
        }
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
