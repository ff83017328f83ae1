"""Optimal actuation (MODEL.md, "Optimal actuation"): the waveform that jumps highest, lifts off
soonest or needs the least positive work under an actuator's limits, and the best sine under the
same limits to compare it with.

``optimize`` searches one waveform family (``sine``, ``harmonics`` or ``spline``) with CMA-ES
and IPOP restarts (the ``cma`` package), or with NSGA-II (``pymoo``) for the height-against-work
front. Every population is one call of the C++ batch (``_core._batch``, the GIL released, the
thread pool), so a search is as deterministic as the batch: the same seed gives the same history
on any number of threads. Candidates that break a limit are penalised and never returned; the
returned optimum is re-simulated with CVODE at rtol 1e-11 and checked with ``check_limits``.
Both packages are the optional extra ``liftoff[optimize]`` and load only when a search runs.
"""

from __future__ import annotations

import json
import math
import operator
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np
import pandas as pd

from . import _core
from .limits import ActuatorLimits, check_limits
from .sweep import _threads
from .waveform import Waveform

__all__ = ["OBJECTIVES", "FAMILIES", "OptimizeResult", "optimize", "nondominated"]

OBJECTIVES = ("height", "liftoff_time", "positive_work", "efficiency", "pareto")
"""The objectives ``optimize`` takes."""
FAMILIES = ("sine", "harmonics", "spline")
"""The waveform families ``optimize`` searches."""

METHODS = ("auto", "cvode", "exact")
DEFAULT_FREQUENCY = (2.0, 30.0)
"""Default bounds of the (base) frequency [Hz], the paper's Fig. 2 range."""
DEFAULT_DURATION = (0.02, 0.25)
"""Default bounds of the spline's duration T [s]."""
PAPER_AMPLITUDE = 0.004
"""The paper's A [m]: the amplitude bound when no stroke limit is given."""
MARGIN = 1e-6
"""Relative margin by which the search tightens every limit, so that an optimum pressed against a
limit still meets it when re-simulated with CVODE (a 1 ppm margin is far below any actuator's
tolerance)."""
CHECK_RTOL = 1e-11
"""CVODE's rtol for the re-simulation of the returned optimum."""
TARGET_RTOL = 1e-6
"""A height counts as meeting the target within this relative distance (in the search and when
re-simulated): the solvers' accuracy. The baseline's own searches use no such tolerance and twice
the margin, so that the best sine, embedded in a richer family, is feasible there too."""
TARGET_SLACK = 1e-7
"""The default target is the best sine's height (CVODE, rtol 1e-11) less this relative slack, which
covers the exact method's and CVODE's difference on the same jump."""
BASELINE_BUDGET = 5000
"""The baseline's sine search takes min(budget, BASELINE_BUDGET) evaluations: 2 or 3 parameters."""
NSGA_POPULATION = 40
"""NSGA-II's population size for the pareto objective."""
_PENALTY = 1e3  # the fitness of a failed case, above every other (heights, times, works and efficiencies)
_WEIGHT = 1.0
"""The weight of the relative violation in the penalised fitness (an exact L1 penalty: a 1% excess
costs 10 mm of height, 10 ms, 10 mJ or 0.01 of efficiency, far more than it could gain)."""
_FIRST_RUN_SHARE = 0.5  # the first CMA-ES run may spend at most this share of the budget: restarts follow
_FROM_BEST: Optional[bool] = None  # the first run starts from the design's best point (None: for the sine only)
_WORST = {"height": 0.0, "pareto": 0.0, "liftoff_time": 10.0, "positive_work": 10.0, "efficiency": 0.0}
_WIDE = 1e3  # a stroke wide enough to read a waveform's range without a stroke limit [m]


# --- families ------------------------------------------------------------------------------------


def _pair(name: str, value: Any) -> tuple:
    try:
        lo, hi = value
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise TypeError(f"bounds[{name!r}] = {value!r}: expected a pair (lo, hi) of numbers") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"bounds[{name!r}] = {value!r}: must be finite")
    if lo > hi:
        raise ValueError(f"bounds[{name!r}] = ({lo!r}, {hi!r}): lo > hi")
    return lo, hi


class _Family:
    """A waveform family's search space: named physical parameters, each in [lo, hi] (searched when
    lo < hi), mapped from the unit cube; builds the Waveforms of a population."""

    name = ""
    keys: tuple = ()
    offset = True  # whether x_a gets a constant that centres its range in the stroke

    def __init__(self, names: list, lo: list, hi: list):
        self.names = list(names)
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.free = np.flatnonzero(self.hi > self.lo)

    @property
    def dimension(self) -> int:
        return len(self.free)

    def physical(self, unit: np.ndarray) -> np.ndarray:
        p = np.repeat(self.lo[None, :], len(unit), axis=0)
        p[:, self.free] = self.lo[self.free] + np.clip(unit, 0.0, 1.0) * (self.hi - self.lo)[self.free]
        return p

    def unit(self, p: np.ndarray) -> np.ndarray:
        span = (self.hi - self.lo)[self.free]
        return np.clip((np.asarray(p, dtype=float)[self.free] - self.lo[self.free]) / span, 0.0, 1.0)

    def columns(self, p: np.ndarray) -> dict:
        """The history's parameter columns."""
        return {name: p[:, i] for i, name in enumerate(self.names)}

    def waveform(self, p: np.ndarray, offset: float = 0.0) -> Waveform:
        raise NotImplementedError

    def embed(self, sine: Waveform) -> Optional[np.ndarray]:
        """A physical parameter vector whose waveform is (close to) this sine, or None."""
        return None


def _half(n: np.ndarray) -> np.ndarray:
    """Cycles rounded to a whole number of half cycles (at least 1/2): x_a' = 0 at both ends."""
    return np.maximum(0.5, np.round(2.0 * np.asarray(n)) / 2.0)


class _Sine(_Family):
    """A sin(2 pi f t + phi), T = N / f. At rest: phi = 3 pi/2 or pi/2 (the sign of the signed
    amplitude a: x_a = -a cos(2 pi f t)) and N a whole number of half cycles."""

    name = "sine"
    offset = False

    def __init__(self, bounds: dict, amplitude: float, at_rest: bool):
        self.at_rest = at_rest
        self.keys = ("frequency", "amplitude", "cycles") + (() if at_rest else ("phase",))
        f = bounds.get("frequency", DEFAULT_FREQUENCY)
        a = bounds.get("amplitude", (0.0, amplitude))
        n = bounds.get("cycles", (1.0, 1.0))
        if a[0] < 0:
            raise ValueError(f"bounds['amplitude'] = {a!r}: a sine's amplitude is >= 0")
        self.a_lo = a[0]
        if at_rest:  # the signed amplitude: |a| in [lo, hi], its sign picks the phase
            super().__init__(["frequency", "amplitude", "cycles"], [f[0], -a[1], n[0]], [f[1], a[1], n[1]])
        else:
            phi = bounds.get("phase", (0.0, 2 * math.pi))
            super().__init__(["frequency", "amplitude", "phase", "cycles"], [f[0], a[0], phi[0], n[0]],
                             [f[1], a[1], phi[1], n[1]])

    def _decode(self, p: np.ndarray) -> tuple:
        if self.at_rest:
            a = p[:, 1]
            hi = self.hi[1]
            size = np.abs(a) if hi <= 0 or self.a_lo == 0 else self.a_lo + np.abs(a) / hi * (hi - self.a_lo)
            return p[:, 0], size, np.where(a >= 0, 1.5 * math.pi, 0.5 * math.pi), _half(p[:, 2])
        return p[:, 0], p[:, 1], p[:, 2], p[:, 3]

    def columns(self, p: np.ndarray) -> dict:
        f, a, phi, n = self._decode(p)
        return {"frequency": f, "amplitude": a, "phase": phi, "cycles": n}

    def waveform(self, p: np.ndarray, offset: float = 0.0) -> Waveform:
        f, a, phi, n = (float(v[0]) for v in self._decode(np.asarray(p, dtype=float)[None, :]))
        return Waveform.sine(a, f, phi, n)

    def embed(self, sine: Waveform) -> Optional[np.ndarray]:
        d = sine.to_dict()
        if self.at_rest:
            return np.array([d["frequency"], d["amplitude"] * -math.sin(d["phase"]), d["cycles"]])
        return np.array([d["frequency"], d["amplitude"], d["phase"], d["cycles"]])


class _Harmonics(_Family):
    """offset + sum_k A_k sin(2 pi k f t + phi_k), T = N / f. At rest: a cosine series,
    x_a = offset + sum_k a_k cos(2 pi k f t) (phi_k = pi/2, or 3 pi/2 for a_k < 0), with N a whole
    number of half cycles (default 1/2: the series on [0, T] with f = 1/(2T)); x_a' is then
    sum of sines, zero at t = 0 and t = T."""

    name = "harmonics"

    def __init__(self, bounds: dict, half_stroke: float, terms: int, at_rest: bool):
        self.at_rest, self.terms = at_rest, terms
        self.keys = ("frequency", "amplitude", "cycles") + (() if at_rest else ("phase",))
        f = bounds.get("frequency", DEFAULT_FREQUENCY)
        n = bounds.get("cycles", (0.5, 0.5) if at_rest else (1.0, 1.0))
        if at_rest:
            a = bounds.get("amplitude", (-half_stroke, half_stroke))
            names = ["frequency", "cycles"] + [f"a{k}" for k in range(1, terms + 1)]
            super().__init__(names, [f[0], n[0]] + [a[0]] * terms, [f[1], n[1]] + [a[1]] * terms)
        else:
            a = bounds.get("amplitude", (0.0, half_stroke))
            phi = bounds.get("phase", (0.0, 2 * math.pi))
            names = (["frequency", "cycles"] + [f"A{k}" for k in range(1, terms + 1)]
                     + [f"phi{k}" for k in range(1, terms + 1)])
            super().__init__(names, [f[0], n[0]] + [a[0]] * terms + [phi[0]] * terms,
                             [f[1], n[1]] + [a[1]] * terms + [phi[1]] * terms)

    def columns(self, p: np.ndarray) -> dict:
        out = super().columns(p)
        if self.at_rest:
            out["cycles"] = _half(p[:, 1])
        return out

    def waveform(self, p: np.ndarray, offset: float = 0.0) -> Waveform:
        p = np.asarray(p, dtype=float)
        K = self.terms
        if self.at_rest:
            a = p[2:2 + K]
            return Waveform.harmonics(float(p[0]), np.abs(a).tolist(),
                                      np.where(a >= 0, 0.5 * math.pi, 1.5 * math.pi).tolist(),
                                      cycles=float(_half(p[1])), offset=float(offset))
        return Waveform.harmonics(float(p[0]), p[2:2 + K].tolist(), p[2 + K:2 + 2 * K].tolist(), cycles=float(p[1]),
                                  offset=float(offset))

    def embed(self, sine: Waveform) -> Optional[np.ndarray]:
        d = sine.to_dict()
        p = self.lo.copy()
        if self.at_rest:
            if abs(math.cos(d["phase"])) > 1e-12:
                return None
            n_b = float(_half(np.clip(0.5, self.lo[1], self.hi[1])))
            k = d["cycles"] / n_b  # the sine is term k of the series on the same [0, T]
            if abs(k - round(k)) > 1e-12 or not 1 <= round(k) <= self.terms:
                return None
            p[0], p[1] = d["frequency"] / k, n_b
            p[2:] = 0.0
            p[1 + int(round(k))] = d["amplitude"] * math.sin(d["phase"])
        else:
            p[0], p[1] = d["frequency"], d["cycles"]
            p[2:2 + self.terms] = 0.0
            p[2] = d["amplitude"]
            p[2 + self.terms] = d["phase"] % (2 * math.pi)
        return np.clip(p, self.lo, self.hi)


class _Spline(_Family):
    """A C2 cubic spline through `knots` samples x_0 = 0, x_1, ..., x_(n-1) at t_i = i T / (n - 1)
    (plus an offset): clamped (x_a' = 0 at both ends) at rest, not-a-knot otherwise."""

    name = "spline"
    keys = ("duration", "knot")

    def __init__(self, bounds: dict, stroke_width: float, knots: int, at_rest: bool):
        self.at_rest, self.knots = at_rest, knots
        T = bounds.get("duration", DEFAULT_DURATION)
        x = bounds.get("knot", (-stroke_width, stroke_width))
        names = ["duration"] + [f"x{i}" for i in range(1, knots)]
        super().__init__(names, [T[0]] + [x[0]] * (knots - 1), [T[1]] + [x[1]] * (knots - 1))

    def waveform(self, p: np.ndarray, offset: float = 0.0) -> Waveform:
        p = np.asarray(p, dtype=float)
        t = np.linspace(0.0, float(p[0]), self.knots)
        x = np.concatenate([[0.0], p[1:]]) + offset
        return Waveform.from_samples(t, x, bc_type="clamped" if self.at_rest else "not-a-knot")

    def embed(self, sine: Waveform) -> Optional[np.ndarray]:
        t = np.linspace(0.0, sine.duration, self.knots)
        x = sine.position(t)
        return np.clip(np.concatenate([[sine.duration], x[1:] - x[0]]), self.lo, self.hi)


# --- evaluation ----------------------------------------------------------------------------------


class _Bar:
    """A tqdm bar over evaluations in a terminal (nothing otherwise)."""

    def __init__(self, enabled: bool, total: int, desc: str):
        self.bar = None
        if enabled and sys.stderr.isatty():
            from tqdm.auto import tqdm

            self.bar = tqdm(total=total, desc=desc, unit="eval", smoothing=0.1)

    def update(self, n: int) -> None:
        if self.bar is not None:
            self.bar.update(n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


_RESULTS = ("h_max", "t_liftoff", "positive_work", "efficiency", "peak_force", "peak_motor_power", "n_impulses")


class _Problem:
    """Evaluates populations: builds the waveforms, checks stroke, speed and acceleration on each
    waveform, simulates the population in one batch, then checks force and power and the target."""

    def __init__(self, family: _Family, objective: str, limits: ActuatorLimits, target: Optional[float], robot: Any,
                 method: str, threads: Optional[int], bar: _Bar, budget: int, margin: float = MARGIN,
                 target_rtol: float = TARGET_RTOL, client: Any = None):
        self.family, self.objective, self.limits, self.target = family, objective, limits, target
        self.search_target = None if target is None else target * (1 - target_rtol)
        self.robot, self.method, self.threads, self.bar, self.budget = robot, method, threads, bar, budget
        self.client = client
        s = limits.stroke
        if s is not None:  # the search's stroke, MARGIN inside the limit on both sides
            centre, half = (s[0] + s[1]) / 2, (s[1] - s[0]) / 2 * (1 - margin)
            self.stroke = (centre - half, centre + half)
        else:
            self.stroke = None
        shrink = 1 - margin
        self.max = {name: (None if getattr(limits, name) is None else getattr(limits, name) * shrink)
                    for name in ("max_speed", "max_acceleration", "max_force", "max_power")}
        self.rows: list = []
        self._history: Optional[tuple] = None
        self.evaluations = 0
        self.time = {"candidates": 0.0, "simulation": 0.0}

    def __call__(self, unit: np.ndarray, run: int, generation: int) -> dict:
        unit = np.atleast_2d(np.asarray(unit, dtype=float))
        n = len(unit)
        start = time.perf_counter()
        p = self.family.physical(unit)
        waves = [self.family.waveform(row) for row in p]
        lo = np.empty(n)
        hi = np.empty(n)
        speed = np.empty(n)
        accel = np.empty(n)
        for i, w in enumerate(waves):
            rows = _core._check_limits(w, None, self.method, stroke=(-_WIDE, _WIDE), max_speed=None,
                                       max_acceleration=None, max_force=None, max_power=None)
            lo[i], hi[i], speed[i], accel[i] = (r["peak"] for r in rows)
        self.time["candidates"] += time.perf_counter() - start
        start = time.perf_counter()
        robots = None if self.robot is None else [self.robot]
        if self.client is None:
            cols = _core._batch(waves, robots=robots, method=self.method, threads=self.threads)
        else:  # the population as tasks on the Dask cluster: the same columns, bit for bit
            from .distributed import batch_columns

            # A population is small: one task per worker thread, not the sweeps' 1e4-case tasks.
            cores = max(1, sum(self.client.nthreads().values()))
            cols = batch_columns(self.client, waves, robots, self.method, self.threads, None, None,
                                 -(-len(waves) // cores), None)
        self.time["simulation"] += time.perf_counter() - start
        h = np.asarray(cols["h_max"], dtype=float)
        ok = (np.asarray(cols["status"]) == 0) & np.isfinite(h)
        violation = np.zeros(n)
        offset = np.zeros(n)
        if self.stroke is not None:
            a, b = self.stroke
            width = b - a
            if self.family.offset:  # centre the range in the stroke: only the travel counts
                offset = (a + b) / 2 - (lo + hi) / 2
                violation += np.maximum(0.0, (hi - lo) - width) / width
            else:
                violation += (np.maximum(0.0, hi - b) + np.maximum(0.0, a - lo)) / width
        for name, peak in (("max_speed", speed), ("max_acceleration", accel),
                           ("max_force", np.asarray(cols["peak_force"], dtype=float)),
                           ("max_power", np.asarray(cols["peak_motor_power"], dtype=float))):
            limit = self.max[name]
            if limit is not None:
                excess = np.where(np.isfinite(peak), np.maximum(0.0, peak / limit - 1.0), 10.0)
                violation += excess
        if self.search_target is not None:
            violation += np.maximum(0.0, (self.search_target - np.where(ok, h, 0.0)) / self.target)
        violation[~ok] += 10.0
        feasible = violation == 0.0
        value = self._value(cols)
        fitness = np.where(np.isfinite(value), value, _WORST[self.objective]) + _WEIGHT * violation
        fitness[~ok] = _PENALTY + violation[~ok]
        first = self.evaluations
        self.evaluations += n
        record = {"evaluation": np.arange(first, first + n), "run": np.full(n, run), "generation": np.full(n, generation)}
        record.update(self.family.columns(p))
        record["offset"] = offset
        for name in _RESULTS:
            record[name] = np.asarray(cols[name])
        record.update(stroke_min=lo + offset, stroke_max=hi + offset, peak_speed=speed, peak_acceleration=accel,
                      status=np.asarray(cols["status"]), violation=violation, feasible=feasible, fitness=fitness)
        self.rows.append((record, p))
        self.bar.update(n)
        return {"fitness": fitness, "violation": violation, "h": np.where(ok, h, 0.0),
                "work": np.where(ok & np.isfinite(cols["positive_work"]), cols["positive_work"], _PENALTY)}

    def _value(self, cols: dict) -> np.ndarray:
        """The objective as a value to minimise."""
        if self.objective in ("height", "pareto"):
            return -np.asarray(cols["h_max"], dtype=float)
        if self.objective == "liftoff_time":
            return np.asarray(cols["t_liftoff"], dtype=float)
        if self.objective == "positive_work":
            return np.asarray(cols["positive_work"], dtype=float)
        return -np.asarray(cols["efficiency"], dtype=float)

    def history(self) -> tuple:
        """The history DataFrame and the matching physical parameter matrix."""
        if self._history is not None and self._history[0] == len(self.rows):
            return self._history[1], self._history[2]
        if not self.rows:
            return pd.DataFrame(), np.empty((0, len(self.family.names)))
        names = list(self.rows[0][0])
        data = {name: np.concatenate([r[name] for r, _ in self.rows]) for name in names}
        data["status"] = pd.Categorical.from_codes(data["status"], categories=list(_core.STATUSES))
        data["best"] = np.minimum.accumulate(np.where(data["feasible"], data["fitness"], np.inf))
        frame = pd.DataFrame(data).set_index("evaluation")
        p = np.vstack([p for _, p in self.rows])
        self._history = (len(self.rows), frame, p)
        return frame, p


def _population(dimension: int) -> int:
    return 4 + int(3 * math.log(dimension))


def _seed(seed: int, run: int) -> int:
    """A nonzero 31-bit seed for cma per (seed, run) (cma takes 0 and None as 'from the clock')."""
    return int(np.random.SeedSequence([seed, run]).generate_state(1)[0]) % (2**31 - 2) + 1


def _design(rng: np.random.Generator, n: int, d: int) -> np.ndarray:
    """A Latin hypercube of n points in the unit cube."""
    return (np.argsort(rng.uniform(size=(d, n)), axis=1).T + rng.uniform(size=(n, d))) / n


def _design_size(budget: int, d: int, popsize: int) -> int:
    """The initial design: 10 points per parameter, at most a quarter of the budget."""
    return max(1, min(10 * d, budget // 4, budget - popsize))


def _cma_search(problem: _Problem, seed: int, start: Optional[np.ndarray]) -> int:
    """An initial Latin-hypercube design (with the embedded baseline, if any), then CMA-ES runs with
    IPOP restarts (population doubled each time) until the budget is spent: the first from the
    design's best point for the sine, from a random point otherwise, and limited to half the budget;
    the others from random points. Returns the CMA-ES runs."""
    import cma

    d = problem.family.dimension
    rng = np.random.default_rng(seed)
    popsize = _population(d)
    design = _design(rng, _design_size(problem.budget, d, popsize), d)
    if start is not None:
        design[0] = start
    fitness = problem(design, 0, 0)["fitness"]
    best = design[int(np.argmin(fitness))]
    # The sine's 2 or 3 parameters are covered by the design, whose best point lies in the best basin.
    # In the richer families the best point is mostly the embedded sine, pressed against a limit:
    # started there, CMA-ES tends to stay; it stays a candidate, and the runs start at random.
    from_best = _FROM_BEST if _FROM_BEST is not None else problem.family.name == "sine"
    state = np.random.get_state()  # cma seeds numpy's global generator: leave it as it was
    run = 0
    try:
        while problem.budget - problem.evaluations >= popsize:
            x0 = best if (run == 0 and from_best) else rng.uniform(0.0, 1.0, d)
            left = problem.budget - problem.evaluations
            options = {"seed": _seed(seed, run), "bounds": [0.0, 1.0], "popsize": popsize, "verbose": -9,
                       "verb_log": 0, "verb_disp": 0, "tolfun": 1e-20, "tolfunhist": 1e-20, "tolx": 1e-13,
                       "maxfevals": max(popsize, int(left * _FIRST_RUN_SHARE)) if run == 0 else left}
            es = cma.CMAEvolutionStrategy(list(x0), 0.3, options)
            generation = 1
            while not es.stop() and problem.budget - problem.evaluations >= popsize \
                    and es.countevals + popsize <= options["maxfevals"]:
                x = es.ask()
                es.tell(x, problem(np.array(x), run + 1, generation)["fitness"].tolist())
                generation += 1
            run += 1
            popsize *= 2
    finally:
        np.random.set_state(state)
    return run


def _nsga_search(problem: _Problem, seed: int, start: Optional[np.ndarray]) -> int:
    """NSGA-II on (-h_max, positive_work) with the limits as one constraint; returns the generations."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    d = problem.family.dimension
    pop = NSGA_POPULATION
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(0.0, 1.0, (pop, d))
    if start is not None:
        x0[0] = start
    generation = [0]

    class _Front(Problem):
        def __init__(self):
            super().__init__(n_var=d, n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)

        def _evaluate(self, x, out, *args, **kwargs):
            r = problem(np.asarray(x), 0, generation[0])
            generation[0] += 1
            out["F"] = np.column_stack([-r["h"], r["work"]])
            out["G"] = r["violation"][:, None]

    generations = max(1, problem.budget // pop)
    state = np.random.get_state()
    try:
        minimize(_Front(), NSGA2(pop_size=pop, sampling=x0), ("n_gen", generations), seed=seed, verbose=False)
    finally:
        np.random.set_state(state)
    return generation[0]


def nondominated(h: Any, work: Any) -> np.ndarray:
    """Indices of the points no other point dominates (higher or equal h_max with lower or equal
    positive work, one of them strictly), ordered by h_max descending."""
    h = np.asarray(h, dtype=float)
    work = np.asarray(work, dtype=float)
    order = np.lexsort((work, -h))
    keep = []
    best = math.inf
    for i in order:
        if work[i] < best:
            keep.append(i)
            best = work[i]
    return np.asarray(keep, dtype=int)


# --- the result ----------------------------------------------------------------------------------


@dataclass
class OptimizeResult:
    """What ``optimize`` found: the optimum and the best sine under the same limits.

    ``waveform`` and ``result`` are None when no candidate met the limits and the target
    (``status`` says why); ``ratio`` is the objective's value over the baseline's (above 1 is
    better for height and efficiency, below 1 for liftoff_time and positive_work; for pareto the
    front's highest jump over the best sine's height)."""

    objective: str
    """The objective searched."""
    family: str
    """The waveform family searched."""
    limits: ActuatorLimits
    """The actuator's limits every returned waveform meets."""
    target: Optional[float]
    """The height every candidate had to reach [m] (None: no height constraint)."""
    waveform: Optional[Waveform]
    """The best waveform found (None if no candidate was feasible)."""
    result: Any
    """Its Result, re-simulated with CVODE at rtol 1e-11, with its trajectory."""
    value: float
    """The optimum's objective (h_max [m], t_liftoff [s], positive_work [J] or efficiency) from ``result``."""
    baseline: Optional[Waveform]
    """The best sine under the same limits (and target), found by the same search over the sine family."""
    baseline_result: Any
    """The baseline's Result (CVODE, rtol 1e-11, with its trajectory)."""
    baseline_value: float
    """The baseline's objective."""
    ratio: float
    """value / baseline_value (NaN without a baseline)."""
    history: pd.DataFrame
    """One row per evaluation of the search: run, generation, the parameters, the results, the
    limits' peaks, violation, feasible, fitness (minimised) and the best feasible fitness so far."""
    front: Optional[pd.DataFrame]
    """For pareto: the verified non-dominated feasible evaluations, h_max descending; else None."""
    evaluations: int
    """Evaluations of the search (the baseline's are in baseline_history)."""
    baseline_history: pd.DataFrame = field(default_factory=pd.DataFrame)
    """The baseline search's history (the same columns)."""
    status: str = "ok"
    """'ok', or 'target_not_reached' / 'infeasible' when no candidate met the target / the limits."""
    message: str = ""
    """A line on the outcome."""
    runs: int = 0
    """CMA-ES runs (the first and the IPOP restarts), or NSGA-II generations."""
    timings: dict = field(default_factory=dict)
    """Seconds: candidates (building waveforms, their limit checks), simulation (the batches),
    search (CMA-ES or NSGA-II itself and the rest of the Python loop), verification, baseline, total."""
    settings: dict = field(default_factory=dict)
    """The arguments that ran (seed, budget, terms, knots, start_at_rest, method, threads, bounds,
    substrate as a dict)."""
    substrate: Any = None
    """The Substrate the search, the baseline and the re-simulations ran on (as given, else the
    robot's)."""

    def summary(self) -> str:
        """A few lines: the optimum against the baseline."""
        names = {"height": "h_max", "liftoff_time": "t_liftoff", "positive_work": "positive_work",
                 "efficiency": "efficiency", "pareto": "h_max"}
        lines = [f"{self.objective} over {self.family}: {self.status}; {self.evaluations} evaluations, "
                 f"{self.timings.get('total', float('nan')):.2f} s"]
        if self.message:
            lines.append(self.message)
        for label, r in (("optimum", self.result), ("baseline", self.baseline_result)):
            if r is not None:
                lines.append(f"{label}: h_max {r.h_max * 1e3:.3f} mm, t_liftoff {r.t_liftoff * 1e3:.2f} ms, "
                             f"positive work {r.positive_work:.4f} J, peak force {r.peak_force:.3f} N")
        if math.isfinite(self.ratio):
            lines.append(f"ratio of {names[self.objective]}: {self.ratio:.4f}")
        return "\n".join(lines)


def _searched_substrate(robot: Any, substrate: Any) -> Any:
    """The substrate as optimize was given it, else the robot's (rigid ground for None)."""
    if substrate is not None:
        return substrate
    return robot.substrate if robot is not None else _core.Substrate.rigid()


def _objective_of(objective: str, r: Any) -> float:
    return {"height": r.h_max, "pareto": r.h_max, "liftoff_time": r.t_liftoff, "positive_work": r.positive_work,
            "efficiency": r.efficiency}[objective]


def _verify(family: _Family, p: np.ndarray, offset: float, limits: ActuatorLimits, robot: Any,
            target: Optional[float], at_rest: bool) -> Optional[tuple]:
    """(waveform, CVODE Result) when the candidate passes every check, else None."""
    wave = family.waveform(p, offset)
    if at_rest and wave.n_impulses:
        return None
    kwargs = {} if robot is None else {"robot": robot}
    result = _core.simulate(waveform=wave, method="cvode", rtol=CHECK_RTOL, trajectory=True, **kwargs)
    if result.status != "ok" or not math.isfinite(result.h_max):
        return None
    if target is not None and result.h_max < target * (1 - TARGET_RTOL):
        return None
    if not check_limits(wave, limits, robot=robot).ok:
        return None
    return wave, result


def _pick(problem: _Problem, limits: ActuatorLimits, robot: Any, at_rest: bool, tries: int = 25) -> Optional[tuple]:
    """The best feasible evaluation that passes the re-simulation and check_limits."""
    frame, p = problem.history()
    if frame.empty:
        return None
    feasible = np.flatnonzero(frame["feasible"].to_numpy())
    order = feasible[np.argsort(frame["fitness"].to_numpy()[feasible], kind="stable")]
    tried = 0
    for i in order:
        checked = _verify(problem.family, p[i], float(frame["offset"].iloc[i]), limits, robot, problem.target, at_rest)
        if checked is not None:
            return checked + (int(frame.index[i]),)
        tried += 1
        if tried >= tries:
            break
    return None


def _front(problem: _Problem, limits: ActuatorLimits, robot: Any) -> pd.DataFrame:
    """The non-dominated feasible jumps of the history, re-simulated with CVODE (rtol 1e-11) and
    checked against the limits themselves (not the search's tightened ones), at most 100."""
    frame, p = problem.history()
    keep = frame["feasible"].to_numpy() & (frame["h_max"].to_numpy() > 0)
    rows = np.flatnonzero(keep)
    if len(rows) == 0:
        return frame.iloc[:0]
    rows = rows[nondominated(frame["h_max"].to_numpy()[rows], frame["positive_work"].to_numpy()[rows])]
    if len(rows) > 100:
        rows = rows[np.unique(np.linspace(0, len(rows) - 1, 100).round().astype(int))]
    waves = [problem.family.waveform(p[i], float(frame["offset"].iloc[i])) for i in rows]
    cols = _core._batch(waves, robots=None if robot is None else [robot], method="cvode", rtol=CHECK_RTOL)
    good = np.asarray(cols["status"]) == 0
    for name, column in (("max_force", "peak_force"), ("max_power", "peak_motor_power")):
        limit = getattr(limits, name)
        if limit is not None:
            good &= np.asarray(cols[column]) <= limit
    s = limits.stroke
    if s is not None:
        good &= (frame["stroke_min"].to_numpy()[rows] >= s[0]) & (frame["stroke_max"].to_numpy()[rows] <= s[1])
    out = frame.iloc[rows].copy()
    for name in ("h_max", "t_liftoff", "positive_work", "efficiency", "peak_force", "peak_motor_power"):
        out[name] = np.asarray(cols[name])
    out["waveform"] = [w.to_dict() for w in waves]
    out = out[good]
    return out.iloc[nondominated(out["h_max"].to_numpy(), out["positive_work"].to_numpy())]


# --- the entry point -----------------------------------------------------------------------------


def _int(name: str, value: Any, lo: int, hi: Optional[int] = None) -> int:
    try:
        n = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} = {value!r}: must be an integer") from None
    if n < lo or (hi is not None and n > hi):
        raise ValueError(f"{name} = {n}: must be {'>= ' + str(lo) if hi is None else f'in [{lo}, {hi}]'}")
    return n


def _family(family: str, bounds: dict, limits: ActuatorLimits, terms: int, knots: int, at_rest: bool) -> _Family:
    s = limits.stroke
    width = (s[1] - s[0]) if s is not None else 2 * PAPER_AMPLITUDE
    if family == "sine":
        if s is not None and not s[0] < 0 < s[1]:
            raise ValueError(f"limits: stroke = {s!r}: a sine swings about 0, so the stroke must contain 0")
        amplitude = min(-s[0], s[1]) if s is not None else PAPER_AMPLITUDE
        made: _Family = _Sine(bounds, amplitude, at_rest)
    elif family == "harmonics":
        made = _Harmonics(bounds, width / 2, terms, at_rest)
    else:
        made = _Spline(bounds, width, knots, at_rest)
    unknown = sorted(set(bounds) - set(made.keys))
    if unknown:
        raise ValueError(f"bounds: unknown key {unknown[0]!r} for the {family} family"
                         f"{' with start_at_rest' if at_rest else ''} (known: {', '.join(made.keys)})")
    for key in ("frequency", "duration", "cycles"):
        if key in bounds and bounds[key][0] <= 0:
            raise ValueError(f"bounds[{key!r}] = {bounds[key]!r}: must be positive")
    if made.dimension == 0:
        raise ValueError(f"bounds: every parameter of the {family} family is fixed; nothing to search")
    return made


_BASELINES: dict = {}  # the best-sine searches that ran, by their arguments (results do not depend on threads)


def _robot_key(robot: Any) -> tuple:
    r = robot or _core.Robot()
    return tuple(float(getattr(r, name)) for name in ("m_a", "m_p", "k", "c", "g", "e")) + (r.substrate,)


def _on_substrate(robot: Any, substrate: Any, method: str) -> Any:
    """`robot` (None: the paper's) on `substrate`, or `robot` itself without one. TypeError for a
    substrate that is not a Substrate; ValueError for the exact method on a compliant or granular one."""
    if substrate is not None:
        if not isinstance(substrate, _core.Substrate):
            raise TypeError(f"substrate: expected liftoff.Substrate or None, got {type(substrate).__name__}")
        robot = (robot or _core.Robot()).with_substrate(substrate)
    if method == "exact" and robot is not None and robot.substrate.kind != "rigid":
        raise ValueError(f"method = 'exact': the {robot.substrate.kind} substrate has no closed forms; use 'auto' "
                         "(CVODE on a substrate) or 'cvode'")
    return robot


def optimize(objective: str = "height", family: str = "harmonics", limits: Optional[ActuatorLimits] = None,
             robot: Any = None, bounds: Optional[dict] = None, terms: int = 4, knots: int = 8,
             start_at_rest: bool = True, target: Optional[float] = None, seed: int = 0, budget: int = 20000,
             threads: Optional[int] = None, method: str = "auto", progress: bool = True,
             client: Any = None, substrate: Any = None) -> OptimizeResult:
    """Finds the waveform of a family that is best for an objective under an actuator's limits.

    Args:
        objective: 'height' (maximise h_max), 'liftoff_time' (minimise t_liftoff of the highest
            flight subject to h_max >= target), 'positive_work' (minimise the motor's positive
            work subject to h_max >= target), 'efficiency' (maximise m g h_max / positive work,
            subject to the target if one is given) or 'pareto' (the front of h_max against
            positive work, NSGA-II).
        family: 'sine', 'harmonics' (`terms` harmonics of a base frequency) or 'spline' (a cubic
            spline through `knots` samples over a duration).
        limits: an ActuatorLimits (None: no limits; the amplitudes then default to the paper's 4 mm).
        robot: a Robot (None: the paper's).
        bounds: per-parameter (lo, hi) bounds overriding the defaults; lo == hi fixes one. Keys:
            sine 'frequency', 'amplitude', 'cycles' (and 'phase' without start_at_rest);
            harmonics 'frequency' (the base), 'amplitude' (each term's), 'cycles' (and 'phase');
            spline 'duration', 'knot' (each knot's value relative to the first).
        terms: K of the harmonics (1 to 32).
        knots: the spline's samples, both ends included (3 to 64).
        start_at_rest: parametrise the family so that x_a' is continuous and zero at the start
            and the stop (no impulse). Force and power limits need it.
        target: the height the target objectives must reach [m]; default for liftoff_time and
            positive_work: the baseline's height (the best sine's under the same limits).
        seed: the search's seed; the same seed gives the same result on any number of threads.
        budget: evaluations of the search (the baseline's sine search takes at most 5000 more).
        threads: worker threads of the batches (None: every hardware thread).
        method: the batches' method, 'auto', 'cvode' or 'exact'.
        progress: a tqdm bar in a terminal.
        client: a dask.distributed.Client (or "auto") that evaluates each population as tasks on
            its cluster, with the same results; None runs it on the local thread pool.
        substrate: a Substrate the robot stands on for the search, the baseline and the
            re-simulations (None: the robot's own, rigid ground by default). On a compliant or
            granular one 'auto' runs CVODE everywhere and 'exact' is refused.

    Returns:
        An OptimizeResult. A target that no candidate reaches is reported in its status, not raised.

    Raises:
        ValueError: naming the argument: an unknown objective or family, bounds with lo > hi, a
            budget below the population size, limits that no sine within the bounds can meet.
        TypeError: a wrong type.
    """
    total_start = time.perf_counter()
    if objective not in OBJECTIVES:
        raise ValueError(f"objective = {objective!r}: must be one of {', '.join(OBJECTIVES)}")
    if family not in FAMILIES:
        raise ValueError(f"family = {family!r}: must be one of {', '.join(FAMILIES)}")
    if method not in METHODS:
        raise ValueError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    if limits is None:
        limits = ActuatorLimits()
    if not isinstance(limits, ActuatorLimits):
        raise TypeError(f"limits: expected liftoff.ActuatorLimits or None, got {type(limits).__name__}")
    if robot is not None and not isinstance(robot, _core.Robot):
        raise TypeError(f"robot: expected liftoff.Robot or None, got {type(robot).__name__}")
    robot = _on_substrate(robot, substrate, method)
    if not isinstance(start_at_rest, (bool, np.bool_)):
        raise TypeError(f"start_at_rest = {start_at_rest!r}: must be True or False")
    terms = _int("terms", terms, 1, 32)
    knots = _int("knots", knots, 3, 64)
    seed = _int("seed", seed, 0)
    budget = _int("budget", budget, 1)
    threads = _threads(threads)
    if client is not None:
        from .distributed import resolve_client

        client = resolve_client(client, threads)  # its workers checked before any search
    if bounds is None:
        bounds = {}
    if not isinstance(bounds, dict):
        raise TypeError(f"bounds = {bounds!r}: expected a dict of (lo, hi) pairs")
    bounds = {str(k): _pair(str(k), v) for k, v in bounds.items()}
    if target is not None:
        if isinstance(target, (str, bytes)) or not hasattr(target, "__float__"):
            raise TypeError(f"target = {target!r}: expected a height in m or None")
        target = float(target)
        if not (math.isfinite(target) and target > 0):
            raise ValueError(f"target = {target!r}: must be a positive height in m")
        if objective in ("height", "pareto"):
            raise ValueError(f"target: only for liftoff_time, positive_work and efficiency, not {objective!r}")
    if limits.needs_simulation and not start_at_rest:
        raise ValueError("start_at_rest = False: force and power limits need start_at_rest (an impulse has "
                         "unbounded force)")
    if limits.max_force is not None:
        static = (robot or _core.Robot()).m_a * (robot or _core.Robot()).g
        if limits.max_force < static:
            raise ValueError(f"limits: max_force = {limits.max_force:g} N is below m_a g = {static:.4g} N, the "
                             f"force that holds the actuator at rest: no waveform, the baseline included, meets it")
    space = _family(family, bounds, limits, terms, knots, start_at_rest)
    sine_space = space if family == "sine" else _family("sine", {}, limits, terms, knots, start_at_rest)
    pop = NSGA_POPULATION if objective == "pareto" else _population(space.dimension)
    if budget < pop:
        raise ValueError(f"budget = {budget}: below the population size {pop} of "
                         f"{'NSGA-II' if objective == 'pareto' else 'CMA-ES'} for this family")
    common = dict(robot=robot, method=method, threads=threads, client=client)
    strict = dict(margin=2 * MARGIN, target_rtol=0.0) if family != "sine" else {}

    # The baseline: the best sine under the same limits, by the same search.
    t = time.perf_counter()
    base_budget = min(budget, BASELINE_BUDGET) if family != "sine" else budget
    key = (json.dumps(limits.to_dict()), json.dumps(bounds if family == "sine" else {}), _robot_key(robot),
           bool(start_at_rest), base_budget, seed, method, family == "sine")
    if key in _BASELINES:  # the same search ran before (the main job asks four times): its outcome
        best_sine, picked, base_runs = _BASELINES[key]
    else:
        bar = _Bar(progress, base_budget, "best sine")
        try:
            best_sine = _Problem(sine_space, "height", limits, None, bar=bar, budget=base_budget, **strict, **common)
            base_runs = _cma_search(best_sine, seed, None)
        finally:
            bar.close()
        picked = _pick(best_sine, limits, robot, start_at_rest)
        while len(_BASELINES) >= 8:
            _BASELINES.pop(next(iter(_BASELINES)))
        _BASELINES[key] = (best_sine, picked, base_runs)
    if picked is None:
        raise ValueError(f"limits: no sine within the bounds meets {limits.to_dict()} (the baseline cannot be formed)")
    base_wave, base_result, _ = picked
    base_problem = best_sine
    if target is None and objective in ("liftoff_time", "positive_work"):
        target = base_result.h_max * (1 - TARGET_SLACK)  # the best sine's height, to the solvers' accuracy
    if objective not in ("height", "pareto"):
        bar = _Bar(progress, base_budget, f"sine {objective}")
        try:
            base_problem = _Problem(sine_space, objective, limits, target, bar=bar, budget=base_budget, **strict,
                                    **common)
            base_runs = _cma_search(base_problem, seed, sine_space.unit(sine_space.embed(base_wave)))
        finally:
            bar.close()
        picked = _pick(base_problem, limits, robot, start_at_rest)
        base_wave, base_result = (picked[0], picked[1]) if picked is not None else (None, None)
    baseline_time = time.perf_counter() - t

    # The search itself.
    if family == "sine" and objective != "pareto":
        problem, runs = base_problem, base_runs
        search_time = 0.0
    else:
        embedded = space.embed(base_wave) if base_wave is not None else None
        start = space.unit(embedded) if embedded is not None else None
        bar = _Bar(progress, budget, f"{objective} ({family})")
        t = time.perf_counter()
        try:
            problem = _Problem(space, objective, limits, target, bar=bar, budget=budget, **common)
            runs = (_nsga_search if objective == "pareto" else _cma_search)(problem, seed, start)
        finally:
            bar.close()
        search_time = time.perf_counter() - t
    t = time.perf_counter()
    front = _front(problem, limits, robot) if objective == "pareto" else None
    picked = _pick(problem, limits, robot, start_at_rest)
    verify_time = time.perf_counter() - t
    history, _ = problem.history()
    if family == "sine" and objective != "pareto":
        baseline_history = history
    else:
        baseline_history, _ = base_problem.history()

    status, message = "ok", ""
    if picked is None:
        wave = result = None
        value = math.nan
        if target is not None:
            highest = float(history["h_max"].max()) if len(history) else 0.0
            status = "target_not_reached"
            message = (f"no candidate reached h_max >= target = {target * 1e3:.4g} mm within the limits; the highest "
                       f"candidate jumped {highest * 1e3:.4g} mm")
        else:
            status = "infeasible"
            message = "no candidate met the limits"
    else:
        wave, result, _ = picked
        value = _objective_of(objective, result)
    base_value = _objective_of(objective, base_result) if base_result is not None else math.nan
    if base_result is None and status == "ok":
        message = f"no sine reached h_max >= target = {target * 1e3:.4g} mm within the limits: no baseline"
    ratio = value / base_value if base_value and math.isfinite(base_value) and math.isfinite(value) else math.nan
    evaluations = problem.evaluations
    total = time.perf_counter() - total_start
    timings = {"candidates": problem.time["candidates"], "simulation": problem.time["simulation"],
               "search": max(0.0, search_time - problem.time["candidates"] - problem.time["simulation"]),
               "verification": verify_time, "baseline": baseline_time, "total": total}
    searched = _searched_substrate(robot, substrate)
    settings = dict(seed=seed, budget=budget, terms=terms, knots=knots, start_at_rest=bool(start_at_rest),
                    method=method, threads=threads, bounds={k: list(v) for k, v in bounds.items()},
                    parameters=list(space.names), substrate=searched.to_dict())
    return OptimizeResult(objective=objective, family=family, limits=limits, target=target, waveform=wave,
                          result=result, value=value, baseline=base_wave, baseline_result=base_result,
                          baseline_value=base_value, ratio=ratio, history=history, front=front,
                          evaluations=evaluations, baseline_history=baseline_history, status=status,
                          message=message, runs=runs, timings=timings, settings=settings,
                          substrate=searched)
