"""Sweeps that lose nothing: `liftoff sweep --out X.parquet` writes atomic part files; --resume goes on."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import liftoff
from liftoff import cli
from liftoff.store import MANIFEST, IncompleteSweep, read_manifest, read_sweep, write_sweep

FLOATS = ("frequency", "phase", "amplitude", "cycles", "h_max", "t_first_liftoff", "t_liftoff", "v_takeoff",
          "flight_time", "h_tof", "peak_power", "peak_power_lab", "work", "t_end")


def assert_identical(table: pd.DataFrame, expected: pd.DataFrame) -> None:
    """Same rows in the same order, same columns and dtypes, and bit-identical floats."""
    pd.testing.assert_frame_equal(table, expected, check_exact=True)
    assert table.index.is_unique and np.array_equal(table.index.to_numpy(), np.arange(len(expected)))
    for name in FLOATS:
        assert np.array_equal(table[name].to_numpy().view(np.int64), expected[name].to_numpy().view(np.int64)), name


def parts(path: Path) -> list:
    return sorted(p.name for p in path.iterdir() if p.name.startswith("part-"))


def sweep_cli(argv: list) -> list:
    return ["sweep", *[str(a) for a in argv], "--quiet"]


# (a) a run killed with SIGKILL part-way, then resumed, equals a clean run.

KILL_GRID = ["--frequency", "4:20:200", "--phase", "0:6.2:100", "--method", "cvode"]  # 20 000 cases, ~3 s on 1 thread


def test_sigkill_part_way_then_resume_equals_a_clean_run(tmp_path):
    out = tmp_path / "grid.parquet"
    command = [sys.executable, "-m", "liftoff", "sweep", *KILL_GRID, "--out", str(out), "--chunk", "500", "--quiet"]
    process = subprocess.Popen(command + ["--threads", "1"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        # Guards against a hang only: 5 parts take about 0.4 s, so 30 s is over 50 x that.
        deadline = time.monotonic() + 30
        while (not out.is_dir() or len(parts(out)) < 5) and process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.005)
        assert process.poll() is None, "the sweep finished (or failed) before it could be killed: " + \
            process.stderr.read().decode()
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=10)  # a hang guard: a killed process is reaped in milliseconds
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        process.stderr.close()
    assert process.returncode == -signal.SIGKILL
    written = parts(out)
    assert 5 <= len(written) < 40, written
    with pytest.raises(IncompleteSweep, match="incomplete sweep"):
        read_sweep(out)
    partial = read_sweep(out, allow_partial=True)
    assert not partial.attrs["complete"] and 0 < len(partial) < 20_000 and partial.index.is_monotonic_increasing

    # Hang guards, as below: the rest of the sweep takes about 3 s, 60 s is 20 x that.
    done = subprocess.run(command + ["--resume"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "kept" in done.stderr
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")], "a temporary file was left"
    assert len(parts(out)) == 40

    expected = liftoff.sweep(np.linspace(4, 20, 200), np.linspace(0, 6.2, 100), method="cvode", progress=False)
    assert_identical(read_sweep(out), expected)
    assert_identical(pd.read_parquet(out), expected)


# (b) a half-written, corrupt, foreign or leftover part is never read as complete: resume redoes it.

SMALL = ["--frequency", "4:20:12", "--phase", "0:6:10", "--amplitude", "0.003,0.004"]  # 240 cases


def small_expected() -> pd.DataFrame:
    return liftoff.sweep(np.linspace(4, 20, 12), np.linspace(0, 6, 10), amplitude=[0.003, 0.004], progress=False)


def test_broken_parts_are_redone_and_complete_ones_kept(tmp_path, capsys):
    out = tmp_path / "grid.parquet"
    assert cli.main(sweep_cli(SMALL + ["--out", out, "--chunk", "40"])) == 0
    names = parts(out)
    assert names == [f"part-{i:05d}.parquet" for i in range(6)]
    files = [out / name for name in names]
    # 1: truncated (half written), 2: a valid Parquet file of the wrong rows, 3: gone, with a leftover
    # temporary file of its write, 4: empty. Parts 0 and 5 stay as they are.
    data = files[1].read_bytes()
    files[1].write_bytes(data[: len(data) // 2])
    files[2].write_bytes(files[0].read_bytes())
    temp = out / ".part-00003.parquet.tmp-12345"
    temp.write_bytes(files[3].read_bytes()[:100])
    files[3].unlink()
    files[4].write_bytes(b"")
    kept = {i: (files[i].stat().st_ino, files[i].stat().st_mtime_ns) for i in (0, 5)}
    with pytest.raises(IncompleteSweep, match="4 of 6 parts"):
        read_sweep(out)
    assert len(read_sweep(out, allow_partial=True)) == 80

    capsys.readouterr()
    assert cli.main(sweep_cli(SMALL + ["--out", out, "--resume"])) == 0  # the chunk size comes from the manifest
    assert "4 computed, 2 kept, 3 incomplete redone" in capsys.readouterr().err
    assert not temp.exists()
    assert parts(out) == names
    for i, stamp in kept.items():
        assert (files[i].stat().st_ino, files[i].stat().st_mtime_ns) == stamp, f"part {i} was rewritten"
    assert_identical(read_sweep(out), small_expected())

    # Resuming a complete sweep computes nothing.
    assert cli.main(sweep_cli(SMALL + ["--out", out, "--resume"])) == 0
    assert "0 computed, 6 kept" in capsys.readouterr().err


# (c) --resume with another sweep is refused: exit 2, one line, the dataset untouched.


@pytest.mark.parametrize(
    "change, names",
    [
        (["--frequency", "4:20:13"], "frequency"),
        (["--phase", "0:6.1:10"], "phase"),
        (["--method", "exact"], "method"),
        (["--rtol", "1e-8"], "rtol"),
        (["--chunk", "50"], "chunk_size"),
    ],
)
def test_resume_of_another_sweep_is_refused(tmp_path, capsys, change, names):
    out = tmp_path / "grid.parquet"
    assert cli.main(sweep_cli(SMALL + ["--out", out, "--chunk", "40"])) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    argv = SMALL + ["--out", out, "--chunk", "40"]
    for i in range(0, len(change), 2):
        if change[i] in argv:
            argv[argv.index(change[i]) + 1] = change[i + 1]
        else:
            argv += change[i: i + 2]
    capsys.readouterr()
    with pytest.raises(SystemExit) as exit_info:
        cli.main(sweep_cli(argv + ["--resume"]))
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("liftoff sweep: error: --resume:") and "another sweep" in err[-1], err
    assert names in err[-1] and "Traceback" not in "\n".join(err)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_resume_refuses_a_directory_without_manifest_and_csv(tmp_path, capsys):
    folder = tmp_path / "other.parquet"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    for argv in (SMALL + ["--out", folder, "--resume"], SMALL + ["--out", folder],
                 SMALL + ["--out", tmp_path / "x.csv", "--resume"]):
        with pytest.raises(SystemExit) as exit_info:
            cli.main(sweep_cli(argv))
        assert exit_info.value.code == 2
        assert "error:" in capsys.readouterr().err.strip().splitlines()[-1]
    assert (folder / "notes.txt").read_text() == "mine"  # never deleted


def test_subprocess_mismatch_exits_2_with_one_line(tmp_path):
    out = tmp_path / "grid.parquet"
    write_sweep(out, 8.0, [0.0, 1.0], progress=False)
    # timeout: a hang guard only (the command exits in about 1 s; 60 s is over 10 x that).
    done = subprocess.run([sys.executable, "-m", "liftoff", "sweep", "--frequency", "9", "--phase", "0,1",
                           "--out", str(out), "--resume", "--quiet"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    errors = [line for line in done.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and "another sweep" in errors[0] and "frequency" in errors[0]


# (d) read_sweep refuses an incomplete dataset unless asked.


def test_read_sweep_refuses_an_incomplete_dataset(tmp_path):
    out = tmp_path / "grid.parquet"
    report = write_sweep(out, np.linspace(4, 20, 12), np.linspace(0, 6, 10), amplitude=[0.003, 0.004],
                         chunk_size=50, progress=False)
    assert (report.total, report.parts, report.computed) == (240, 5, 5)
    manifest = read_manifest(out)
    assert manifest["total"] == 240 and manifest["chunk_size"] == 50 and manifest["method"] == "auto"
    assert len(manifest["grid"]["frequency"]) == 12 and manifest["version"] == 4
    assert_identical(read_sweep(out), small_expected())
    (out / "part-00002.parquet").unlink()
    with pytest.raises(IncompleteSweep, match="1 of 5 parts.*part-00002.parquet, cases 100 to 149"):
        read_sweep(out)
    partial = read_sweep(out, allow_partial=True)
    assert partial.attrs["complete"] is False
    expected = small_expected()
    kept = expected.index[(expected.index < 100) | (expected.index >= 150)]
    pd.testing.assert_frame_equal(partial, expected.loc[kept], check_index_type=False, check_exact=True)
    (out / MANIFEST).unlink()
    with pytest.raises(ValueError, match="not a liftoff sweep dataset"):
        read_sweep(out)


def test_a_new_run_replaces_an_old_dataset_and_robots_round_trip(tmp_path):
    out = tmp_path / "grid.parquet"
    write_sweep(out, np.linspace(4, 20, 12), np.linspace(0, 6, 10), chunk_size=7, progress=False)
    assert len(parts(out)) == 18
    robots = [liftoff.Robot(), liftoff.Robot(k=5000.0)]
    write_sweep(out, [8.0, 12.0], [0.0, 1.5, 3.0], robot=robots, chunk_size=5, progress=False)
    assert len(parts(out)) == 3  # the earlier parts are gone
    expected = liftoff.sweep([8.0, 12.0], [0.0, 1.5, 3.0], robot=robots, progress=False)
    assert_identical(read_sweep(out), expected)
    assert list(read_sweep(out, columns=["h_max"]).columns) == ["h_max"]
    with pytest.raises(ValueError, match="robot"):
        write_sweep(out, [8.0, 12.0], [0.0, 1.5, 3.0], robot=robots[:1], resume=True, progress=False)


def test_waveform_sweeps_go_through_the_store_and_resume(tmp_path):
    # Waveforms x robots (robot slowest), in parts that span the robots' boundary: read back equal
    # to liftoff.sweep bit for bit, a lost part recomputed on resume, another list refused.
    from liftoff import Waveform

    waves = [Waveform.sine(0.004, f, phase=1.0) for f in (8.0, 10.0, 12.0)]
    waves.append(Waveform.harmonics(9.0, [0.004, 0.001], [1.57, 0.0]))
    robots = [liftoff.Robot(), liftoff.Robot(k=4000.0)]
    out = tmp_path / "waves.parquet"
    report = write_sweep(out, waveform=waves, robot=robots, chunk_size=3, progress=False, threads=2)
    assert (report.total, report.parts, report.computed) == (8, 3, 3)
    expected = liftoff.sweep(waveform=waves, robot=robots, progress=False, threads=1)
    pd.testing.assert_frame_equal(read_sweep(out), expected, check_exact=True)
    assert read_manifest(out)["waveforms"][3] == waves[3].to_dict()
    (out / "part-00001.parquet").unlink()
    again = write_sweep(out, waveform=waves, robot=robots, progress=False, resume=True)
    assert (again.computed, again.skipped) == (1, 2)
    pd.testing.assert_frame_equal(read_sweep(out), expected, check_exact=True)
    with pytest.raises(liftoff.store.DatasetMismatch, match="waveforms: 4 there, 2 asked"):
        write_sweep(out, waveform=waves[:2], robot=robots, progress=False, resume=True)
    with pytest.raises(TypeError, match="not both"):
        write_sweep(out, [8.0], [0.0], waveform=waves)
    with pytest.raises(TypeError, match="or waveform"):
        write_sweep(out, [8.0])
