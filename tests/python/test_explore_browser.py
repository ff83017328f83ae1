"""liftoff explore in a real browser: Debian's Chromium, headless, driven by Playwright.

A module-scoped fixture starts ``python -m liftoff explore --port 0`` (a free port, printed on
stdout) and always stops it with Ctrl-C (SIGINT), then kills it if it lingers; each test gets
a fresh page whose console must stay free of errors. The map is read back from the page's
Plotly figure and compared with liftoff.sweep on the same grid, exactly; the selected case's
numbers with liftoff.simulate. A screenshot and the measured update times are written under
build/explore/ (not committed).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import queue
import shlex
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from playwright.sync_api import Error as PlaywrightError
from playwright.sync_api import sync_playwright

import liftoff
from liftoff import cli

CHROMIUM = "/usr/bin/chromium"  # Debian's package: `playwright install` cannot download browsers here
ARTIFACTS = Path(__file__).resolve().parents[2] / "build" / "explore"
# The server starts in about 2 s on this machine: 60 s is the hang guard (30x), not an expectation.
START_TIMEOUT_S = 60
# A map update takes well under a second; 30 s guards against a hung page, not a slow one.
UPDATE_TIMEOUT_MS = 30_000

F = np.linspace(2.0, 30.0, 112)  # the page's default grid: f from 2 to 30 Hz, 112 values ...
PHI = np.linspace(0.0, 2 * math.pi * 59 / 60, 60)  # ... and phi from 0 to 2 pi 59/60, 60 values


def expected_map(robot: liftoff.Robot | None = None, frequency=F, phase=PHI, amplitude=0.004, cycles=1.0,
                 method="exact"):
    """What the page must show: h_max [mm] as (phase, frequency), f/f0, phase, from liftoff.sweep."""
    robot = robot or liftoff.Robot()
    df = liftoff.sweep(frequency, phase, amplitude=amplitude, cycles=cycles, robot=robot, method=method,
                       progress=False)
    z = df["h_max"].to_numpy().reshape(len(frequency), len(phase)).T * 1e3
    return {"x": (np.asarray(frequency) / robot.f0).tolist(), "y": np.asarray(phase).tolist(), "z": z.tolist()}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """The explore server on a free port; yields its URL; stopped with SIGINT at the end."""
    log_path = tmp_path_factory.mktemp("explore") / "server.log"
    log = open(log_path, "w", encoding="utf-8")
    process = subprocess.Popen([sys.executable, "-m", "liftoff", "explore", "--port", "0"],
                               stdout=subprocess.PIPE, stderr=log, text=True,
                               env=dict(os.environ, PYTHONUNBUFFERED="1"))
    lines: queue.Queue = queue.Queue()
    reader = threading.Thread(target=lambda: [lines.put(line) for line in process.stdout], daemon=True)
    reader.start()
    try:
        deadline = time.monotonic() + START_TIMEOUT_S
        url = None
        while url is None:
            try:
                line = lines.get(timeout=max(0.1, deadline - time.monotonic()))
            except queue.Empty:
                pytest.fail(f"liftoff explore printed no URL within {START_TIMEOUT_S} s: {log_path.read_text()}")
            if "http://" in line:
                url = line.split()[2]
        yield url
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        reader.join(timeout=5)
        process.stdout.close()
        log.close()
    output = log_path.read_text(encoding="utf-8")
    assert "Traceback" not in output, output  # no callback failed on the server either
    assert process.returncode == 0, (process.returncode, output)


@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, headless=True)
        try:
            yield browser
        finally:
            browser.close()


@pytest.fixture
def page(browser, server):
    """A fresh page at the first map; fails the test on any console error or page exception."""
    context = browser.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    context.grant_permissions(["clipboard-read", "clipboard-write"])
    page = context.new_page()
    errors: list[str] = []
    page.on("console", lambda message: errors.append(message.text) if message.type == "error" else None)
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(server)
    page.wait_for_selector("#case-table", timeout=UPDATE_TIMEOUT_MS)  # the first map's highest jump, and
    page.wait_for_function("""() => {  // the map drawn (Plotly loads on its own, and may come later)
        const gd = document.querySelector('#map .js-plotly-plot');
        return !!gd && !!gd._fullData && gd._fullData.length > 0 && !!gd._fullData[0].z && gd._fullData[0].z.length > 0;
    }""", timeout=UPDATE_TIMEOUT_MS)
    try:
        yield page
        assert errors == [], errors
        assert "Traceback" not in page.inner_text("body")
    finally:
        context.close()


def map_data(page) -> dict:
    """The heat map's x, y and z as Plotly holds them in the page."""
    return page.evaluate("""() => {
        const trace = document.querySelector('#map .js-plotly-plot')._fullData[0];
        return {x: Array.from(trace.x), y: Array.from(trace.y), z: Array.from(trace.z, row => Array.from(row))};
    }""")


def wait_for_map(page, expected: dict) -> None:
    """Waits until the page's map equals `expected` exactly; on a time-out, shows how it differs."""
    try:
        page.wait_for_function("""(expected) => {
            const gd = document.querySelector('#map .js-plotly-plot');
            if (!gd || !gd._fullData || !gd._fullData[0] || !gd._fullData[0].z) return false;
            const t = gd._fullData[0];
            const same = (a, b) => a.length === b.length && Array.from(a).every((v, i) => v === b[i]);
            return same(t.x, expected.x) && same(t.y, expected.y) && t.z.length === expected.z.length
                && Array.from(t.z).every((row, i) => same(row, expected.z[i]));
        }""", arg=expected, timeout=UPDATE_TIMEOUT_MS)
    except PlaywrightError:
        shown = map_data(page)
        assert shown["x"] == expected["x"]
        assert shown["y"] == expected["y"]
        np.testing.assert_array_equal(np.array(shown["z"]), np.array(expected["z"]))
        raise


def cell_position(page, x: float, y: float) -> tuple[float, float]:
    """The page coordinates of the map point (x = f/f0, y = phase)."""
    return tuple(page.evaluate("""([x, y]) => {
        const gd = document.querySelector('#map .js-plotly-plot');
        const xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis, box = gd.getBoundingClientRect();
        return [box.left + xa._offset + xa.l2p(x), box.top + ya._offset + ya.l2p(y)];
    }""", [x, y]))


def point_at(page, x: float, y: float) -> tuple[float, float]:
    """Moves the mouse onto the map point (x = f/f0, y = phase); waits until Plotly hovers that cell.

    A click needs it: Plotly reports a click on the point it last hovered, and its hover lags
    the mouse by a frame or more.
    """
    px, py = cell_position(page, x, y)
    page.mouse.move(px - 15, py)
    page.mouse.move(px, py, steps=3)
    page.wait_for_function("""(x) => {
        const hover = document.querySelector('#map .js-plotly-plot')._hoverdata;
        return !!hover && hover.length > 0 && hover[0].curveNumber === 0 && hover[0].x === x;
    }""", arg=x, timeout=UPDATE_TIMEOUT_MS)
    return px, py


def case_value(page, field: str) -> str:
    return page.get_attribute(f'#case-table td[data-field="{field}"]', "data-value")


def update_ms(page) -> float:
    return float(page.get_attribute("#timing > span", "data-update-ms"))


def test_the_first_map_is_liftoff_sweep_of_the_papers_grid(page):
    wait_for_map(page, expected_map())
    assert page.inner_text("#optima").count("optimum") == 2  # the stutter and the single optimum
    command = page.inner_text("#command")
    assert command.startswith("liftoff sweep --frequency 2:30:112 --phase '0:2*pi*59/60:60'")


def test_a_slider_moved_with_the_keyboard_redraws_the_map_as_liftoff_sweep(page):
    wait_for_map(page, expected_map())
    thumb = page.locator("#k-slider [role=slider]")
    thumb.focus()
    thumb.press("ArrowRight")
    thumb.press("ArrowRight")  # k: 5800 -> 6000 N/m, one step of 100 each
    page.wait_for_function("() => document.getElementById('k').value === '6000'", timeout=UPDATE_TIMEOUT_MS)
    wait_for_map(page, expected_map(liftoff.Robot(k=6000.0)))
    # The command line cannot set the robot: the page says so and gives Python that can.
    assert "k=6000.0" in page.inner_text("#command")


def test_the_map_follows_a_slider_while_it_is_dragged(page):
    wait_for_map(page, expected_map())
    box = page.locator("#A-slider [role=slider]").bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] / 2 - 25, box["y"] + box["height"] / 2, steps=5)
    # Still held: updatemode="drag" has sent the value, and the map has followed it.
    page.wait_for_function("() => document.getElementById('A').value !== '4'", timeout=UPDATE_TIMEOUT_MS)
    amplitude_mm = float(page.input_value("#A"))
    assert 0 < amplitude_mm < 4
    wait_for_map(page, expected_map(amplitude=amplitude_mm / 1000))
    page.mouse.up()


def test_twenty_slider_moves_each_redraw_the_right_map_and_the_times_are_recorded(page):
    """The 300 ms target is measured and written to build/explore/timings.json, not asserted: the
    callback's time on the server, the page's own request-to-redrawn-map time (#draw-ms), and
    the key press to the map the test reads back."""
    thumb = page.locator("#zeta-slider [role=slider]")
    thumb.focus()
    server_ms, drawn_ms, seen_ms = [], [], []
    for step in range(1, 21):
        zeta = round(0.01 + 0.005 * step, 3)
        expected = expected_map(liftoff.Robot(zeta=zeta))
        page.evaluate("() => { document.getElementById('draw-ms').dataset.ms = ''; }")
        start = time.perf_counter()
        thumb.press("ArrowRight")
        page.wait_for_function(f"() => Number(document.getElementById('zeta').value) === {zeta}",
                               timeout=UPDATE_TIMEOUT_MS)
        wait_for_map(page, expected)
        seen_ms.append((time.perf_counter() - start) * 1e3)
        page.wait_for_function("() => document.getElementById('draw-ms').dataset.ms !== ''", timeout=UPDATE_TIMEOUT_MS)
        drawn_ms.append(float(page.get_attribute("#draw-ms", "data-ms")))
        server_ms.append(update_ms(page))
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    summary = {"moves": len(server_ms), "grid": "112 x 60", "method": "exact",
               "callback_ms": {"median": statistics.median(server_ms), "max": max(server_ms), "all": server_ms},
               "request_to_redrawn_map_ms": {"median": statistics.median(drawn_ms), "max": max(drawn_ms),
                                             "all": drawn_ms},
               "key_to_redrawn_map_ms": {"median": statistics.median(seen_ms), "max": max(seen_ms), "all": seen_ms}}
    (ARTIFACTS / "timings.json").write_text(json.dumps(summary, indent=2))
    print(f"\nexplore: callback median {statistics.median(server_ms):.0f} ms, max {max(server_ms):.0f} ms; "
          f"request to redrawn map median {statistics.median(drawn_ms):.0f} ms, max {max(drawn_ms):.0f} ms; "
          f"key press to redrawn map (as the test sees it) median {statistics.median(seen_ms):.0f} ms, "
          f"max {max(seen_ms):.0f} ms")


def test_clicking_a_cell_shows_that_jump_as_liftoff_simulate(page):
    i, j = 15, 30  # phi = pi/2, f = 9.6 Hz (f/f0 = 0.86): a stutter jump, 6 cells from the optimum's marker
    f0 = liftoff.natural_frequency()
    page.mouse.click(*point_at(page, F[j] / f0, PHI[i]))
    page.wait_for_function(f"() => document.querySelector('#case-table td[data-field=\"frequency\"]')"
                           f".dataset.value === '{float(F[j])!r}'", timeout=UPDATE_TIMEOUT_MS)
    assert float(case_value(page, "phase")) == PHI[i]
    one = liftoff.simulate(F[j], PHI[i], method="exact", trajectory=True)
    assert float(case_value(page, "h_max")) == one.h_max
    assert case_value(page, "mode") == one.mode == "stutter"
    assert float(case_value(page, "t_liftoff")) == one.t_liftoff
    assert float(case_value(page, "peak_power")) == one.peak_power
    assert int(case_value(page, "n_flights")) == one.n_flights
    shown = page.inner_text("#case-table")
    assert f"{one.h_max * 1e3:.4g}" in shown and "stutter" in shown
    # The trajectory panel draws that case's x(t) [mm], with one shaded band per flight.
    traces = page.evaluate("""() => {
        const gd = document.querySelector('#case .js-plotly-plot');
        return {t: Array.from(gd._fullData[0].x), x: Array.from(gd._fullData[0].y),
                bands: gd._fullLayout.shapes.filter(s => s.type === 'rect').length};
    }""")
    trajectory = one.trajectory.to_pandas()
    assert traces["t"] == trajectory["t"].tolist()
    assert traces["x"] == (trajectory["x"].to_numpy() * 1e3).tolist()
    assert traces["bands"] == len(one.flights) == 2
    # The selection is outlined on the map.
    outline = page.evaluate("() => document.querySelector('#map .js-plotly-plot')._fullLayout.shapes[2]")
    assert outline["visible"] and outline["x0"] < F[j] / f0 < outline["x1"] and outline["y0"] < PHI[i] < outline["y1"]
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "explore.png"), full_page=True)


def test_hovering_shows_the_case_under_the_mouse_in_hover_mode(page):
    f0 = liftoff.natural_frequency()
    page.click("#select-mode label:has-text('on hover')")
    i, j = 45, 70  # phi = 3 pi/2, f = 19.7 Hz: a single jump
    point_at(page, F[j] / f0, PHI[i])
    page.wait_for_function(f"() => document.querySelector('#case-table td[data-field=\"frequency\"]')"
                           f".dataset.value === '{float(F[j])!r}'", timeout=UPDATE_TIMEOUT_MS)
    one = liftoff.simulate(F[j], PHI[i], method="exact")
    assert float(case_value(page, "h_max")) == one.h_max and case_value(page, "mode") == "single"


def test_a_bad_value_shows_the_apis_message_next_to_its_control_and_keeps_the_map(page):
    before = expected_map()
    wait_for_map(page, before)
    page.fill("#k", "-5")
    page.wait_for_selector("#k-msg:has-text('k = -5: must be positive')", timeout=UPDATE_TIMEOUT_MS)
    with pytest.raises(ValueError) as api:
        liftoff.Robot(k=-5.0)
    assert page.inner_text("#k-msg") == str(api.value)
    assert page.inner_text("#page-msg").startswith("The map shows the last valid values")
    assert map_data(page)["z"] == before["z"]  # the page never goes blank
    page.fill("#frequency_stop", "1")  # an empty range: from 2 to 1 Hz
    page.wait_for_selector("#frequency-msg:has-text('empty range')", timeout=UPDATE_TIMEOUT_MS)
    page.fill("#A", "-1")  # the sweep's own check, in the API's words
    page.fill("#k", "5800")
    page.fill("#frequency_stop", "30")
    page.wait_for_selector("#A-msg:has-text('amplitude[0] = -0.001: must be non-negative')",
                           timeout=UPDATE_TIMEOUT_MS)
    assert page.inner_text("#k-msg") == "" and page.inner_text("#frequency-msg") == ""
    page.fill("#A", "3")
    wait_for_map(page, expected_map(amplitude=0.003))
    assert page.inner_text("#A-msg") == "" and page.inner_text("#page-msg") == ""


def test_download_gives_the_map_as_csv_and_the_command_reproduces_it(page, tmp_path):
    page.fill("#N", "1.5")
    page.fill("#phase_count", "12")
    phase = np.linspace(0.0, 2 * math.pi * 59 / 60, 12)
    wait_for_map(page, expected_map(phase=phase, cycles=1.5))
    page.click("#download-format label:has-text('CSV')")
    with page.expect_download(timeout=UPDATE_TIMEOUT_MS) as info:
        page.click("#download-button")
    path = tmp_path / info.value.suggested_filename
    info.value.save_as(path)
    assert path.name == "liftoff-map.csv"
    shown = pd.read_csv(path, index_col="case")
    expected = liftoff.sweep(F, phase, cycles=1.5, method="exact", progress=False)
    assert len(shown) == len(expected) == 112 * 12
    np.testing.assert_array_equal(shown["h_max"].to_numpy(), expected["h_max"].to_numpy())
    assert shown["mode"].tolist() == expected["mode"].astype(str).tolist()
    # "Copy the command": the clipboard gets the liftoff sweep line, which computes the same table.
    page.click("#command-copy")
    command = page.evaluate("() => navigator.clipboard.readText()")
    assert command == page.inner_text("#command")
    argv = shlex.split(command)
    assert argv[:2] == ["liftoff", "sweep"]
    out = tmp_path / "map.csv"
    assert cli.main(argv[1:argv.index("--out")] + ["--out", str(out), "--quiet"]) == 0
    again = pd.read_csv(out, index_col="case")
    pd.testing.assert_frame_equal(again, shown)


def test_a_typed_ground_redraws_the_map_as_liftoff_sweep_on_it(page):
    page.fill("#frequency_count", "4")  # a small grid: a map on a platform runs cvode
    page.fill("#phase_count", "3")
    frequency, phase = np.linspace(2.0, 30.0, 4), np.linspace(0.0, 2 * math.pi * 59 / 60, 3)
    rigid = expected_map(frequency=frequency, phase=phase)
    wait_for_map(page, rigid)
    page.fill("#substrate", "compliant:m_s=1.178,k_s=5800")
    page.press("#substrate", "Enter")  # the box applies on Enter (debounce), not on each key
    page.wait_for_selector("#method-msg:has-text('the exact method has no closed forms on a compliant substrate')",
                           timeout=UPDATE_TIMEOUT_MS)
    assert page.inner_text("#substrate-msg") == ""
    assert map_data(page)["z"] == rigid["z"]  # exact refused: the map keeps its last state
    page.click("#method label:has-text('cvode')")
    platform = liftoff.Robot(substrate=liftoff.Substrate.compliant(m_s=1.178, k_s=5800.0))
    wait_for_map(page, expected_map(platform, frequency=frequency, phase=phase, method="cvode"))
    assert page.inner_text("#method-msg") == "" and page.inner_text("#page-msg") == ""
    assert " --substrate compliant:m_s=1.178,k_s=5800 --method cvode " in page.inner_text("#command")
    # The selected jump follows the new map: the same cell, simulated on the platform.
    page.wait_for_selector('#case-table td[data-field="z_max"]', timeout=UPDATE_TIMEOUT_MS)
    f, phi = float(case_value(page, "frequency")), float(case_value(page, "phase"))
    one = liftoff.simulate(f, phi, robot=platform, method="cvode", trajectory=True)  # as the page runs it
    assert float(case_value(page, "h_max")) == one.h_max and float(case_value(page, "z_max")) == one.z_max
    page.fill("#substrate", "compliant:m_s=1.178")
    page.press("#substrate", "Enter")
    with pytest.raises(argparse.ArgumentTypeError) as parser:
        cli.substrate_spec("compliant:m_s=1.178")
    page.wait_for_selector("#substrate-msg:has-text('needs k_s')", timeout=UPDATE_TIMEOUT_MS)
    assert page.inner_text("#substrate-msg") == str(parser.value)
