"""Substrates from Python: Substrate, Robot(substrate=), simulate, sweeps, the store, min_amplitude,
optimize, the CLI's --substrate and the case figure's substrate panel."""

import io
import json
import math
import pickle
import re

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import liftoff  # noqa: E402
from liftoff import Robot, Substrate, Waveform  # noqa: E402
from liftoff import cli, plots  # noqa: E402
from liftoff.store import MANIFEST, DatasetMismatch, read_sweep, write_sweep  # noqa: E402
from liftoff.sweep import RESULT_COLUMNS  # noqa: E402

from test_cli import run, usage_error  # noqa: E402

ROBOT = Robot()
F0 = ROBOT.f0
PLATFORM = Substrate.compliant(m_s=ROBOT.m, k_s=ROBOT.k, zeta_s=0.05)
BED = Substrate.granular()
SUBSTRATES = [Substrate.rigid(), PLATFORM, BED]
STUTTER = (0.72 * F0, 0.5 * math.pi)  # the paper's stutter jump: 31.7 mm on rigid ground
SINGLE = (1.55 * F0, 1.5 * math.pi)
SUBSTRATE_COLUMNS = ("z_max", "substrate_work", "platform_peak")


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def same_results(a, b) -> bool:
    """Two Results' to_dict() equal, NaN equal to NaN (floats compared by their repr: exactly)."""
    return json.dumps(a.to_dict(), sort_keys=True) == json.dumps(b.to_dict(), sort_keys=True)


# --- Substrate ------------------------------------------------------------------------------------


def test_constructors_keep_their_parameters():
    assert Substrate.rigid().kind == "rigid" and Substrate.rigid().parameters == {}
    assert PLATFORM.kind == "compliant"
    assert (PLATFORM.m_s, PLATFORM.k_s, PLATFORM.zeta_s) == (ROBOT.m, ROBOT.k, 0.05)
    assert PLATFORM.c_s == pytest.approx(2 * 0.05 * math.sqrt(ROBOT.k * ROBOT.m))
    assert Substrate.compliant(1.0, 100.0).zeta_s == 0.0  # neither damping given: undamped
    damped = Substrate.compliant(1.0, 100.0, c_s=2.0)
    assert damped.parameters == {"m_s": 1.0, "k_s": 100.0, "c_s": 2.0}
    assert damped.zeta_s == pytest.approx(2.0 / (2 * math.sqrt(100.0)))
    assert BED.parameters == {"k_g": 2000.0, "b_g": 200.0, "m_f": 0.0, "alpha": 2.0, "m_add_max": 0.05}
    assert Substrate.granular(k_g=1500).k_g == 1500.0 and BED.e is None
    assert Substrate.rigid(e=0.5).e == 0.5
    assert Substrate.granular(e=0.3).to_dict() == {"kind": "granular", **BED.parameters, "e": 0.3}
    with pytest.raises(AttributeError, match="granular substrate has no m_s"):
        BED.m_s
    with pytest.raises(AttributeError, match="compliant substrate has no k_g"):
        PLATFORM.k_g


@pytest.mark.parametrize("substrate", SUBSTRATES + [Substrate.rigid(e=0.5), Substrate.compliant(2.0, 3e4, c_s=1.5, e=0.2),
                                                    Substrate.granular(k_g=1500, b_g=50.0, alpha=1.0)])
def test_repr_equality_hash_and_pickle_round_trip(substrate):
    assert eval(repr(substrate), {"Substrate": Substrate}) == substrate
    copy = pickle.loads(pickle.dumps(substrate))
    assert copy == substrate and hash(copy) == hash(substrate) and repr(copy) == repr(substrate)
    assert substrate != Substrate.granular(k_g=1234.0) and substrate != "rigid"


def test_equality_compares_kind_parameters_and_e():
    assert Substrate.rigid() != Substrate.rigid(e=0.8)
    assert Substrate.compliant(1.0, 100.0) != Substrate.compliant(1.0, 101.0)
    assert Substrate.granular() == Substrate.granular(k_g=2000, b_g=200)
    assert len({Substrate.granular(), Substrate.granular(), Substrate.rigid()}) == 2


@pytest.mark.parametrize("make, message", [
    (lambda: Substrate.compliant(-1.0, 100.0), r"substrate\.m_s = -1: must be positive"),
    (lambda: Substrate.compliant(1.0, 0.0), r"substrate\.k_s = 0: must be positive"),
    (lambda: Substrate.compliant(1.0, math.inf), r"substrate\.k_s = inf"),
    (lambda: Substrate.compliant(1.0, 100.0, zeta_s=0.1, c_s=1.0), "zeta_s and c_s are both given"),
    (lambda: Substrate.compliant(1.0, 100.0, zeta_s=-0.1), r"substrate\.zeta_s = -0\.1"),
    (lambda: Substrate.granular(k_g=-5.0), r"substrate\.k_g = -5: must be positive"),
    (lambda: Substrate.granular(b_g=math.nan), r"substrate\.b_g = nan"),
    (lambda: Substrate.granular(m_f=-0.1), r"substrate\.m_f = -0\.1"),
    (lambda: Substrate.granular(alpha=-1.0), r"substrate\.alpha = -1"),
    (lambda: Substrate.rigid(e=1.5), r"e = 1\.5: must be in \[0, 1\]"),
    (lambda: Robot(e=0.5, substrate=Substrate.rigid(e=0.6)), r"e = 0\.5 and substrate e = 0\.6"),
])
def test_bad_values_raise_value_error_naming_them(make, message):
    with pytest.raises(ValueError, match=message):
        make()


@pytest.mark.parametrize("make", [
    lambda: Substrate.compliant("heavy", 100.0),
    lambda: Substrate.compliant(1.0),
    lambda: Substrate.granular(k_g=None),
    lambda: Substrate.granular(2000.0),  # keyword-only
    lambda: Robot(substrate="granular"),
    lambda: ROBOT.with_substrate(None),
    lambda: liftoff.simulate(*STUTTER, substrate="rigid"),
    lambda: liftoff.sweep(10.0, 0.0, substrate=[BED, "rigid"], progress=False),
    lambda: liftoff.sweep(10.0, 0.0, substrate=3, progress=False),
    lambda: liftoff.min_amplitude(10.0, 0.0, substrate=[BED], progress=False),
])
def test_wrong_types_raise_type_error(make):
    with pytest.raises(TypeError):
        make()


# --- Robot ------------------------------------------------------------------------------------------


def test_robot_takes_a_substrate_and_its_e():
    assert ROBOT.substrate == Substrate.rigid() and "substrate" not in repr(ROBOT)
    on_bed = Robot(k=6000.0, substrate=BED)
    assert on_bed.substrate == BED and on_bed.k == 6000.0 and on_bed.e == 0.8
    assert repr(on_bed).endswith(f"e=0.8, substrate={BED!r})")
    assert Robot(substrate=Substrate.rigid(e=0.5)).e == 0.5
    assert Robot(e=0.5, substrate=Substrate.rigid(e=0.5)).e == 0.5  # the same value twice is no conflict
    moved = Robot(e=0.6).with_substrate(PLATFORM)
    assert moved.substrate == PLATFORM and moved.e == 0.6  # no e on the substrate: the robot's is kept
    wet = moved.with_substrate(Substrate.granular(e=0.1))
    assert wet.e == 0.1 and wet.substrate == BED  # the robot's substrate keeps no e of its own
    assert wet.with_substrate(Substrate.rigid()).substrate.kind == "rigid"


@pytest.mark.parametrize("substrate", SUBSTRATES)
def test_robot_pickles_with_its_substrate(substrate):
    robot = Robot(m_a=1.1, c=2.5, e=0.7, substrate=substrate)
    copy = pickle.loads(pickle.dumps(robot))
    assert copy.substrate == substrate and repr(copy) == repr(robot)


def test_a_robot_pickled_before_substrates_loads_on_rigid_ground():
    robot = Robot.__new__(Robot)
    robot.__setstate__((1.003, 0.175, 5800.0, 0.01, None, 2.70756, 0.5))
    assert robot.substrate == Substrate.rigid() and robot.e == 0.5


# --- simulate ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("drive, height, mode", [(SINGLE, 18.32e-3, "single"), (STUTTER, 12.61e-3, "stutter")])
def test_a_platform_like_the_robot_halves_both_jumps(drive, height, mode):
    """MODEL.md's reference numbers: m_s = m, k_s = k, zeta_s = 0.05 gives 18.3 and 12.6 mm."""
    r = liftoff.simulate(*drive, substrate=PLATFORM)
    assert r.h_max == pytest.approx(height, rel=1e-3) and r.mode == mode and r.status == "ok"
    assert r.method == "cvode" and r.substrate == PLATFORM
    assert r.z_max > 0 and r.platform_peak > 0 and r.substrate_work != 0
    on_robot = liftoff.simulate(*drive, robot=ROBOT.with_substrate(PLATFORM))
    assert same_results(on_robot, r)


def test_the_default_bed_destroys_the_stutter_jump():
    r = liftoff.simulate(*STUTTER, substrate=BED)
    assert r.h_max == pytest.approx(1.59e-3, rel=1e-3) and r.mode == "single"
    assert r.z_max > ROBOT.m * ROBOT.g / BED.k_g and math.isnan(r.platform_peak)
    d = r.to_dict()
    assert d["substrate"] == "granular" and d["z_max"] == r.z_max and math.isnan(d["platform_peak"])


def test_rigid_ground_results_are_unchanged():
    rigid = liftoff.simulate(*STUTTER, substrate=Substrate.rigid())
    plain = liftoff.simulate(*STUTTER)
    assert same_results(rigid, plain) and plain.method == "exact"
    assert plain.z_max == 0 and plain.substrate_work == 0 and math.isnan(plain.platform_peak)
    assert liftoff.simulate(*STUTTER, substrate=Substrate.rigid(e=0.0)).h_max != plain.h_max  # e applies


def test_the_exact_method_refuses_a_substrate():
    with pytest.raises(ValueError, match="method = exact.*granular"):
        liftoff.simulate(*STUTTER, substrate=BED, method="exact")


def test_trajectory_columns_are_named_by_kind():
    columns = ["t", "x", "v", "x_a", "xa_dot", "xA_dot", "p_def", "p_def_lab", "p_ext", "f_motor", "p_motor",
               "on_ground"]
    rigid = liftoff.simulate(*STUTTER, trajectory=True).trajectory
    assert rigid.substrate == "rigid" and len(rigid.substrate_x) == 0
    assert list(rigid.to_pandas().columns) == columns
    platform = liftoff.simulate(*STUTTER, substrate=PLATFORM, trajectory=True)
    frame = platform.trajectory.to_pandas()
    assert list(frame.columns) == columns + ["y_s", "y_s_dot"] and platform.trajectory.substrate == "compliant"
    np.testing.assert_array_equal(frame["y_s"], platform.trajectory.substrate_x)
    assert frame["y_s"].iloc[0] == pytest.approx(-ROBOT.m * ROBOT.g / PLATFORM.k_s)  # at rest under the robot
    assert -frame["y_s"].min() == pytest.approx(platform.z_max, rel=1e-3)
    bed = liftoff.simulate(*STUTTER, substrate=BED, trajectory=True)
    frame = bed.trajectory.to_pandas()
    assert list(frame.columns) == columns + ["z", "z_dot"]
    assert frame["z"].iloc[0] == pytest.approx(ROBOT.m * ROBOT.g / BED.k_g)  # the foot's rest depth
    assert frame["z"].max() == pytest.approx(bed.z_max) and (np.diff(frame["z"]) >= -1e-15).all()  # plastic


# --- sweeps -----------------------------------------------------------------------------------------

GRID = dict(frequency=[0.72 * F0, 1.2 * F0, 1.55 * F0], phase=[0.5 * math.pi, 1.5 * math.pi], progress=False)
ROBOTS = [ROBOT, Robot(k=6500.0, zeta=0.03)]


def _results(frame: pd.DataFrame) -> pd.DataFrame:
    return frame[list(RESULT_COLUMNS)].reset_index(drop=True)


def test_a_sweep_of_substrates_equals_one_sweep_per_substrate():
    table = liftoff.sweep(**GRID, substrate=SUBSTRATES)
    assert list(table.columns[:5]) == ["frequency", "phase", "amplitude", "cycles", "substrate"]
    assert tuple(table.columns[5:]) == RESULT_COLUMNS and "robot" not in table.columns
    assert table["substrate"].tolist() == [0] * 6 + [1] * 6 + [2] * 6  # substrate slower than the grid
    for i, substrate in enumerate(SUBSTRATES):
        alone = liftoff.sweep(**GRID, substrate=substrate)
        assert "substrate" not in alone.columns
        pd.testing.assert_frame_equal(_results(table[table["substrate"] == i]), _results(alone), check_exact=True)
    one = liftoff.simulate(GRID["frequency"][0], GRID["phase"][0], substrate=PLATFORM)
    row = table.iloc[6]
    assert row["h_max"] == one.h_max and row["z_max"] == one.z_max and row["platform_peak"] == one.platform_peak


def test_robots_times_substrates_robot_slowest():
    table = liftoff.sweep(**GRID, robot=ROBOTS, substrate=[PLATFORM, BED])
    assert list(table.columns[4:6]) == ["robot", "substrate"] and len(table) == 24
    assert table["robot"].tolist() == [0] * 12 + [1] * 12
    assert table["substrate"].tolist() == ([0] * 6 + [1] * 6) * 2
    for r, robot in enumerate(ROBOTS):
        for s, substrate in enumerate([PLATFORM, BED]):
            alone = liftoff.sweep(**GRID, robot=robot.with_substrate(substrate))
            rows = table[(table["robot"] == r) & (table["substrate"] == s)]
            pd.testing.assert_frame_equal(_results(rows), _results(alone), check_exact=True)


def test_sweep_chunks_and_waveform_sweeps_take_substrates():
    table = liftoff.sweep(**GRID, substrate=SUBSTRATES)
    chunks = list(liftoff.sweep_chunks(**GRID, substrate=SUBSTRATES, chunk_size=5))
    assert [len(c) for c in chunks] == [5, 5, 5, 3]
    pd.testing.assert_frame_equal(pd.concat(chunks), table, check_exact=True, check_index_type=False)
    waves = [Waveform.sine(0.004, f, math.pi / 2) for f in GRID["frequency"]]
    batch = liftoff.sweep(waveform=waves, substrate=[PLATFORM, BED], progress=False)
    assert list(batch.columns[:2]) == ["waveform", "substrate"]
    assert batch["substrate"].tolist() == [0, 0, 0, 1, 1, 1] and batch["waveform"].tolist() == [0, 1, 2] * 2
    stutter = table[(table["phase"] == GRID["phase"][0])]
    np.testing.assert_allclose(batch["h_max"], stutter[stutter["substrate"] > 0]["h_max"], rtol=1e-9)


def test_min_amplitude_on_a_substrate():
    f = [1.2 * F0, 1.55 * F0]
    on_bed = liftoff.min_amplitude(f, 1.5 * math.pi, substrate=BED, resolution=2e-5, progress=False)
    robot = liftoff.min_amplitude(f, 1.5 * math.pi, robot=Robot(substrate=BED), resolution=2e-5, progress=False)
    rigid = liftoff.min_amplitude(f, 1.5 * math.pi, resolution=2e-5, progress=False)
    pd.testing.assert_frame_equal(on_bed, robot, check_exact=True)
    assert (on_bed["amplitude_min"] > rigid["amplitude_min"]).all()  # a yielding bed takes more to lift off


# --- the store --------------------------------------------------------------------------------------


def test_store_round_trip_and_resume_check(tmp_path):
    path = tmp_path / "substrates.parquet"
    report = write_sweep(path, **GRID, substrate=SUBSTRATES, chunk_size=7)
    assert (report.total, report.parts) == (18, 3)
    table = read_sweep(path)
    pd.testing.assert_frame_equal(table, liftoff.sweep(**GRID, substrate=SUBSTRATES), check_exact=True)
    manifest = json.loads((path / MANIFEST).read_text())
    assert manifest["version"] == 4 and manifest["columns"][4] == "substrate"
    assert [r["substrate"]["kind"] for r in manifest["robots"]] == ["rigid", "compliant", "granular"]
    assert manifest["robots"][1]["substrate"] == PLATFORM.to_dict()
    with pytest.raises(DatasetMismatch, match="robot or substrate"):
        write_sweep(path, **GRID, substrate=[Substrate.rigid(), PLATFORM, Substrate.granular(k_g=1500)],
                    resume=True)
    assert write_sweep(path, **GRID, substrate=SUBSTRATES, resume=True).skipped == 3


def test_a_foot_with_mass_hangs_on_the_spring_in_the_air():
    # docs/substrates.md's row: a 50 g foot carrying its grains (C++'s test_granular_foot.cpp checks
    # the dynamics against an independent integrator); the trajectory's z moves in the air.
    foot = Substrate.granular(m_f=0.05)
    assert foot.m_f == 0.05 and foot.parameters["m_f"] == 0.05
    r = liftoff.simulate(*STUTTER, substrate=foot, trajectory=True, sample_interval=1e-4)
    assert r.h_max == pytest.approx(1.317e-3, abs=0.001e-3) and r.n_flights == 2
    assert r.h_max != liftoff.simulate(*STUTTER, substrate=BED).h_max
    df = r.trajectory.to_pandas()
    air = df[df.on_ground == 0]
    assert air.z.max() - air.z.min() > 1e-4  # the foot swings below the robot
    assert r.z_max == pytest.approx(df.z.max(), rel=1e-12)
    grid = liftoff.sweep([0.72 * F0], [0.5 * math.pi], substrate=[BED, foot])
    assert list(grid.h_max) == [liftoff.simulate(*STUTTER, substrate=s).h_max for s in (BED, foot)]


# --- the command line -------------------------------------------------------------------------------


@pytest.mark.parametrize("text, expected", [
    ("rigid", Substrate.rigid()),
    ("rigid:e=0.5", Substrate.rigid(e=0.5)),
    ("compliant:m_s=0.5,k_s=2000,zeta_s=0.05", Substrate.compliant(0.5, 2000.0, zeta_s=0.05)),
    ("compliant:m_s=0.5, k_s=2e3, c_s=3", Substrate.compliant(0.5, 2000.0, c_s=3.0)),
    ("granular", Substrate.granular()),
    ("granular:k_g=1500", Substrate.granular(k_g=1500.0)),
    ("granular:k_g=1500,b_g=100,e=0.2", Substrate.granular(k_g=1500.0, b_g=100.0, e=0.2)),
    ("granular:m_f=0.05,alpha=1,m_add_max=0.02", Substrate.granular(m_f=0.05, alpha=1.0, m_add_max=0.02)),
])
def test_cli_parses_substrates(text, expected):
    assert cli.substrate_spec(text) == expected


@pytest.mark.parametrize("text, message", [
    ("sand", "unknown substrate 'sand'"),
    ("granular:k=5", "unknown key 'k' for granular"),
    ("rigid:k_g=5", "unknown key 'k_g' for rigid"),
    ("compliant:m_s=0.5", "a compliant substrate needs k_s"),
    ("compliant", "needs m_s and k_s"),
    ("granular:k_g=abc", "k_g: 'abc' is not a number"),
    ("granular:k_g", "'k_g' is not KEY=VALUE"),
    ("granular:k_g=1,k_g=2", "k_g is given twice"),
    ("granular:k_g=-1", r"substrate\.k_g = -1: must be positive"),
    ("compliant:m_s=1,k_s=1,zeta_s=0.1,c_s=1", "zeta_s and c_s are both given"),
])
def test_cli_substrate_errors_are_one_line_usage_errors(text, message, capsys):
    line = usage_error(["simulate", "--frequency", "10", "--phase", "0", "--substrate", text], capsys)
    assert "argument --substrate" in line
    assert re.search(message, line), line


def test_cli_simulate_prints_the_substrate_fields_off_rigid_ground(capsys):
    assert run(["simulate", "--frequency", "0.72*f0", "--phase", "pi/2", "--substrate", "granular"]) == 0
    record = json.loads(capsys.readouterr().out)
    one = liftoff.simulate(*STUTTER, substrate=BED)
    assert record["substrate"] == BED.to_dict() and record["h_max"] == one.h_max and record["z_max"] == one.z_max
    assert record["platform_peak"] is None and record["method_used"] == "cvode"
    assert run(["simulate", "--frequency", "0.72*f0", "--phase", "pi/2"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert not {"substrate", *SUBSTRATE_COLUMNS} & set(record)
    message = usage_error(["simulate", "--frequency", "10", "--phase", "0", "--substrate", "granular",
                           "--method", "exact"], capsys)
    assert "method = exact" in message


def test_cli_sweep_and_amin_take_substrates(tmp_path, capsys):
    out = tmp_path / "grid.csv"
    assert run(["sweep", "--frequency", "8,0.72*f0", "--phase", "pi/2", "--substrate", "rigid", "--substrate",
                "compliant:m_s=1.178,k_s=5800,zeta_s=0.05", "--out", out, "--quiet"]) == 0
    table = pd.read_csv(out)
    expected = liftoff.sweep([8.0, 0.72 * F0], math.pi / 2, substrate=[Substrate.rigid(), PLATFORM], progress=False)
    assert table["substrate"].tolist() == [0, 0, 1, 1]
    np.testing.assert_allclose(table["h_max"], expected["h_max"], rtol=1e-12)
    assert run(["amin", "--frequency", "1.55*f0", "--phase", "3*pi/2", "--resolution", "2e-5",
                "--substrate", "granular", "--quiet"]) == 0
    amin = pd.read_csv(io.StringIO(capsys.readouterr().out))
    expected = liftoff.min_amplitude(1.55 * F0, 1.5 * math.pi, resolution=2e-5, substrate=BED, progress=False)
    assert amin["amplitude_min"].iloc[0] == pytest.approx(expected["amplitude_min"].iloc[0], rel=1e-12)


# --- optimize ---------------------------------------------------------------------------------------


def test_optimize_on_a_substrate_runs_every_simulation_there():
    pytest.importorskip("cma")
    opt = liftoff.optimize("height", "sine", budget=24, substrate=PLATFORM, threads=1, progress=False)
    assert opt.status == "ok" and opt.substrate == PLATFORM and opt.settings["substrate"] == PLATFORM.to_dict()
    assert opt.result.substrate == PLATFORM and opt.baseline_result.substrate == PLATFORM
    again = liftoff.simulate(waveform=opt.waveform, substrate=PLATFORM, method="cvode", rtol=1e-11, trajectory=True)
    assert opt.result.h_max == again.h_max and opt.history["h_max"].max() < 0.03  # a platform's, not rigid's
    rigid = liftoff.optimize("height", "sine", budget=24, threads=1, progress=False)
    assert rigid.substrate == Substrate.rigid() and rigid.result.h_max > opt.result.h_max
    with pytest.raises(ValueError, match="method = 'exact'.*compliant"):
        liftoff.optimize("height", "sine", budget=24, substrate=PLATFORM, method="exact", progress=False)
    with pytest.raises(TypeError, match="substrate"):
        liftoff.optimize("height", "sine", budget=24, substrate="granular", progress=False)


# --- plots ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("substrate, label", [(None, None), (PLATFORM, "platform [mm]"), (BED, "foot depth [mm]")])
def test_case_figure_draws_the_substrate_in_its_own_panel(substrate, label, tmp_path):
    result = liftoff.simulate(*STUTTER, substrate=substrate, trajectory=True)
    fig = plots.case_figure(result, t_stop=1 / STUTTER[0])
    labels = [ax.get_ylabel() for ax in fig.axes if ax.get_ylabel()]
    assert labels[0] == "position [mm]"
    if label is None:
        assert len(labels) == 4 and not {"platform [mm]", "foot depth [mm]"} & set(labels)
    else:
        assert labels[1] == label and len(labels) == 5
        column = "y_s" if substrate is PLATFORM else "z"
        np.testing.assert_allclose(fig.axes[1].lines[0].get_ydata(), result.trajectory.to_pandas()[column] * 1e3)
    fig.savefig(tmp_path / "case.png", dpi=40)
    assert (tmp_path / "case.png").stat().st_size > 1000
    plots.power_panel(result)
    plots.waveform(result)
