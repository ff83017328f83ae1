"""The liftoff command line: paper, simulate, sweep, amin, showcase; errors exit 2 with a message."""

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import liftoff
from liftoff import cli
from liftoff.report import FIGURES, TABLES


def run(argv: list[str]) -> int:
    return cli.main([str(a) for a in argv])


def usage_error(argv: list[str], capsys) -> str:
    """The one-line message of a command that must exit with status 2."""
    with pytest.raises(SystemExit) as exit_info:
        run(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err.strip().splitlines()[-1]


def test_paper_quick_writes_every_file_and_computes_the_claims(tmp_path, capsys):
    out = tmp_path / "paper"
    assert run(["paper", "--quick", "--quiet", "--out", out]) == 0
    for name in list(FIGURES) + list(TABLES) + ["report.md"]:
        assert (out / name).stat().st_size > 0, name
    grid = pd.read_parquet(out / "sweep.parquet")
    assert len(grid) > 0 and {"h_max", "mode", "status"} <= set(grid.columns)
    report = (out / "report.md").read_text(encoding="utf-8")
    rows = [line for line in report.splitlines() if re.match(r"^\| \d+ \|", line)]
    assert len(rows) >= 15
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split(" | ")]
        assert len(cells) == 5, row
        number, claim, computed, holds, criterion = cells
        assert claim and criterion
        assert re.search(r"\d", computed), row  # a number was computed
        assert holds in ("yes", "no"), row
    method = re.search(r"method: \*\*(\w+)\*\*", report).group(1)
    assert method in ("exact", "cvode")
    assert re.search(r"wall time: \*\*[\d.]+ s\*\*", report)
    for name in FIGURES:
        assert f"![{name}]({name})" in report
    assert "claims hold" in capsys.readouterr().out


def test_simulate_prints_json_with_null_for_nan(capsys):
    assert run(["simulate", "--frequency", "2", "--phase", "0", "--amplitude", "0.0005"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["mode"] == "none" and record["t_liftoff"] is None and record["h_max"] == 0
    assert run(["simulate", "--frequency", "0.72*f0", "--phase", "pi/2"]) == 0
    record = json.loads(capsys.readouterr().out)
    one = liftoff.simulate(0.72 * liftoff.natural_frequency(), math.pi / 2)
    assert record["h_max"] == one.h_max and record["mode"] == "stutter"


def test_simulate_plot(tmp_path, capsys):
    path = tmp_path / "case.png"
    assert run(["simulate", "--frequency", "8", "--phase", "1.5708", "--plot", path]) == 0
    assert path.stat().st_size > 1000
    assert json.loads(capsys.readouterr().out)["n_flights"] >= 1


def test_sweep_round_trip_through_parquet_and_csv(tmp_path):
    path = tmp_path / "grid.parquet"
    assert run(["sweep", "--frequency", "4:20:5", "--phase", "0,pi/2,3", "--amplitude", "0.003,0.004",
                "--out", path, "--quiet"]) == 0
    expected = liftoff.sweep(np.linspace(4, 20, 5), [0.0, math.pi / 2, 3.0], amplitude=[0.003, 0.004],
                             progress=False)
    pd.testing.assert_frame_equal(pd.read_parquet(path), expected)
    csv = tmp_path / "grid.csv"
    assert run(["sweep", "--frequency", "8", "--phase", "0:3:4", "--out", csv, "--quiet"]) == 0
    table = pd.read_csv(csv, index_col="case")
    expected = liftoff.sweep(8.0, np.linspace(0, 3, 4), progress=False)
    np.testing.assert_array_equal(table["h_max"].to_numpy(), expected["h_max"].to_numpy())
    assert list(table["mode"]) == list(expected["mode"].astype(str))


def test_amin(tmp_path, capsys):
    path = tmp_path / "amin.parquet"
    assert run(["amin", "--frequency", "8,12", "--phase", "0", "--cycles", "1", "--out", path, "--quiet"]) == 0
    expected = liftoff.min_amplitude([8.0, 12.0], [0.0], 1, progress=False)
    pd.testing.assert_frame_equal(pd.read_parquet(path), expected)
    assert run(["amin", "--frequency", "10", "--phase", "0", "--quiet"]) == 0
    assert capsys.readouterr().out.startswith("frequency,phase,cycles,amplitude_min")


@pytest.mark.parametrize(
    "argv, names",
    [
        (["simulate", "--frequency", "abc", "--phase", "0"], "--frequency"),
        (["simulate", "--frequency", "-3", "--phase", "0"], "frequency"),
        (["simulate", "--frequency", "8", "--phase", "0", "--amplitude", "-1"], "amplitude"),
        (["simulate", "--frequency", "8", "--phase", "0", "--method", "rk4"], "--method"),
        (["simulate", "--phase", "0"], "--frequency"),
        (["sweep", "--frequency", "1:2", "--phase", "0", "--out", "x.parquet"], "--frequency"),
        (["sweep", "--frequency", "1:2:0", "--phase", "0", "--out", "x.parquet"], "--frequency"),
        (["sweep", "--frequency", "8", "--phase", "0", "--out", "x.txt"], "--out"),
        (["sweep", "--frequency", "8", "--phase", "0", "--threads", "-1", "--out", "x.csv"], "--threads"),
        (["sweep", "--frequency", "8", "--phase", "0", "--cycles", "0", "--out", "x.csv"], "cycles"),
        (["amin", "--frequency", "8", "--phase", "nan"], "--phase"),
        (["paper"], "--out"),
        ([], "COMMAND"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(argv, names, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    message = usage_error(argv, capsys)
    assert message.startswith("liftoff") and "error:" in message
    assert names in message, message


def test_console_script_error_has_no_traceback():
    # timeout: a hang guard only (the command exits in about 1 s; 60 s is over 10 x that).
    done = subprocess.run([sys.executable, "-m", "liftoff", "simulate", "--frequency", "0", "--phase", "0"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    errors = [line for line in done.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and errors[0].startswith("liftoff simulate: error:") and "frequency" in errors[0]


@pytest.mark.parametrize("command", ["paper", "simulate", "sweep", "amin", "showcase"])
def test_help(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        run([command, "--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: liftoff " + command) and "--quick" not in out


def test_showcase_still_runs(capsys):
    assert run(["showcase"]) == 0
    out = capsys.readouterr().out
    assert "stutter jump" in out and "single jump" in out


def test_value_parsing():
    np.testing.assert_array_equal(cli.values("1:2:3"), [1.0, 1.5, 2.0])
    np.testing.assert_array_equal(cli.values("1, 2,3"), [1.0, 2.0, 3.0])
    assert cli.values("3*pi/2")[0] == pytest.approx(1.5 * math.pi)
    assert cli.number("0.72*f0") == pytest.approx(0.72 * liftoff.natural_frequency())
    with pytest.raises(Exception):
        cli.number("__import__('os')")


def test_paper_with_cvode_reports_its_tolerances(tmp_path, capsys):
    assert run(["paper", "--quick", "--quiet", "--method", "cvode", "--out", tmp_path]) == 0
    report = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert "method: **cvode** (rtol = 1e-10, atol = 1e-12)" in report


# Every numeric option of every subcommand, with the values each must refuse.
_BASE = {
    "simulate": ["simulate", "--frequency", "8", "--phase", "0"],
    "sweep": ["sweep", "--frequency", "8", "--phase", "0", "--out", "x.csv"],
    "amin": ["amin", "--frequency", "8", "--phase", "0", "--quiet"],
}
_OPTIONS = {
    "simulate": {"--frequency": "positive", "--phase": "finite", "--amplitude": "nonnegative",
                 "--cycles": "positive", "--rtol": "positive", "--atol": "positive"},
    "sweep": {"--frequency": "positive", "--phase": "finite", "--amplitude": "nonnegative",
              "--cycles": "positive", "--rtol": "positive", "--atol": "positive"},
    "amin": {"--frequency": "positive", "--phase": "finite", "--cycles": "positive", "--resolution": "positive",
             "--amplitude-max": "positive", "--rtol": "positive", "--atol": "positive"},
}
_BAD = {
    "finite": ["nan", "inf", "-inf", "abc"],
    "nonnegative": ["nan", "inf", "-inf", "-1", "abc"],
    "positive": ["nan", "inf", "-inf", "0", "-1", "abc"],
}
_TABLE = [
    (command, option, value)
    for command, options in _OPTIONS.items()
    for option, kind in options.items()
    for value in _BAD[kind]
]


def _replace(argv: list[str], option: str, value: str) -> list[str]:
    argv = list(argv)
    if option in argv:
        argv[argv.index(option) + 1] = value
    else:
        argv += [option, value]
    return argv


@pytest.mark.parametrize("command, option, value", _TABLE)
def test_every_numeric_option_refuses_bad_values(command, option, value, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    message = usage_error(_replace(_BASE[command], option, value), capsys)
    # The message names the option (or the core's parameter name, which is the option's stem).
    assert option in message or option.lstrip("-").replace("-", "_") in message, message
    assert not any(tmp_path.iterdir()), "a refused command must write nothing"


@pytest.mark.parametrize("command", ["sweep", "amin"])
@pytest.mark.parametrize("value", ["-1", "abc", "1.5", "nan"])
def test_threads_must_be_a_nonnegative_integer(command, value, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    message = usage_error(_replace(_BASE[command], "--threads", value), capsys)
    assert "threads" in message, message


def test_a_closed_pipe_ends_quietly():
    # `liftoff showcase | head -1`: the reader leaves after one line; no BrokenPipeError traceback.
    # timeout: a hang guard only (the command exits in about 2 s; 60 s is over 10 x that).
    done = subprocess.run(f"{sys.executable} -m liftoff showcase | head -c 1", shell=True, capture_output=True,
                          text=True, timeout=60)
    assert "Traceback" not in done.stderr and "BrokenPipeError" not in done.stderr, done.stderr
