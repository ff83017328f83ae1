"""Hardening from Python: bad arguments are refused with ValueError/TypeError naming them,
arbitrary arguments never raise anything else (hypothesis), and many threads calling simulate
and sweep at once give the same results as serial calls."""

import math
import threading

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import liftoff

NAN, INF = math.nan, math.inf
F0 = liftoff.natural_frequency()


# ---------------------------------------------------------------------------------------------
# Table-driven validation: every argument, NaN / +-inf / zero / negative / out of range / wrong type.

BAD_FLOATS = [NAN, INF, -INF]


def _printed(value):
    """How the C++ core prints a double in its messages (%.17g)."""
    return "%.17g" % value


ROBOT_CASES = (
    [(name, v) for name in ("m_a", "m_p", "k", "g") for v in BAD_FLOATS + [0.0, -1.0]]
    + [("zeta", v) for v in BAD_FLOATS + [-0.01]]
    + [("c", v) for v in BAD_FLOATS + [-2.0]]
    + [("e", v) for v in BAD_FLOATS + [-0.1, 1.5]]
)


@pytest.mark.parametrize("name, value", ROBOT_CASES)
def test_robot_refuses_bad_values_by_name(name, value):
    with pytest.raises(ValueError) as error:
        liftoff.Robot(**{name: value})
    assert str(error.value).startswith(f"{name} = {_printed(value)}")


@pytest.mark.parametrize("name", ["m_a", "m_p", "k", "zeta", "c", "g", "e"])
@pytest.mark.parametrize("value", ["1.0", [1.0], object()])
def test_robot_refuses_wrong_types(name, value):
    with pytest.raises(TypeError) as error:
        liftoff.Robot(**{name: value})
    assert name in str(error.value)  # pybind11 lists the signature


def test_robot_damping_is_given_once():
    with pytest.raises(ValueError, match="zeta and c are both given"):
        liftoff.Robot(zeta=0.1, c=1.0)


SIMULATE_CASES = (
    [("frequency", v) for v in BAD_FLOATS + [0.0, -2.0]]
    + [("phase", v) for v in BAD_FLOATS]
    + [("amplitude", v) for v in BAD_FLOATS + [-1e-3]]
    + [("cycles", v) for v in BAD_FLOATS + [0.0, -1.0]]
    + [("rtol", v) for v in BAD_FLOATS + [0.0, -1e-6, 1.0, 2.0]]
    + [("atol", v) for v in BAD_FLOATS + [0.0, -1e-9]]
    + [("time_after_stop", v) for v in BAD_FLOATS + [0.0, -1.0]]
    + [("sample_interval", v) for v in BAD_FLOATS + [0.0, -1e-3]]
)


@pytest.mark.parametrize("method", ["cvode", "exact"])
@pytest.mark.parametrize("name, value", SIMULATE_CASES)
def test_simulate_refuses_bad_values_by_name(name, value, method):
    kwargs = dict(frequency=8.0, phase=1.0, method=method, trajectory=name == "sample_interval")
    kwargs[name] = value
    with pytest.raises(ValueError) as error:
        liftoff.simulate(**kwargs)
    assert str(error.value).startswith(f"{name} = {_printed(value)}")


@pytest.mark.parametrize(
    "name, value",
    [("frequency", "8"), ("phase", None), ("amplitude", [0.004]), ("cycles", 10**400), ("robot", "paper"),
     ("method", 1), ("rtol", "tight"), ("trajectory", "yes"), ("time_after_stop", object())],
)
def test_simulate_refuses_wrong_types(name, value):
    kwargs = dict(frequency=8.0, phase=1.0)
    kwargs[name] = value
    with pytest.raises(TypeError) as error:
        liftoff.simulate(**kwargs)
    assert name in str(error.value)


def test_simulate_refuses_an_unknown_method_and_derived_overflows():
    with pytest.raises(ValueError, match="method = 'rk4'"):
        liftoff.simulate(8.0, 0.0, method="rk4")
    with pytest.raises(ValueError, match=r"cycles / frequency = inf"):
        liftoff.simulate(1e-300, 0.0, cycles=1e300)
    with pytest.raises(ValueError, match=r"amplitude \* \(2 pi frequency\)\^3 = inf"):
        liftoff.simulate(1e103, 0.0, amplitude=1.0)
    with pytest.raises(ValueError, match="sample_interval = 1e-300"):
        liftoff.simulate(8.0, 0.0, trajectory=True, sample_interval=1e-300)


SWEEP_LISTS = [("frequency", v) for v in BAD_FLOATS + [0.0, -1.0]] + [("phase", v) for v in BAD_FLOATS] + [
    ("amplitude", v) for v in BAD_FLOATS + [-1e-3]
] + [("cycles", v) for v in BAD_FLOATS + [0.0, -2.0]]


@pytest.mark.parametrize("name, value", SWEEP_LISTS)
def test_sweep_refuses_a_bad_list_item_by_name_and_index(name, value):
    kwargs = dict(frequency=[6.0, 8.0, 10.0], phase=[0.0, 1.0, 2.0], amplitude=[0.003, 0.004, 0.005],
                  cycles=[1.0, 2.0, 3.0])
    kwargs[name] = list(kwargs[name])
    kwargs[name][2] = value
    with pytest.raises(ValueError) as error:
        liftoff.sweep(**kwargs, progress=False)
    assert str(error.value).startswith(f"{name}[2] = {_printed(value)}")


@pytest.mark.parametrize("name", ["frequency", "phase", "amplitude", "cycles"])
def test_sweep_refuses_empty_lists_and_wrong_types_by_name(name):
    kwargs = dict(frequency=8.0, phase=0.0)
    with pytest.raises(ValueError, match=f"^{name}: empty list"):
        liftoff.sweep(**{**kwargs, name: []}, progress=False)
    with pytest.raises(ValueError, match=f"^{name} = 'abc'"):
        liftoff.sweep(**{**kwargs, name: "abc"}, progress=False)
    with pytest.raises(ValueError, match=f"^{name}: must be a scalar or a 1-d array"):
        liftoff.sweep(**{**kwargs, name: [[1.0, 2.0], [3.0, 4.0]]}, progress=False)
    with pytest.raises(TypeError, match=f"^{name} = "):
        liftoff.sweep(**{**kwargs, name: object()}, progress=False)


@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        (dict(threads=-1), ValueError, ["threads = -1"]),
        (dict(threads=2**40), ValueError, ["threads = 1099511627776"]),
        (dict(threads=1.5), TypeError, ["threads = 1.5"]),
        (dict(threads="4"), TypeError, ["threads = '4'"]),
        (dict(robot=5), TypeError, ["robot = 5"]),
        (dict(robot=[]), ValueError, ["robot: empty list"]),
        (dict(robot=[liftoff.Robot(), "x"]), TypeError, ["robot[1] = 'x'"]),
        (dict(method="rk4"), ValueError, ["method = 'rk4'"]),
        (dict(method=3), TypeError, ["method"]),
        (dict(rtol=NAN), ValueError, ["rtol = nan"]),
        (dict(rtol=2.0), ValueError, ["rtol = 2"]),
        (dict(atol=-INF), ValueError, ["atol = -inf"]),
        (dict(rtol="x"), TypeError, ["rtol"]),
        (dict(frequency=[8.0, 1e100], amplitude=[0.004, 1e10]), ValueError, ["amplitude * (2 pi frequency)^3"]),
    ],
)
def test_sweep_refuses_bad_options_by_name(kwargs, error, words):
    args = dict(frequency=8.0, phase=0.0, progress=False)
    args.update(kwargs)
    with pytest.raises(error) as raised:
        liftoff.sweep(**args)
    for word in words:
        assert word in str(raised.value)


@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        *[(dict(resolution=v), ValueError, [f"resolution = {_printed(v)}"]) for v in BAD_FLOATS + [0.0, -1e-6]],
        *[(dict(amplitude_max=v), ValueError, [f"amplitude_max = {_printed(v)}"]) for v in BAD_FLOATS + [0.0, -1.0]],
        *[(dict(frequency=[8.0, v]), ValueError, [f"frequency[1] = {_printed(v)}"]) for v in BAD_FLOATS + [0.0, -1.0]],
        *[(dict(phase=v), ValueError, [f"phase[0] = {_printed(v)}"]) for v in BAD_FLOATS],
        *[(dict(cycles=v), ValueError, [f"cycles[0] = {_printed(v)}"]) for v in BAD_FLOATS + [0.0, -1.0]],
        (dict(frequency=[]), ValueError, ["frequency: empty list"]),
        (dict(frequency="x"), ValueError, ["frequency = 'x'"]),
        (dict(robot=[liftoff.Robot()]), ValueError, ["robot: min_amplitude takes one Robot"]),
        (dict(threads=-3), ValueError, ["threads = -3"]),
        (dict(method="euler"), ValueError, ["method = 'euler'"]),
        (dict(resolution="fine"), TypeError, ["resolution"]),
    ],
)
def test_min_amplitude_refuses_bad_arguments_by_name(kwargs, error, words):
    args = dict(frequency=[8.0], phase=0.0, progress=False)
    args.update(kwargs)
    with pytest.raises(error) as raised:
        liftoff.min_amplitude(**args)
    for word in words:
        assert word in str(raised.value)


# ---------------------------------------------------------------------------------------------
# Hypothesis: whatever the arguments, the outcome is a result or ValueError/TypeError.

ANY_FLOAT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([NAN, INF, -INF, 0.0, -0.0, 1e300, -1e300, 1e-300, 5e-324, 1.7976931348623157e308]),
)
NEAR = {  # values near the paper's, so that many examples pass validation and run
    "frequency": st.floats(0.5, 60.0),
    "phase": st.floats(-10.0, 10.0),
    "amplitude": st.floats(0.0, 0.01),
    "cycles": st.floats(0.1, 5.0),
}
WRONG_TYPES = st.sampled_from(["8", None, [1.0, 2.0], {"f": 1}, object(), b"x", 1j])


def _argument(name):
    return st.one_of(NEAR[name], ANY_FLOAT, WRONG_TYPES, st.integers(-(2**70), 2**70))


def _robot():
    return st.one_of(
        st.none(),
        st.builds(lambda k, e: liftoff.Robot(k=k, e=e), st.floats(1e3, 1e4), st.floats(0.0, 1.0)),
        WRONG_TYPES,
    )


SHORT = dict(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@settings(**SHORT)
@given(
    frequency=_argument("frequency"),
    phase=_argument("phase"),
    amplitude=_argument("amplitude"),
    cycles=_argument("cycles"),
    robot=_robot(),
    method=st.sampled_from(["cvode", "exact", "bogus", 3]),
    rtol=st.one_of(st.none(), ANY_FLOAT),
    time_after_stop=st.one_of(st.none(), st.floats(1e-3, 2.0), ANY_FLOAT),
)
def test_simulate_returns_a_result_or_raises_value_or_type_error(
    frequency, phase, amplitude, cycles, robot, method, rtol, time_after_stop
):
    try:
        result = liftoff.simulate(frequency, phase, amplitude=amplitude, cycles=cycles, robot=robot, method=method,
                                  rtol=rtol, time_after_stop=time_after_stop)
    except (ValueError, TypeError):
        return
    assert isinstance(result, liftoff.Result)
    assert result.status in liftoff._core.STATUSES
    assert (result.status == "ok") == (result.message == "")


def _list_or_scalar(name):
    return st.one_of(_argument(name), st.lists(st.one_of(NEAR[name], ANY_FLOAT), min_size=0, max_size=3))


@settings(**SHORT)
@given(
    frequency=_list_or_scalar("frequency"),
    phase=_list_or_scalar("phase"),
    amplitude=_list_or_scalar("amplitude"),
    cycles=_list_or_scalar("cycles"),
    method=st.sampled_from(["cvode", "exact", "nope"]),
    threads=st.one_of(st.none(), st.integers(-2, 3), st.just(1.5), st.just("2")),
    rtol=st.one_of(st.none(), ANY_FLOAT),
)
def test_sweep_returns_a_frame_or_raises_value_or_type_error(frequency, phase, amplitude, cycles, method, threads,
                                                            rtol):
    try:
        frame = liftoff.sweep(frequency, phase, amplitude=amplitude, cycles=cycles, method=method, threads=threads,
                              rtol=rtol, progress=False)
    except (ValueError, TypeError):
        return
    assert isinstance(frame, pd.DataFrame)
    assert len(frame) == np.size(frequency) * np.size(phase) * np.size(amplitude) * np.size(cycles)
    assert not frame.attrs["cancelled"]


# ---------------------------------------------------------------------------------------------
# Many Python threads at once give the same results as serial calls.

CASES = [(f, phi) for f in np.linspace(0.5 * F0, 2.0 * F0, 6) for phi in (0.0, 1.0, math.pi / 2, 4.0)]


def _simulate_all(method):
    return [liftoff.simulate(f, phi, method=method).to_dict() for f, phi in CASES]


def _sweep_once(method, threads):
    return liftoff.sweep(np.linspace(4.0, 20.0, 8), np.linspace(0.0, 6.0, 6), amplitude=[0.003, 0.004],
                         method=method, threads=threads, progress=False)


def _same(a, b):
    """Equal with NaN == NaN (dicts, lists and floats as simulate's to_dict gives them)."""
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


@pytest.mark.parametrize("method", ["cvode", "exact"])
def test_threads_calling_simulate_and_sweep_at_once_match_serial_calls(method):
    serial_simulate = _simulate_all(method)
    serial_sweep = _sweep_once(method, 1)
    results, errors = {}, []
    barrier = threading.Barrier(8)

    def work(i):
        try:
            barrier.wait()
            if i % 2 == 0:
                results[i] = _simulate_all(method)
            else:
                results[i] = _sweep_once(method, 2)
        except BaseException as error:  # noqa: BLE001 - reported below
            errors.append(error)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for i, got in results.items():
        if i % 2 == 0:
            assert _same(got, serial_simulate)
        else:
            pd.testing.assert_frame_equal(got, serial_sweep, check_exact=True)
    assert len(results) == 8
