"""The motor's quantities and the actuator limits from Python: the fields and columns, the closed
forms they reduce to, the checks and their refusals, and the waveform plot."""

import math

import numpy as np
import pytest

import liftoff

ROBOT = liftoff.Robot()
F0 = ROBOT.f0
MU = ROBOT.m_a * ROBOT.m_p / ROBOT.m


def test_result_has_the_motor_and_its_trajectory_columns():
    r = liftoff.simulate(1.54 * F0, 1.5 * math.pi, trajectory=True, sample_interval=2e-5)
    assert r.n_impulses == 0  # phi = 3 pi / 2 starts and stops at rest
    assert r.peak_force > 0 and r.peak_motor_power > 0 and r.positive_work >= r.motor_work > 0
    assert r.efficiency == pytest.approx(ROBOT.m * ROBOT.g * r.h_max / r.positive_work, rel=1e-14)
    tr = r.trajectory.to_pandas()
    running = tr[(tr.t > 0) & (tr.t < 1 / (1.54 * F0))]
    np.testing.assert_allclose(running.p_motor, running.f_motor * running.xa_dot, rtol=1e-12, atol=1e-12)
    assert np.abs(running.f_motor).max() <= r.peak_force * (1 + 1e-12)
    assert np.abs(running.f_motor).max() >= r.peak_force * (1 - 1e-4)
    d = r.to_dict()
    for key in ("peak_force", "peak_motor_power", "motor_work", "positive_work", "efficiency", "n_impulses"):
        assert d[key] == getattr(r, key)


def test_a_drive_in_the_air_gives_the_closed_forms():
    # Far above the ground the robot is in the air throughout: F_m = mu x_a''.
    a, f = 0.004, 12.0
    w = 2 * math.pi * f
    r = liftoff.simulate(waveform=liftoff.Waveform.sine(a, f, phase=0.0), method="exact")
    lifted = liftoff.simulate(f, 0.0, amplitude=a, method="exact")
    assert lifted.n_impulses == r.n_impulses == 2
    assert r.peak_force >= MU * a * w * w * (1 - 1e-12)  # on the ground the spring adds to it


def test_sweep_columns_and_method_auto_default():
    df = liftoff.sweep([8.0, 12.0], [0.0, math.pi / 2], progress=False)
    for column in ("peak_force", "peak_motor_power", "motor_work", "positive_work", "efficiency", "n_impulses"):
        assert column in df.columns
    one = liftoff.simulate(12.0, math.pi / 2)
    assert one.method == "exact"  # auto picks the closed forms for the sine
    row = df[(df.frequency == 12.0) & (df.phase == math.pi / 2)].iloc[0]
    assert row.positive_work == one.positive_work and row.peak_force == one.peak_force
    assert df.n_impulses.dtype == np.int32
    cv = liftoff.sweep([12.0], [math.pi / 2], method="cvode", rtol=1e-11, atol=1e-14, progress=False).iloc[0]
    assert cv.positive_work == pytest.approx(one.positive_work, rel=1e-8)


def test_check_limits_reports_peaks_and_first_times():
    w = liftoff.Waveform.sine(0.004, 10.0, phase=math.pi / 2, cycles=1.25)
    a, om = 0.004, 2 * math.pi * 10.0
    report = liftoff.check_limits(w, liftoff.ActuatorLimits(stroke=(-0.003, 0.005), max_speed=0.5 * a * om))
    assert not report.ok
    assert report.broken == ["stroke_min", "speed"]
    assert report["stroke_min"]["peak"] == pytest.approx(-a, rel=1e-14)
    assert report["speed"]["t_first"] == pytest.approx(math.asin(0.5) / om, rel=1e-12)
    assert "force" not in report.checks.index  # no force limit, no robot: the waveform alone
    forced = liftoff.check_limits(w, liftoff.ActuatorLimits(max_force=1e3))
    # x_a'(0+) = 0, but x_a'(T-) = -A w: the stop's impulse breaks any force limit at T.
    assert math.isinf(forced["force"]["peak"]) and forced["force"]["t_first"] == w.duration
    smooth = liftoff.Waveform.sine(0.004, 1.54 * F0, phase=1.5 * math.pi)
    r = liftoff.simulate(waveform=smooth)
    ok = liftoff.check_limits(smooth, liftoff.ActuatorLimits(max_force=1.01 * r.peak_force), robot=ROBOT)
    assert ok.ok and ok["force"]["peak"] == pytest.approx(r.peak_force, rel=1e-14)


@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        (dict(stroke=(0.004, -0.004)), ValueError, "stroke.min = 0.004"),
        (dict(max_force=-1.0), ValueError, "max_force = -1"),
        (dict(max_speed=float("nan")), ValueError, "max_speed = nan"),
        (dict(max_power="big"), TypeError, "max_power = 'big'"),
        (dict(stroke=0.004), TypeError, "stroke = 0.004"),
    ],
)
def test_bad_limits_are_refused_by_name(kwargs, error, words):
    with pytest.raises(error, match=words.replace("(", r"\(").replace(".", r"\.")):
        liftoff.ActuatorLimits(**kwargs)


def test_check_limits_refuses_wrong_types():
    with pytest.raises(TypeError, match="limits"):
        liftoff.check_limits(liftoff.Waveform.sine(0.004, 10.0), {"max_force": 1.0})
    with pytest.raises(TypeError, match="waveform"):
        liftoff.check_limits("sine", liftoff.ActuatorLimits())


def test_plots_waveform_draws_three_panels():
    import matplotlib

    matplotlib.use("Agg")
    w = liftoff.Waveform.harmonics(12.0, [0.003, 0.001], [0.0, 1.0])
    axes = liftoff.plots.waveform(w)
    assert len(axes) == 3
    y = axes[1].lines[0].get_ydata()
    r = liftoff.simulate(waveform=w, method="cvode")
    assert np.max(np.abs(y)) <= r.peak_force * (1 + 1e-9)
    assert np.max(np.abs(y)) >= r.peak_force * 0.99
    with pytest.raises(ValueError, match="trajectory"):
        liftoff.plots.waveform(liftoff.simulate(12.0, 0.0))
