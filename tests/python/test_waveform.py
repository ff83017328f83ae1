"""liftoff.Waveform: constructors, the file format, values, errors; simulate and sweep driven by it."""

import json
import math
import pickle
import subprocess
import sys

import numpy as np
import pytest

import liftoff
from liftoff import Waveform

F0 = liftoff.natural_frequency()


def test_the_dict_format_has_exactly_the_documented_keys():
    assert Waveform.sine(0.004, 8.0, 1.0, 2.0).to_dict() == {
        "family": "sine", "amplitude": 0.004, "frequency": 8.0, "phase": 1.0, "cycles": 2.0}
    assert Waveform.harmonics(8.0, [0.004, 0.001], [0.0, 1.0], cycles=0.5, offset=0.001).to_dict() == {
        "family": "harmonics", "frequency": 8.0, "amplitudes": [0.004, 0.001], "phases": [0.0, 1.0], "cycles": 0.5,
        "offset": 0.001}
    p = Waveform.ppoly([0.0, 0.05, 0.1], [[1.0, -1.0], [0.0, 0.05]])
    assert p.to_dict() == {"family": "ppoly", "breakpoints": [0.0, 0.05, 0.1], "coefficients": [[1.0, -1.0], [0.0, 0.05]]}


@pytest.mark.parametrize("wave", [
    Waveform.sine(0.004, 8.0, 1.0),
    Waveform.harmonics(8.0, [0.004, 0.001], [0.0, 1.0]),
    Waveform.ppoly([0.0, 0.05, 0.1], [[1.0, -1.0], [0.0, 0.05]]),
])
def test_round_trips_through_dict_json_file_and_pickle(wave, tmp_path):
    assert Waveform.from_dict(json.loads(json.dumps(wave.to_dict()))) == wave
    wave.save(tmp_path / "w.json")
    assert Waveform.load(tmp_path / "w.json") == wave
    again = pickle.loads(pickle.dumps(wave))
    assert type(again) is Waveform and again == wave


def test_values_are_vectorised_and_held_outside():
    w = Waveform.harmonics(5.0, [0.003], [0.7], cycles=1.5)
    t = np.linspace(0.0, w.duration, 7)
    np.testing.assert_allclose(w.position(t), 0.003 * np.sin(2 * np.pi * 5 * t + 0.7), rtol=0, atol=1e-17)
    np.testing.assert_allclose(w.velocity(t), 0.003 * 2 * np.pi * 5 * np.cos(2 * np.pi * 5 * t + 0.7), rtol=1e-13)
    np.testing.assert_allclose(w.acceleration(t), -0.003 * (2 * np.pi * 5) ** 2 * np.sin(2 * np.pi * 5 * t + 0.7),
                               rtol=1e-12, atol=1e-14)
    assert isinstance(w.position(0.1), float)
    assert w.position(t.reshape(7, 1)).shape == (7, 1)
    assert w.position(-1.0) == pytest.approx(w.position(0.0)) and w.velocity(-1.0) == 0.0
    assert w.position(9.0) == pytest.approx(w.position(w.duration)) and w.acceleration(9.0) == 0.0
    assert w.duration == pytest.approx(0.3)


def test_from_ppoly_takes_a_scipy_cubic_spline_and_matches_it():
    from scipy.interpolate import CubicSpline

    t = np.linspace(0.0, 0.1, 9)
    spline = CubicSpline(t, 0.004 * np.sin(40 * t) ** 2, bc_type="clamped")
    w = Waveform.from_ppoly(spline)
    assert w.family == "ppoly" and w.pieces == 8
    s = np.linspace(0.0, 0.1, 101)
    np.testing.assert_allclose(w.position(s), spline(s), rtol=0, atol=1e-15)
    np.testing.assert_allclose(w.velocity(s), spline(s, 1), rtol=0, atol=1e-13)
    np.testing.assert_allclose(w.acceleration(s), spline(s, 2), rtol=0, atol=1e-10)
    assert w.n_impulses == 0  # clamped: at rest at both ends, C2 inside


def test_from_samples_and_from_function_start_and_end_at_rest():
    w = Waveform.from_function(lambda t: 0.004 * np.sin(np.pi * t / 0.09) ** 2, 0.09, samples=33)
    assert w.n_impulses == 0 and w.duration == pytest.approx(0.09)
    assert w.velocity(0.0) == pytest.approx(0.0, abs=1e-12) and w.velocity(0.09 - 1e-12) == pytest.approx(0, abs=1e-6)
    assert w.position(0.045) == pytest.approx(0.004, rel=1e-4)
    natural = Waveform.from_samples([0.0, 0.05, 0.1], [0.0, 0.002, 0.0], bc_type="natural")
    assert natural.n_impulses == 2  # not at rest at the ends: the start and the stop are impulses


def test_a_one_term_harmonics_simulates_as_the_sine():
    for ratio, phi in ((0.72, math.pi / 2), (1.55, 1.5 * math.pi), (1.0, 0.3)):
        f = ratio * F0
        r = liftoff.simulate(waveform=Waveform.harmonics(f, [0.004], [phi]), method="cvode", rtol=1e-11, atol=1e-14)
        s = liftoff.simulate(f, phi, method="exact")
        assert r.method == "cvode" and s.method == "exact"
        assert r.mode == s.mode and r.n_flights == s.n_flights
        assert r.h_max == pytest.approx(s.h_max, rel=1e-8)


def test_a_fine_spline_of_the_sine_approaches_the_sine():
    # Not-a-knot splines through n samples of one cycle: the error falls as the samples double
    # twice (it may change sign on the way, so 9, 33 and 257 samples are compared).
    for ratio, phi in ((0.72, math.pi / 2), (1.55, 1.5 * math.pi)):
        f = ratio * F0
        exact = liftoff.simulate(f, phi, method="exact").h_max
        errors = []
        for n in (9, 33, 257):
            w = Waveform.from_function(lambda t: 0.004 * np.sin(2 * np.pi * f * t + phi), 1 / f, samples=n,
                                       bc_type="not-a-knot")
            errors.append(abs(liftoff.simulate(waveform=w, rtol=1e-12, atol=1e-15).h_max - exact) / exact)
        assert errors[0] > 10 * errors[1] > 10 * errors[2]
        assert errors[2] < 1e-7


def test_method_auto_and_exact():
    sine = Waveform.sine(0.004, 8.0, 1.0)
    assert liftoff.simulate(waveform=sine, method="auto").method == "exact"
    assert liftoff.simulate(waveform=sine, method="auto").h_max == liftoff.simulate(8.0, 1.0, method="exact").h_max
    harm = Waveform.harmonics(8.0, [0.004], [1.0])
    assert liftoff.simulate(waveform=harm, method="auto").method == "exact"  # closed forms for every family
    assert liftoff.simulate(waveform=harm, method="exact").h_max == pytest.approx(
        liftoff.simulate(8.0, 1.0, method="exact").h_max, rel=1e-12)
    assert liftoff.simulate(waveform=harm, method="cvode").method == "cvode"
    with pytest.raises(ValueError, match="unknown method"):
        liftoff.simulate(waveform=harm, method="euler")


def test_sweep_over_waveforms_and_robots_equals_simulate_and_is_thread_independent():
    waves = [Waveform.sine(0.004, f, 1.0) for f in (7.0, 12.0)]
    waves += [Waveform.harmonics(9.0, [0.004, 0.001], [4.5, 0.3]), Waveform.ppoly([0.0, 0.05, 0.1], [[0.08, -0.08], [0.0, 0.004]])]
    robots = [liftoff.Robot(), liftoff.Robot(k=7000.0)]
    one = liftoff.sweep(waveform=waves, robot=robots, method="auto", threads=1, progress=False)
    two = liftoff.sweep(waveform=waves, robot=robots, method="auto", threads=2, progress=False)
    assert list(one.columns[:2]) == ["waveform", "robot"] and len(one) == 8
    for name in ("h_max", "peak_power", "peak_power_lab", "t_end"):
        np.testing.assert_array_equal(one[name].to_numpy(), two[name].to_numpy())
    for row in one.itertuples():
        r = liftoff.simulate(waveform=waves[row.waveform], robot=robots[row.robot], method="auto")
        assert row.h_max == r.h_max and row.mode == r.mode and row.n_flights == r.n_flights
    assert "robot" not in liftoff.sweep(waveform=waves[0], progress=False).columns


BAD = [
    (dict(family="ppoly", breakpoints=[0, 0.05, 0.1], coefficients=[[1.0, 1.0], [0.0, 0.0]]), "x_a jumps by .* at breakpoints\\[1\\] = 0.05"),
    (dict(family="ppoly", breakpoints=[0, 0.1, 0.05], coefficients=[[0.0, 0.0]]), "breakpoints\\[2\\] = 0.05.*strictly increasing"),
    (dict(family="ppoly", breakpoints=[0.01, 0.1], coefficients=[[0.0]]), "breakpoints\\[0\\] = 0.01: must be 0"),
    (dict(family="ppoly", breakpoints=[0, 0.1, 0.1], coefficients=[[0.0, 0.0]]), "zero-length piece"),
    (dict(family="ppoly", breakpoints=[0, 0.1], coefficients=[[0.0]] * 7), "degree 6.*at most 5"),
    (dict(family="ppoly", breakpoints=[0, 0.1], coefficients=[[float("nan")]]), "coefficients\\[0\\]\\[0\\] = nan"),
    (dict(family="harmonics", frequency=8.0, amplitudes=[], phases=[]), "len\\(amplitudes\\) = 0"),
    (dict(family="harmonics", frequency=8.0, amplitudes=[0.001] * 33, phases=[0.0] * 33), "len\\(amplitudes\\) = 33"),
    (dict(family="harmonics", frequency=8.0, amplitudes=[0.001, 0.002], phases=[0.0]), "len\\(phases\\) = 1"),
    (dict(family="harmonics", frequency=8.0, amplitudes=[float("inf")], phases=[0.0]), "amplitudes\\[0\\] = inf"),
    (dict(family="sine", amplitude=0.004, frequency=-2.0), "frequency = -2"),
    (dict(family="square", frequency=8.0), "unknown family 'square'"),
    (dict(family="sine", amplitude=0.004, frequency=8.0, colour="red"), "unknown key 'colour'"),
    (dict(family="sine", frequency=8.0), "needs the key 'amplitude'"),
    (dict(amplitude=0.004), "no 'family' key"),
]


@pytest.mark.parametrize("spec, message", BAD)
def test_bad_waveforms_raise_value_error_naming_what_is_wrong(spec, message):
    with pytest.raises(ValueError, match=message):
        Waveform(spec)


def test_bad_types_and_samples():
    with pytest.raises(TypeError, match="'amplitude': expected a number, got str"):
        Waveform({"family": "sine", "amplitude": "big", "frequency": 8.0})
    with pytest.raises(TypeError, match="expected a list of numbers"):
        Waveform({"family": "harmonics", "frequency": 8.0, "amplitudes": "0.1", "phases": [0.0]})
    with pytest.raises(ValueError, match="at least 2 samples"):
        Waveform.from_samples([0.0], [0.0])
    with pytest.raises(ValueError, match="t\\[2\\] = 0.05: times must be strictly increasing"):
        Waveform.from_samples([0.0, 0.1, 0.05], [0.0, 1e-3, 0.0])
    with pytest.raises(TypeError, match="PPoly"):
        Waveform.from_ppoly([1, 2, 3])
    with pytest.raises(TypeError, match="frequency and phase"):
        liftoff.simulate(8.0, 1.0, waveform=Waveform.sine(0.004, 8.0))
    with pytest.raises(TypeError, match="or waveform"):
        liftoff.simulate()
    with pytest.raises(TypeError, match="waveform\\[1\\]"):
        liftoff.sweep(waveform=[Waveform.sine(0.004, 8.0), "sine"], progress=False)


def test_a_file_that_is_not_a_waveform(tmp_path):
    (tmp_path / "a.json").write_text("[1, 2]")
    (tmp_path / "b.json").write_text("{not json")
    with pytest.raises(ValueError, match="not a waveform file"):
        Waveform.load(tmp_path / "a.json")
    with pytest.raises(ValueError, match="not a waveform file"):
        Waveform.load(tmp_path / "b.json")


def test_cli_simulate_takes_a_waveform_file_a_csv_and_inline_harmonics(tmp_path):
    w = Waveform.from_function(lambda t: 0.004 * np.sin(np.pi * t / 0.08) ** 2, 0.08)
    w.save(tmp_path / "w.json")
    t = np.linspace(0, 0.08, 41)
    (tmp_path / "w.csv").write_text("t,x\n" + "\n".join(f"{float(a)!r},{0.004 * math.sin(math.pi * a / 0.08) ** 2!r}" for a in t))
    expected = liftoff.simulate(waveform=w)
    # timeout: a hang guard only (each command exits in about 1 s; 60 s is over 10 x that).
    run = lambda *argv: subprocess.run([sys.executable, "-m", "liftoff", "simulate", *argv], capture_output=True,
                                       text=True, timeout=60)
    done = run("--waveform", str(tmp_path / "w.json"))
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["h_max"] == expected.h_max and record["waveform"] == w.to_dict()
    from_csv = json.loads(run("--waveform", str(tmp_path / "w.csv")).stdout)
    assert from_csv["h_max"] == pytest.approx(expected.h_max, rel=1e-3)
    inline = json.loads(run("--harmonics", "0.004:pi/2,0.001:0", "--frequency", "9").stdout)
    assert inline["h_max"] == liftoff.simulate(waveform=Waveform.harmonics(9.0, [0.004, 0.001], [math.pi / 2, 0.0])).h_max
    for argv, message in ((["--waveform", str(tmp_path / "w.json"), "--phase", "1"], "--waveform describes the whole"),
                          (["--harmonics", "0.004"], "AMPLITUDE:PHASE"),
                          (["--harmonics", "0.004:0"], "--harmonics needs --frequency"),
                          (["--waveform", str(tmp_path / "missing.json")], "no such file")):
        done = run(*argv)
        assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr
