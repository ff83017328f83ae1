"""liftoff.sweep, sweep_chunks and min_amplitude: shapes, order, errors, Ctrl-C."""

import math
import os
import signal
import threading

import numpy as np
import pandas as pd
import pytest

import liftoff
from liftoff import _core
from liftoff.sweep import RESULT_COLUMNS

F = np.linspace(4.0, 20.0, 6)
PHI = np.linspace(0.0, 2 * math.pi, 5, endpoint=False)


def test_sweep_is_a_dataframe_in_grid_order():
    df = liftoff.sweep(F, PHI, amplitude=[0.003, 0.004], progress=False)
    assert isinstance(df, pd.DataFrame)
    assert len(df) == 2 * len(F) * len(PHI)
    assert list(df.columns[:4]) == ["frequency", "phase", "amplitude", "cycles"]
    assert tuple(df.columns[4:]) == RESULT_COLUMNS
    assert df["mode"].dtype == "category" and df["status"].dtype == "category"
    # Phase fastest, then frequency, then amplitude.
    np.testing.assert_array_equal(df["phase"].to_numpy()[: len(PHI)], PHI)
    np.testing.assert_array_equal(df["frequency"].to_numpy()[:: len(PHI)][: len(F)], F)
    assert (df["amplitude"].to_numpy()[: len(F) * len(PHI)] == 0.003).all()
    for i in (0, 7, 41):
        row = df.iloc[i]
        one = liftoff.simulate(row.frequency, row.phase, amplitude=row.amplitude, cycles=row.cycles)
        assert row.h_max == one.h_max
        assert row["mode"] == one.mode
        assert row.status == one.status


def test_scalars_and_robot_lists():
    df = liftoff.sweep(10.0, 1.0, progress=False)
    assert len(df) == 1
    robots = [liftoff.Robot(), liftoff.Robot(k=7000.0)]
    df = liftoff.sweep(10.0, [0.0, 1.0], robot=robots, progress=False)
    assert list(df["robot"]) == [0, 0, 1, 1]
    assert df["h_max"].iloc[0] != df["h_max"].iloc[2]


def test_columns_come_from_cpp_without_copies():
    cols = _core._sweep(F, PHI, np.array([0.004]), np.array([1.0]))
    for name in ("h_max", "steps", "mode"):
        assert not cols[name].flags.owndata  # a view of the C++ vector, kept alive by a capsule
        assert cols[name].base is not None


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(frequency=[], phase=0.0), ["frequency", "empty"]),
        (dict(frequency=[5.0, np.nan], phase=0.0), ["frequency[1]", "nan"]),
        (dict(frequency=5.0, phase=[0.0, 1.0, np.inf]), ["phase[2]", "inf"]),
        (dict(frequency=5.0, phase=0.0, amplitude=[0.001, -1.0]), ["amplitude[1]"]),
        (dict(frequency=5.0, phase=0.0, threads=-2), ["threads"]),
    ],
)
def test_bad_input_raises_value_error_naming_it(kwargs, words):
    with pytest.raises(ValueError) as info:
        liftoff.sweep(progress=False, **kwargs)
    for word in words:
        assert word in str(info.value)


def test_a_grid_beyond_memory_is_refused_and_chunks_are_bounded():
    huge = np.full(200_000, 10.0)
    with pytest.raises(ValueError, match="memory"):
        liftoff.sweep(huge, huge, progress=False)  # 4e10 cases
    whole = liftoff.sweep(F, PHI, progress=False)
    chunks = list(liftoff.sweep_chunks(F, PHI, progress=False, chunk_size=7))
    assert max(len(c) for c in chunks) == 7
    joined = pd.concat(chunks)
    pd.testing.assert_frame_equal(joined, whole)


def test_min_amplitude_dataframe():
    df = liftoff.min_amplitude([2.0, 11.0, 14.0], 0.5 * math.pi, amplitude_max=0.0005, progress=False)
    assert list(df.columns) == ["frequency", "phase", "cycles", "amplitude_min"]
    assert math.isnan(df["amplitude_min"].iloc[0])
    assert 0 < df["amplitude_min"].iloc[1] <= 0.0005
    with pytest.raises(ValueError, match="frequency\\[1\\]"):
        liftoff.min_amplitude([5.0, float("nan")], 0.0, progress=False)


def test_ctrl_c_stops_a_sweep_at_the_next_progress_tick():
    # Tens of seconds of work if it were not interrupted. The signal is sent from a timer started
    # by the first progress tick, so it lands while the C++ sweep runs without the GIL; the core
    # checks for it before each later tick, so at most one tick may pass after it (the timer
    # thread and the tick can race), and the sweep has not finished. Counts, not seconds: a busy
    # machine only spaces the ticks out.
    frequency, phase = np.linspace(2, 30, 100), np.linspace(0, 6, 100)
    ticks: list[int] = []
    sent: list[int] = []

    def interrupt() -> None:
        sent.append(len(ticks))
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.05, interrupt)

    def progress(done: int, total: int) -> None:
        ticks.append(done)
        if len(ticks) == 1:
            timer.start()

    try:
        with pytest.raises(KeyboardInterrupt):
            _core._sweep(
                frequency=frequency, phase=phase, amplitude=np.array([0.004]), cycles=np.array([10.0]),
                robots=None, method="cvode", threads=None, rtol=None, atol=None, progress=progress,
            )
    finally:
        timer.cancel()
        timer.join()
    assert len(sent) == 1, "the interrupt was never sent"
    assert len(ticks) - sent[0] <= 1
    assert ticks[-1] < len(frequency) * len(phase)


def test_progress_false_prints_nothing(capsys):
    liftoff.sweep(F, PHI, progress=False)
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""


def test_chunked_sweep_runs_in_memory_bounded_by_one_chunk():
    import resource

    # 480k cases: the whole table would take ~58 MB (120 bytes/row with the inputs); one
    # 20k-row chunk ~2.4 MB. The peak resident size must grow by far less than the table.
    f = np.linspace(2.0, 30.0, 800)
    phi = np.linspace(0.0, 2 * math.pi, 600, endpoint=False)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    rows = 0
    lifted = 0
    for chunk in liftoff.sweep_chunks(f, phi, method="exact", progress=False, chunk_size=20_000):
        rows += len(chunk)
        lifted += int((chunk["n_flights"] > 0).sum())
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert rows == len(f) * len(phi)
    assert lifted > 0
    assert grown_mb < 20, f"peak RSS grew by {grown_mb:.1f} MB"
