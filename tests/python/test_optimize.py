"""liftoff.optimize: the optimum against independent answers, its limits, determinism, the front, bad input."""

import json
import math

import numpy as np
import pandas as pd
import pytest

import liftoff
from liftoff import ActuatorLimits, Waveform, optimize
from liftoff.optimize import nondominated

pytest.importorskip("cma")
pytest.importorskip("pymoo")

STROKE = ActuatorLimits(stroke=(-4e-3, 4e-3))
PAPER_FORCE = ActuatorLimits(stroke=(-4e-3, 4e-3), max_force=19.86)


def test_sine_under_a_stroke_finds_the_scans_maximum_to_1e_6_in_f():
    """A problem whose optimum is known: the best sine under a stroke limit alone is the single jump
    at phi = 3 pi/2 with the whole stroke; its f must be a fine scan's maximum, refined by Brent."""
    from scipy.optimize import minimize_scalar

    opt = optimize("height", "sine", limits=STROKE, budget=3000, progress=False)
    d = opt.waveform.to_dict()
    assert d["phase"] == pytest.approx(1.5 * math.pi) and d["cycles"] == 1.0
    assert 4e-3 * (1 - 2e-6) <= d["amplitude"] <= 4e-3  # the whole stroke, less the search's 1 ppm margin
    a, phase = d["amplitude"], d["phase"]
    grid = np.linspace(2.0, 30.0, 2801)  # 0.01 Hz apart, both start-at-rest phases
    scan = liftoff.sweep(grid, [0.5 * math.pi, 1.5 * math.pi], amplitude=a, method="exact", progress=False)
    i = int(scan["h_max"].to_numpy().argmax())
    f_grid = float(scan["frequency"].iloc[i])
    assert scan["phase"].iloc[i] == pytest.approx(phase)
    h = lambda f: -liftoff.simulate(f, phase, amplitude=a, method="exact").h_max  # noqa: E731
    ref = minimize_scalar(h, bracket=(f_grid - 0.01, f_grid, f_grid + 0.01), tol=1e-12)
    assert abs(d["frequency"] - ref.x) < 1e-6
    assert opt.result.h_max >= scan["h_max"].max() - 1e-12  # at least the scan's best (CVODE at 1e-11)
    assert opt.result.h_max == pytest.approx(-ref.fun, rel=1e-9)
    assert opt.baseline == opt.waveform and opt.ratio == pytest.approx(1.0)
    # The budget is spent to within one population (the last one that fits), every evaluation recorded.
    assert 3000 - 24 < opt.evaluations <= 3000 and len(opt.history) == opt.evaluations


def _independent_limits(wave, result_robot, limits):
    """The waveform's x_a, x_a', x_a'' on a fine grid and the CVODE trajectory's F_m against the limits."""
    T = wave.duration
    t = np.linspace(0.0, T, 200_001)
    x, v, acc = wave.position(t), wave.velocity(t), wave.acceleration(t)
    lo, hi = limits.stroke
    assert x.min() >= lo and x.max() <= hi
    if limits.max_speed is not None:
        assert np.abs(v).max() <= limits.max_speed
    if limits.max_acceleration is not None:
        assert np.abs(acc).max() <= limits.max_acceleration
    r = liftoff.simulate(waveform=wave, method="cvode", rtol=1e-11, trajectory=True, sample_interval=T / 20000)
    traj = r.trajectory.to_pandas()
    running = traj[traj["t"] <= T]
    assert np.abs(running["f_motor"]).max() <= limits.max_force
    return r


@pytest.mark.parametrize("family", ["harmonics", "spline"])
def test_the_optimum_meets_every_limit_and_starts_and_stops_at_rest(family):
    limits = ActuatorLimits(stroke=(-4e-3, 4e-3), max_speed=0.6, max_acceleration=60.0, max_force=19.86)
    opt = optimize("height", family, limits=limits, terms=4, knots=6, budget=300, progress=False)
    w = opt.waveform
    assert w.n_impulses == 0 and opt.result.n_impulses == 0
    assert w.velocity(0.0) == pytest.approx(0.0, abs=1e-12)
    assert w.velocity(w.duration * (1 - 1e-12)) == pytest.approx(0.0, abs=1e-9)
    assert liftoff.check_limits(w, limits, robot=liftoff.Robot()).ok
    r = _independent_limits(w, None, limits)
    assert r.h_max == pytest.approx(opt.result.h_max, rel=1e-7)  # another sampling, CVODE at 1e-11 again
    if family == "harmonics":  # the best sine is a cosine series' term: a candidate, so no higher than the optimum
        assert opt.ratio >= 1 - 1e-6
    assert opt.result.h_max > 0.03
    h = opt.history
    assert h["feasible"].any() and not h.loc[h["feasible"], "violation"].any()
    assert opt.result.h_max == pytest.approx(-h.loc[h["feasible"], "fitness"].min(), rel=1e-6)


def test_every_start_at_rest_family_has_no_impulse():
    for family in ("sine", "harmonics", "spline"):
        opt = optimize("height", family, limits=STROKE, terms=3, knots=5, budget=120, progress=False)
        assert opt.waveform.n_impulses == 0, family
        assert opt.result.n_impulses == 0, family


def test_the_same_seed_gives_the_same_history_on_one_and_two_threads():
    runs = [optimize("height", "harmonics", limits=PAPER_FORCE, terms=3, budget=150, seed=3, threads=n,
                     progress=False) for n in (1, 2)]
    pd.testing.assert_frame_equal(runs[0].history, runs[1].history)
    assert runs[0].waveform == runs[1].waveform
    other = optimize("height", "harmonics", limits=PAPER_FORCE, terms=3, budget=150, seed=4, progress=False)
    assert not other.history["fitness"].equals(runs[0].history["fitness"])


def test_liftoff_time_at_the_best_sines_height():
    opt = optimize("liftoff_time", "harmonics", limits=PAPER_FORCE, terms=4, budget=200, progress=False)
    # The default target is the height of the best sine (the height search over the sine family), which
    # the baseline, the sine that lifts off soonest at that height, reaches too.
    assert opt.baseline_result.h_max >= opt.target * (1 - 1e-7)
    assert opt.target == pytest.approx(0.0375, rel=2e-3)
    assert opt.result.h_max >= opt.target * (1 - 1e-7)
    assert opt.result.t_liftoff <= opt.baseline_result.t_liftoff * (1 + 1e-6)
    assert opt.ratio == pytest.approx(opt.result.t_liftoff / opt.baseline_result.t_liftoff)


def test_nondominated_on_a_hand_made_set():
    h = [1.0, 2.0, 2.0, 3.0, 0.5, 3.0]
    w = [1.0, 1.5, 1.0, 4.0, 0.2, 5.0]
    # (2, 1.0) dominates (2, 1.5) and (1, 1.0); (3, 4) dominates (3, 5).
    assert list(nondominated(h, w)) == [3, 2, 4]


def test_pareto_front_is_feasible_and_non_dominated():
    opt = optimize("pareto", "harmonics", limits=PAPER_FORCE, terms=3, budget=200, progress=False)
    front = opt.front
    assert len(front) >= 2
    h, w = front["h_max"].to_numpy(), front["positive_work"].to_numpy()
    for i in range(len(front)):
        dominated = (h >= h[i]) & (w <= w[i]) & ((h > h[i]) | (w < w[i]))
        assert not dominated.any()
    assert (np.diff(h) < 0).all()
    assert front["feasible"].all() and (front["peak_force"] <= 19.86).all()
    for spec in front["waveform"].iloc[[0, -1]]:
        wave = Waveform(spec)
        assert wave.n_impulses == 0
        assert liftoff.check_limits(wave, PAPER_FORCE, robot=liftoff.Robot()).ok
    assert opt.result.h_max == pytest.approx(h[0], rel=1e-6)
    assert opt.evaluations <= 200


def test_a_target_no_candidate_reaches_is_reported_not_raised():
    opt = optimize("positive_work", "sine", limits=ActuatorLimits(stroke=(-1e-3, 1e-3)), target=1.0, budget=100,
                   progress=False)
    assert opt.status == "target_not_reached" and opt.waveform is None and opt.result is None
    assert "target" in opt.message and math.isnan(opt.ratio)


@pytest.mark.parametrize("kwargs, error, name", [
    (dict(objective="speed"), ValueError, "objective"),
    (dict(family="fourier"), ValueError, "family"),
    (dict(bounds={"frequency": (20.0, 5.0)}), ValueError, "bounds['frequency']"),
    (dict(bounds={"knot": (0.0, 1.0)}), ValueError, "bounds"),
    (dict(budget=5), ValueError, "budget"),
    (dict(objective="pareto", budget=30), ValueError, "budget"),
    (dict(limits=ActuatorLimits(max_force=1.0)), ValueError, "limits"),
    (dict(limits=ActuatorLimits(stroke=(1e-3, 4e-3))), ValueError, "limits"),
    (dict(limits=PAPER_FORCE, start_at_rest=False), ValueError, "start_at_rest"),
    (dict(target=0.04), ValueError, "target"),
    (dict(objective="liftoff_time", target=-1.0), ValueError, "target"),
    (dict(terms=0), ValueError, "terms"),
    (dict(terms=2.5), TypeError, "terms"),
    (dict(limits={"stroke": (-1, 1)}), TypeError, "limits"),
    (dict(seed="x"), TypeError, "seed"),
    (dict(method="rk4"), ValueError, "method"),
])
def test_bad_arguments_name_the_argument(kwargs, error, name):
    with pytest.raises(error, match=name.replace("[", r"\[").replace("]", r"\]")):
        optimize(progress=False, **kwargs)


def test_cli_writes_the_optimum_that_simulate_reads(tmp_path, capsys):
    from liftoff.cli import main

    out = tmp_path / "opt"
    assert main(["optimize", "--objective", "height", "--family", "harmonics:3", "--stroke", "-4e-3:4e-3",
                 "--max-force", "19.86", "--budget", "120", "--seed", "0", "--quiet", "--out", str(out)]) == 0
    for name in ("optimum.json", "baseline.json", "report.md", "optimum.png", "history.csv"):
        assert (out / name).is_file(), name
    report = (out / "report.md").read_text()
    assert "best sine" in report and "19.86" in report and "Time [s]" in report
    capsys.readouterr()
    assert main(["simulate", "--waveform", str(out / "optimum.json"), "--method", "cvode"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["waveform"] == json.loads((out / "optimum.json").read_text())
    assert record["h_max"] > 0.03 and record["peak_force"] <= 19.86 + 1e-6


def test_cli_pareto_draws_the_front(tmp_path):
    from liftoff.cli import main

    out = tmp_path / "front"
    assert main(["optimize", "--objective", "pareto", "--family", "sine", "--stroke", "-4e-3:4e-3", "--budget", "80",
                 "--quiet", "--out", str(out)]) == 0
    assert (out / "pareto.png").is_file() and (out / "front.csv").is_file()


@pytest.mark.parametrize("argv, name", [
    (["--family", "fourier"], "--family"),
    (["--family", "harmonics:x"], "--family"),
    (["--stroke", "4e-3"], "--stroke"),
    (["--stroke", "4e-3:-4e-3"], "stroke"),
    (["--budget", "3"], "budget"),
    (["--bound", "frequency=9:3"], "bounds['frequency']"),
])
def test_cli_bad_arguments_give_one_line(tmp_path, capsys, argv, name):
    from liftoff.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["optimize", "--quiet", "--out", str(tmp_path / "x")] + argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert name in err[-1] and err[-1].startswith("liftoff optimize: error:")


def test_paper_quick_goes_beyond_the_sine(tmp_path):
    from liftoff.cli import main

    out = tmp_path / "paper"
    assert main(["paper", "--quick", "--quiet", "--out", str(out)]) == 0
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "## Beyond the sine" in report
    for name in ("beyond_height.png", "beyond_front.png", "beyond_height.json"):
        assert (out / name).stat().st_size > 0, name
    scan = pd.read_parquet(out / "scan.parquet")
    single = scan[np.isclose(scan["phase"], 1.5 * math.pi)]
    force = float(single.loc[single["h_max"].idxmax(), "peak_force"])
    assert f"peak motor force {force:.4f} N" in report  # the limit is the one measured in this run
    wave = Waveform.load(out / "beyond_height.json")
    limits = ActuatorLimits(stroke=(-4e-3, 4e-3), max_force=force)
    assert wave.n_impulses == 0 and liftoff.check_limits(wave, limits, robot=liftoff.Robot()).ok
