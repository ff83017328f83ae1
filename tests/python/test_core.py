"""liftoff.simulate, Robot and the result classes from Python."""

import math
import threading

import numpy as np
import pandas as pd
import pytest

import liftoff

F0 = liftoff.natural_frequency()


def test_natural_frequency_of_the_paper_robot():
    m = 1.003 + 0.175
    assert F0 == pytest.approx(math.sqrt(5800.0 / m) / (2 * math.pi), rel=1e-15)
    assert liftoff.natural_frequency(liftoff.Robot(k=4 * 5800.0)) == pytest.approx(2 * F0, rel=1e-15)


def test_stutter_jump_results_have_model_names():
    r = liftoff.simulate(0.72 * F0, math.pi / 2)
    assert r.status == "ok"
    assert r.mode == "stutter"
    assert r.n_flights == 2 == len(r.flights)
    assert 7 * 0.004 < r.h_max < 10 * 0.004
    assert r.t_liftoff == r.flights[1].t_liftoff
    assert r.t_first_liftoff == r.flights[0].t_liftoff
    assert r.v_takeoff == r.flights[1].v_takeoff
    flight = r.flights[1]
    assert r.flight_time == pytest.approx(flight.t_touchdown - flight.t_liftoff, rel=1e-15)
    assert r.h_tof == pytest.approx(2.70756 * r.flight_time**2 / 8, rel=1e-12)
    assert r.peak_power > 0 and math.isfinite(r.work)
    assert r.trajectory is None
    assert [e.kind for e in r.events][:2] == ["start", "liftoff"]


def test_single_jump_above_f0():
    r = liftoff.simulate(1.54 * F0, 1.5 * math.pi)
    assert r.mode == "single" and r.n_flights == 1


def test_trajectory_arrays_and_dataframe():
    r = liftoff.simulate(0.72 * F0, math.pi / 2, trajectory=True, sample_interval=1e-3)
    tr = r.trajectory
    assert isinstance(tr.t, np.ndarray) and tr.t.dtype == np.float64
    assert len(tr) == len(tr.t) == len(tr.on_ground)
    assert not tr.t.flags.writeable
    np.testing.assert_allclose(tr.xA_dot, tr.v + tr.xa_dot, rtol=0, atol=1e-15)
    df = tr.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == ["t", "x", "v", "x_a", "xa_dot", "xA_dot", "p_def", "p_def_lab", "p_ext", "f_motor", "p_motor", "on_ground"]
    # P_def in the centre-of-mass frame is the actuator's alone: mu x_a' x_a'' while it runs.
    w = 2 * math.pi * 0.72 * F0
    running = df.t.to_numpy() < 2 * math.pi / w
    xa_ddot = -0.004 * w**2 * np.sin(w * df.t.to_numpy() + math.pi / 2)
    mu = 1.003 * 0.175 / 1.178
    np.testing.assert_allclose(df.p_def[running], (mu * df.xa_dot * xa_ddot)[running], rtol=1e-12, atol=1e-15)
    # Airborne rows have x >= 0 (to the event tolerance); ground rows x <= 0.
    assert (df.loc[~df.on_ground, "x"] > -1e-12).all()
    assert (df.loc[df.on_ground, "x"] < 1e-12).all()
    # Every event time appears in the trajectory (before and after rows).
    for event in r.events:
        assert (tr.t == event.t).sum() >= 2
    # The arrays outlive the result object that owns them.
    t = liftoff.simulate(8.0, 1.0, trajectory=True).trajectory.t
    assert t[0] == 0.0 and np.all(np.diff(t) >= 0)


def test_robot_defaults_and_damping():
    robot = liftoff.Robot()
    assert (robot.m_a, robot.m_p, robot.k, robot.zeta, robot.e) == (1.003, 0.175, 5800.0, 0.01, 0.8)
    assert robot.g == pytest.approx(0.276 * 9.81)
    assert robot.c == pytest.approx(2 * 0.01 * math.sqrt(5800.0 * 1.178))
    by_c = liftoff.Robot(c=robot.c)
    assert by_c.zeta == pytest.approx(0.01, rel=1e-14)
    assert liftoff.simulate(8.0, 1.0, robot=by_c).h_max == pytest.approx(liftoff.simulate(8.0, 1.0).h_max, rel=1e-9)
    assert "zeta=0.01" in repr(robot)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(m_a=0.0), "m_a"),
        (dict(m_p=-1.0), "m_p"),
        (dict(k=float("nan")), "k"),
        (dict(zeta=-0.1), "zeta"),
        (dict(c=float("inf")), "c"),
        (dict(g=0.0), "g"),
        (dict(e=1.2), "e"),
        (dict(zeta=0.1, c=1.0), "zeta and c"),
    ],
)
def test_robot_refuses_bad_values(kwargs, name):
    with pytest.raises(ValueError, match=name):
        liftoff.Robot(**kwargs)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(frequency=0.0, phase=1.0), "frequency"),
        (dict(frequency=float("nan"), phase=1.0), "frequency"),
        (dict(frequency=8.0, phase=float("inf")), "phase"),
        (dict(frequency=8.0, phase=1.0, amplitude=-1e-3), "amplitude"),
        (dict(frequency=8.0, phase=1.0, cycles=0.0), "cycles"),
        (dict(frequency=8.0, phase=1.0, rtol=0.0), "rtol"),
        (dict(frequency=8.0, phase=1.0, atol=-1.0), "atol"),
        (dict(frequency=8.0, phase=1.0, method="rk4"), "method"),
        (dict(frequency=8.0, phase=1.0, sample_interval=0.0), "sample_interval"),
    ],
)
def test_simulate_refuses_bad_values(kwargs, name):
    with pytest.raises(ValueError, match=name) as info:
        liftoff.simulate(**kwargs)
    assert isinstance(info.value, liftoff.InvalidArgument)


@pytest.mark.parametrize(
    "kwargs",
    [dict(frequency="8", phase=1.0), dict(frequency=8.0, phase=None), dict(frequency=8.0, phase=1.0, robot=3)],
)
def test_simulate_refuses_wrong_types(kwargs):
    with pytest.raises(TypeError):
        liftoff.simulate(**kwargs)


def test_amplitude_zero_stays_on_the_ground():
    r = liftoff.simulate(8.0, 1.0, amplitude=0.0)
    assert (r.status, r.mode, r.n_flights, r.h_max) == ("ok", "none", 0, 0.0)
    assert math.isnan(r.t_liftoff)


def test_to_dict_is_complete():
    d = liftoff.simulate(0.72 * F0, math.pi / 2).to_dict()
    for name in ("h_max", "n_flights", "mode", "t_first_liftoff", "t_liftoff", "v_takeoff", "flight_time",
                 "h_tof", "peak_power", "peak_power_lab", "work", "status", "flights", "stats"):
        assert name in d
    assert d["flights"][1]["apex"] == d["h_max"]


def test_threads_give_the_serial_results():
    # simulate releases the GIL; concurrent calls must not share state.
    cases = [(4.0 + 0.5 * i, 0.3 * i) for i in range(24)]
    serial = [liftoff.simulate(f, p).h_max for f, p in cases]
    results = [None] * len(cases)

    def work(k):
        for i in range(k, len(cases), 4):
            results[i] = liftoff.simulate(*cases[i]).h_max

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == serial


@pytest.mark.parametrize("f_ratio, phase", [(0.72, math.pi / 2), (1.54, 1.5 * math.pi), (0.3, 0.0), (1.0, math.pi)])
def test_exact_and_cvode_agree(f_ratio, phase):
    a = liftoff.simulate(f_ratio * F0, phase, method="exact")
    b = liftoff.simulate(f_ratio * F0, phase, method="cvode", rtol=1e-12, atol=1e-15)
    assert (a.mode, a.n_flights, a.status) == (b.mode, b.n_flights, b.status)
    assert a.h_max == pytest.approx(b.h_max, rel=1e-8)
    assert 0 < a.stats["steps"] < 100  # closed-form evaluations for the exact method
