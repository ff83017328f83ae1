"""liftoff explore without a browser: the command, the controls' checks, the map's layers, the export.

The page itself is driven in a real browser in test_explore_browser.py.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import queue
import shlex
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request

import dash
import numpy as np
import pandas as pd
import pytest

import liftoff
from liftoff import cli, plots
from liftoff.explore import compute
from liftoff.explore.app import INPUT_IDS, MESSAGE_TARGETS, create_app

# The server starts in about 2 s here; 60 s is the hang guard (30x), not an expectation.
START_TIMEOUT_S = 60


def defaults(**changes: str) -> dict[str, str]:
    values = compute.default_values()
    values.update(changes)
    return values


def start_server(*args: str) -> tuple[subprocess.Popen, str, queue.Queue]:
    """`python -m liftoff explore --port 0 ARGS`, its URL, and a queue of its stdout lines."""
    process = subprocess.Popen([sys.executable, "-m", "liftoff", "explore", "--port", "0", *args],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=dict(os.environ, PYTHONUNBUFFERED="1"))
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in process.stdout], daemon=True).start()
    deadline = time.monotonic() + START_TIMEOUT_S
    while True:
        try:
            line = lines.get(timeout=max(0.1, deadline - time.monotonic()))
        except queue.Empty:
            process.kill()
            process.communicate()
            pytest.fail(f"no URL within {START_TIMEOUT_S} s")
        if "http://" in line:
            return process, line.split()[2], lines


def stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.kill()
    process.wait()
    for stream in (process.stdout, process.stderr):
        if stream:
            stream.close()


def test_import_liftoff_does_not_import_dash():
    code = "import sys, liftoff; liftoff.sweep; print(sorted(m for m in ('dash', 'plotly', 'flask') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_explore_without_dash_says_how_to_install_it_in_one_line():
    # sys.modules["dash"] = None makes `import dash` fail as if it were not installed.
    code = "import sys; sys.modules['dash'] = None; from liftoff import cli; sys.exit(cli.main(['explore']))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "pip install 'liftoff[explore]'" in lines[0], done.stderr


def test_explore_defaults_to_this_machine_only_and_checks_the_port(capsys):
    args = cli.build_parser().parse_args(["explore"])
    assert (args.host, args.port) == ("127.0.0.1", 8050)
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["explore", "--port", "70000"])
    assert exit_info.value.code == 2
    assert "must be <= 65535" in capsys.readouterr().err


def test_a_busy_port_is_a_clear_error(capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        assert cli.main(["explore", "--port", str(port)]) == 1
    err = capsys.readouterr().err
    assert err.strip() == (f"liftoff explore: port {port} on 127.0.0.1 is in use (another liftoff explore?): "
                           f"stop it or pick another with --port")


def test_the_server_prints_its_url_serves_the_page_and_stops_cleanly_on_ctrl_c():
    process, url, lines = start_server()
    try:
        assert url.startswith("http://127.0.0.1:") and url.endswith("/")
        with urllib.request.urlopen(url, timeout=30) as response:
            assert response.status == 200
            assert "<title>liftoff explore</title>" in response.read().decode("utf-8")
        process.send_signal(signal.SIGINT)
        process.wait(timeout=30)
        assert process.returncode == 0
        rest = "".join(iter(lambda: lines.get(timeout=5), "liftoff explore: stopped\n"))
        assert "Traceback" not in rest
        assert "Traceback" not in process.stderr.read()
    finally:
        stop(process)


def test_the_default_controls_are_the_papers_grid_robot_and_drive():
    parsed = compute.parse(compute.default_values())
    assert parsed.errors == {}
    s = parsed.settings
    np.testing.assert_array_equal(s.frequency, np.linspace(2.0, 30.0, 112))
    np.testing.assert_array_equal(s.phase, np.linspace(0.0, 2 * math.pi * 59 / 60, 60))
    assert (s.amplitude, s.cycles, s.method) == (0.004, 1.0, "exact")
    assert s.is_paper_robot()
    paper = liftoff.Robot()
    assert all(s.robot[name] == getattr(paper, name) for name in ("m_a", "m_p", "k", "zeta", "g", "e"))
    again = compute.Settings.from_store(s.to_store())
    np.testing.assert_array_equal(again.phase, s.phase)
    assert again.robot == s.robot


@pytest.mark.parametrize("name, text", [("k", "-5"), ("m_a", "0"), ("m_p", "-1"), ("zeta", "-0.1"),
                                         ("g", "0"), ("e", "1.5")])
def test_a_bad_robot_value_gets_the_apis_own_message(name, text):
    parsed = compute.parse(defaults(**{name: text}))
    assert parsed.settings is None
    with pytest.raises(ValueError) as api:
        liftoff.Robot(**{name: float(text)})
    assert parsed.errors == {name: str(api.value)}


def test_bad_values_get_a_message_each_next_to_their_control():
    parsed = compute.parse(defaults(k="-1", e="2", A="four", frequency_stop="1", phase_count="1",
                                    method="euler", N="1e6"))
    assert parsed.settings is None
    errors = parsed.errors
    assert set(errors) == {"k", "e", "A", "frequency", "phase", "method", "N"}
    assert errors["k"] == "k = -1: must be positive"
    assert errors["A"].startswith("'four' is not a number")
    assert errors["frequency"].startswith("empty range: from 2 to 1 Hz")
    assert errors["phase"] == f"1 values: the map needs 2 to {compute.MAX_POINTS} per axis"
    assert "method = 'euler'" in errors["method"]
    assert errors["N"].startswith("N = 1e+06: the page takes up to 100 cycles")
    assert set(errors) <= set(MESSAGE_TARGETS)
    assert compute.parse(defaults(frequency_start="")).errors == {"frequency": "empty: give a number"}


def test_the_sweeps_own_checks_name_their_control():
    for changes, target, start in [(dict(A="-1"), "A", "amplitude[0] = -0.001: must be non-negative"),
                                   (dict(frequency_start="-2"), "frequency", "frequency[0] = -2: must be positive")]:
        settings = compute.parse(defaults(**changes)).settings
        with pytest.raises(ValueError) as error:
            compute.compute_map(settings)
        assert str(error.value).startswith(start)
        assert compute._target(str(error.value)) == target


def test_numbers_in_the_command_lines_syntax():
    parsed = compute.parse(defaults(frequency_start="0.5*f0", frequency_stop="2*f0", A="3.5", phase_stop="3*pi/2"))
    s = parsed.settings
    f0 = liftoff.natural_frequency()
    assert s.frequency[0] == 0.5 * f0 and s.frequency[-1] == 2 * f0
    assert s.phase[-1] == 3 * math.pi / 2 and s.amplitude == 0.0035


def test_the_map_is_liftoff_sweep_with_its_layers():
    s = compute.parse(defaults(k="4000", frequency_count="40", phase_count="24")).settings
    data = compute.compute_map(s)
    robot = liftoff.Robot(k=4000.0)
    expected = liftoff.sweep(s.frequency, s.phase, robot=robot, method="exact", progress=False)
    pd.testing.assert_frame_equal(data.frame, expected)
    np.testing.assert_array_equal(data.height_mm, expected["h_max"].to_numpy().reshape(40, 24).T * 1e3)
    np.testing.assert_array_equal(data.ratio, s.frequency / robot.f0)
    assert data.f0 == robot.f0
    pd.testing.assert_frame_equal(data.optima, liftoff.analysis.best_per_phase(expected, robot=robot))
    names = set(expected["mode"].astype(str)) - {"none"}
    assert {name for name, _, _ in data.labels} == names


def test_the_map_with_cvode_is_liftoff_sweep_with_cvode():
    s = compute.parse(defaults(method="cvode", frequency_count="8", phase_count="5")).settings
    expected = liftoff.sweep(s.frequency, s.phase, method="cvode", progress=False)
    pd.testing.assert_frame_equal(compute.compute_map(s).frame, expected)


def test_mode_boundaries_are_the_cell_edges_between_modes_merged_along_grid_lines():
    codes = np.array([[0, 0, 1],
                      [0, 2, 1],
                      [0, 2, 1]])
    segments = compute.mode_boundaries(codes, np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 2.0]))
    assert sorted(segments) == sorted([
        (2.5, -0.5, 2.5, 2.5),  # between columns 1 and 2, all three rows: one segment
        (1.5, 0.5, 1.5, 2.5),  # between columns 0 and 1, rows 1 and 2
        (1.5, 0.5, 2.5, 0.5),  # between rows 0 and 1, column 1
    ])
    assert compute.mode_boundaries(np.zeros((3, 3), int), np.arange(3.0), np.arange(3.0)) == []
    # On the paper's map every edge between two cells of different modes is covered, and no other.
    data = compute.compute_map(compute.parse(compute.default_values()).settings)
    x, y = data.ratio, data.settings.phase
    dx, dy = (x[1] - x[0]) / 2, (y[1] - y[0]) / 2
    covered = set()
    for x0, y0, x1, y1 in data.boundary:
        if x0 == x1:  # vertical: between columns j and j + 1, rows from y0 to y1
            j = int(round((x0 - dx - x[0]) / (2 * dx)))
            covered |= {("v", i, j) for i in range(int(round((y0 + dy - y[0]) / (2 * dy))),
                                                    int(round((y1 - dy - y[0]) / (2 * dy))) + 1)}
        else:
            i = int(round((y0 - dy - y[0]) / (2 * dy)))
            covered |= {("h", i, j) for j in range(int(round((x0 + dx - x[0]) / (2 * dx))),
                                                    int(round((x1 - dx - x[0]) / (2 * dx))) + 1)}
    c = data.codes
    expected = {("v", i, j) for i, j in zip(*np.nonzero(c[:, 1:] != c[:, :-1]))}
    expected |= {("h", i, j) for i, j in zip(*np.nonzero(c[1:, :] != c[:-1, :]))}
    assert covered == expected


def test_region_components_and_labels_match_the_matplotlib_figures():
    rng = np.random.default_rng(7)
    for _ in range(300):
        mask = rng.random((int(rng.integers(1, 25)), int(rng.integers(1, 25)))) < rng.random()
        ours, theirs = compute._components(mask), plots._components(mask)
        assert len(ours) == len(theirs)
        assert all((a == b).all() for a, b in zip(ours, theirs))
        assert compute._label_positions(mask) == plots._label_positions(mask)


def test_the_optima_are_the_papers_two_maxima():
    data = compute.compute_map(compute.parse(compute.default_values()).settings)
    assert set(data.best) == {"stutter", "single"}
    stutter, single = data.best["stutter"], data.best["single"]
    assert stutter["phase"] == pytest.approx(math.pi / 2) and stutter["f_ratio"] == pytest.approx(0.72, abs=0.01)
    assert single["phase"] == pytest.approx(3 * math.pi / 2) and single["f_ratio"] == pytest.approx(1.53, abs=0.01)
    assert stutter["h_max"] == pytest.approx(0.0317, abs=5e-4) and single["h_max"] == pytest.approx(0.0375, abs=5e-4)
    # Each is the best of its column of the map: the highest jump at its phase.
    frame = data.frame
    for row in (stutter, single):
        assert row["h_max"] == frame.loc[frame["phase"] == row["phase"], "h_max"].max()


def test_optimum_peaks_wrap_around_a_whole_turn():
    phase = 2 * math.pi * np.arange(8) / 8
    table = pd.DataFrame({"phase": phase, "h_max": [5.0, 1, 2, 3, 2, 1, 2, 4],
                          "mode": ["single", "stutter", "stutter", "stutter", "stutter", "single", "single",
                                   "single"]})
    best = compute.optimum_peaks(table)
    assert best["stutter"]["h_max"] == 3 and best["single"]["h_max"] == 5  # phase 0 beats its neighbour at 7/8
    half = table.iloc[:5]  # not a whole turn: no wrap, the ends compare with one neighbour
    assert compute.optimum_peaks(half)["single"]["h_max"] == 5
    assert compute.optimum_peaks(table.assign(h_max=0.0)) == {}


def test_the_command_reproduces_the_map(tmp_path):
    s = compute.parse(defaults(frequency_stop="3*f0", frequency_count="30", phase_count="12", A="3.7",
                               N="1.5")).settings
    command = compute.sweep_command(s, out=str(tmp_path / "map.csv"))
    assert command.startswith("liftoff sweep --frequency '2:3*f0:30' --phase '0:2*pi*59/60:12' "
                              "--amplitude 0.0037 --cycles 1.5 --method exact --out ")
    argv = shlex.split(command)
    assert cli.main(argv[1:] + ["--quiet"]) == 0
    written = pd.read_csv(tmp_path / "map.csv", index_col="case")
    shown = pd.read_csv(io.BytesIO(compute.table_bytes(compute.compute_map(s).frame, "csv")),
                        index_col="case")
    pd.testing.assert_frame_equal(written, shown)


def test_the_python_snippet_reproduces_a_map_of_another_robot():
    s = compute.parse(defaults(k="4000", zeta="0.05", frequency_count="20", phase_count="10")).settings
    assert not s.is_paper_robot()
    scope: dict = {}
    exec(compute.python_snippet(s), scope)
    pd.testing.assert_frame_equal(scope["df"], compute.compute_map(s).frame)


def test_the_download_bytes_read_back_as_the_map(tmp_path):
    frame = compute.compute_map(compute.parse(defaults(frequency_count="10", phase_count="6")).settings).frame
    path = tmp_path / "map.parquet"
    path.write_bytes(compute.table_bytes(frame, "parquet"))
    back = pd.read_parquet(path)
    expected = frame.copy()
    expected.attrs = {}
    pd.testing.assert_frame_equal(back, expected)
    csv = pd.read_csv(io.BytesIO(compute.table_bytes(frame, "csv")), index_col="case")
    np.testing.assert_array_equal(csv["h_max"].to_numpy(), frame["h_max"].to_numpy())
    with pytest.raises(ValueError, match="format = 'xlsx'"):
        compute.table_bytes(frame, "xlsx")


def test_the_case_is_liftoff_simulate_and_shows_no_motor_numbers_it_lacks():
    s = compute.parse(compute.default_values()).settings
    case = compute.case_data(s, 8.0, math.pi / 2)
    one = liftoff.simulate(8.0, math.pi / 2, method="exact", trajectory=True)
    shown = {attribute: value for attribute, _, _, value, _ in case.numbers}
    assert shown["h_max"] == one.h_max and shown["mode"] == one.mode and shown["t_liftoff"] == one.t_liftoff
    assert shown["peak_power"] == one.peak_power
    pd.testing.assert_frame_equal(case.trajectory, one.trajectory.to_pandas())
    for name in ("peak_force", "peak_motor_power", "motor_work"):
        assert (name in shown) == hasattr(one, name)


def _callback(app, output_start: str):
    """The undecorated function of the app's callback whose outputs start with `output_start`."""
    for key, spec in app.callback_map.items():
        if key.lstrip(".").startswith(output_start):
            return spec["callback"].__wrapped__
    raise KeyError(output_start)


def test_an_unexpected_error_is_one_line_on_the_page_and_a_traceback_in_the_log(monkeypatch, caplog):
    from liftoff.explore import app as app_module

    app = create_app()
    update = _callback(app, "map.figure")
    values = compute.default_values()
    good = update(*[values[i] for i in INPUT_IDS], None)
    assert good[5] == ""  # no page message
    assert good[6:] == [""] * len(MESSAGE_TARGETS)

    def broken(settings):
        raise RuntimeError("boom")

    monkeypatch.setattr(app_module, "compute_map", broken)
    answer = update(*[values[i] for i in INPUT_IDS], None)
    assert answer[5] == "Internal error (RuntimeError): the map was not updated; the server's log has the details."
    assert all(a is app_module.no_update for a in answer[:5])  # the map keeps its last state
    assert "Traceback" in caplog.text and "boom" in caplog.text


PLATFORM = "compliant:m_s=1.178,k_s=5800"  # a platform as heavy and as stiff as the robot


def test_the_ground_takes_the_command_lines_substrate_text():
    parsed = compute.parse(defaults(substrate=f"  {PLATFORM} ", method="cvode"))
    assert parsed.errors == {}
    s = parsed.settings
    assert s.substrate == PLATFORM and s.on_substrate()
    assert s.make_substrate() == cli.substrate_spec(PLATFORM) == liftoff.Substrate.compliant(m_s=1.178, k_s=5800.0)
    assert s.make_robot().substrate == s.make_substrate()
    assert compute.default_values()["substrate"] == "rigid"
    assert not compute.parse(compute.default_values()).settings.on_substrate()


@pytest.mark.parametrize("text", ["sand", "compliant:m_s=1.178", "compliant:m_s=-1,k_s=5800", "granular:k_g=x", ""])
def test_a_bad_ground_gets_the_parsers_own_message(text):
    parsed = compute.parse(defaults(substrate=text, method="cvode"))
    assert parsed.settings is None
    with pytest.raises(argparse.ArgumentTypeError) as parser:
        cli.substrate_spec(text)
    assert parsed.errors == {"substrate": str(parser.value)}
    assert "substrate" in MESSAGE_TARGETS


def test_a_second_restitution_on_the_ground_gets_the_apis_message():
    parsed = compute.parse(defaults(substrate="rigid:e=0.5"))  # the e box says 0.8
    with pytest.raises(ValueError) as api:
        liftoff.Robot(e=0.8, substrate=liftoff.Substrate.rigid(e=0.5))
    assert parsed.errors == {"substrate": str(api.value)}
    agreed = compute.parse(defaults(substrate="rigid:e=0.5", e="0.5")).settings  # rigid: exact still works
    assert agreed.method == "exact" and agreed.make_robot().e == 0.5


@pytest.mark.parametrize("text", [PLATFORM, "granular", "granular:m_f=0.05"])
def test_exact_on_a_substrate_is_one_message_on_the_method(text):
    parsed = compute.parse(defaults(substrate=text))
    kind = text.partition(":")[0]
    assert parsed.settings is None
    assert parsed.errors == {"method": f"method = exact: the exact method has no closed forms on a {kind} "
                                       "substrate; use cvode"}


def test_the_map_on_a_platform_is_liftoff_sweep_on_it():
    s = compute.parse(defaults(substrate=PLATFORM, method="cvode", frequency_count="4", phase_count="3")).settings
    data = compute.compute_map(s)
    platform = liftoff.Substrate.compliant(m_s=1.178, k_s=5800.0)
    expected = liftoff.sweep(s.frequency, s.phase, robot=liftoff.Robot(), substrate=platform, method="cvode",
                             progress=False)
    pd.testing.assert_frame_equal(data.frame, expected)
    np.testing.assert_array_equal(data.height_mm, expected["h_max"].to_numpy().reshape(4, 3).T * 1e3)
    rigid = liftoff.sweep(s.frequency, s.phase, method="cvode", progress=False)
    assert not np.array_equal(expected["h_max"].to_numpy(), rigid["h_max"].to_numpy())  # the platform matters


def test_the_case_on_a_platform_is_liftoff_simulate_on_it():
    s = compute.parse(defaults(substrate=PLATFORM, method="cvode")).settings
    case = compute.case_data(s, 10.0, 1.0)
    one = liftoff.simulate(10.0, 1.0, method="cvode", trajectory=True,
                           robot=liftoff.Robot(substrate=liftoff.Substrate.compliant(m_s=1.178, k_s=5800.0)))
    shown = {attribute: value for attribute, _, _, value, _ in case.numbers}
    assert shown["h_max"] == one.h_max and shown["z_max"] == one.z_max > 0
    pd.testing.assert_frame_equal(case.trajectory, one.trajectory.to_pandas())
    assert "y_s" in case.trajectory.columns
    rigid = compute.case_data(compute.parse(compute.default_values()).settings, 10.0, 1.0)
    assert "z_max" not in {attribute for attribute, *_ in rigid.numbers}  # always 0 on rigid ground


def test_the_command_on_a_platform_reproduces_the_map(tmp_path):
    s = compute.parse(defaults(substrate=PLATFORM, method="cvode", frequency_count="4", phase_count="3")).settings
    command = compute.sweep_command(s, out=str(tmp_path / "map.csv"))
    assert f" --substrate {PLATFORM} --method cvode " in command
    assert "--substrate" not in compute.sweep_command(compute.parse(compute.default_values()).settings)
    assert cli.main(shlex.split(command)[1:] + ["--quiet"]) == 0
    written = pd.read_csv(tmp_path / "map.csv", index_col="case")
    shown = pd.read_csv(io.BytesIO(compute.table_bytes(compute.compute_map(s).frame, "csv")), index_col="case")
    pd.testing.assert_frame_equal(written, shown)


def test_the_python_snippet_reproduces_a_map_on_a_substrate():
    s = compute.parse(defaults(substrate="granular:m_f=0.05,e=0.6", e="0.6", method="cvode", frequency_count="4",
                               phase_count="3")).settings
    snippet = compute.python_snippet(s)
    assert "substrate=liftoff.Substrate.granular(" in snippet and "e=0.6)" in snippet
    scope: dict = {}
    exec(snippet, scope)
    pd.testing.assert_frame_equal(scope["df"], compute.compute_map(s).frame)
    # The robot keeps the contact's e as its own; its substrate carries none.
    assert scope["robot"].substrate == cli.substrate_spec("granular:m_f=0.05") and scope["robot"].e == 0.6


def test_the_store_keeps_the_ground():
    s = compute.parse(defaults(substrate=PLATFORM, method="cvode", frequency_count="4", phase_count="3")).settings
    again = compute.Settings.from_store(json.loads(json.dumps(s.to_store())))  # through JSON, as a dcc.Store
    assert again.substrate == PLATFORM and again.make_substrate() == s.make_substrate()
    assert again.robot == s.robot and repr(again.make_robot()) == repr(s.make_robot())  # Robot has no ==
    np.testing.assert_array_equal(again.frequency, s.frequency)
    assert compute.sweep_command(again) == compute.sweep_command(s)


def test_the_page_shows_the_ground_message_and_keeps_the_map():
    update = _callback(create_app(), "map.figure")
    values = defaults(substrate="granular")  # the method is still exact
    answer = update(*[values[i] for i in INPUT_IDS], None)
    messages = dict(zip(MESSAGE_TARGETS, answer[6:]))
    assert messages["method"].startswith("method = exact: the exact method has no closed forms on a granular")
    assert all(a is dash.no_update for a in answer[:5])
    values = defaults(substrate=PLATFORM, method="cvode", frequency_count="4", phase_count="3")
    answer = update(*[values[i] for i in INPUT_IDS], None)
    assert answer[6:] == [""] * len(MESSAGE_TARGETS)
    assert f"--substrate {PLATFORM}" in answer[3]  # the command shown on the page
