"""liftoff.plots: every figure function draws headless and writes a PNG with the expected axes labels."""

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import liftoff  # noqa: E402
from liftoff import plots  # noqa: E402
from liftoff.analysis import best_per_phase, contact_state, format_phase  # noqa: E402

F0 = liftoff.natural_frequency()


@pytest.fixture(scope="module")
def grid() -> pd.DataFrame:
    return liftoff.sweep(np.linspace(2.0, 30.0, 24), 2 * math.pi * np.arange(12) / 12, progress=False)


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def _labels(fig) -> set[str]:
    return {label for ax in fig.axes for label in (ax.get_xlabel(), ax.get_ylabel()) if label}


def _save(fig, tmp_path, name: str):
    path = tmp_path / name
    fig.savefig(path, dpi=60)
    assert path.stat().st_size > 1000
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return path


def test_height_map(grid, tmp_path):
    ax = plots.height_map(grid)
    _save(ax.figure, tmp_path, "fig2.png")
    assert ax.get_xlabel() == "drive frequency $f/f_0$ [-]"
    assert ax.get_ylabel() == "phase offset $\\phi$ [rad]"
    assert "jump height $h$ [mm]" in _labels(ax.figure)  # the colour bar
    assert any(line.get_xdata()[0] == 1.0 for line in ax.lines)  # f0 marked
    texts = {t.get_text() for t in ax.texts}
    assert {"single", "stutter"} <= texts


def test_height_map_on_given_axes_and_string_modes(grid):
    fig, (left, right) = plt.subplots(1, 2)
    frame = grid.assign(mode=grid["mode"].astype(str))
    assert plots.height_map(frame, ax=right) is right
    with pytest.raises(ValueError, match="several rows"):
        plots.height_map(pd.concat([grid, grid]), ax=left)


def test_optima(grid, tmp_path):
    fig = plots.optima(grid)
    _save(fig, tmp_path, "fig3.png")
    axes = fig.axes
    assert len(axes) == 4
    assert [ax.get_ylabel() for ax in axes] == [
        "best height $h^*$ [mm]", "optimal $f^*/f_0$ [-]", "time to lift-off [ms]", "peak $P_{def}$ [W]"]
    assert axes[-1].get_xlabel() == "phase offset $\\phi$ [rad]"
    assert axes[-1].get_yscale() == "log"


def test_trajectories_and_power_panel(tmp_path):
    cases = []
    for ratio in (0.54, 0.72, 1.0):
        r = liftoff.simulate(ratio * F0, math.pi / 2, trajectory=True)
        cases.append((f"f/f0 = {ratio}", r.trajectory.to_pandas(), 1 / (ratio * F0)))
    fig = plots.trajectories(cases, t_max=0.2)
    _save(fig, tmp_path, "fig4.png")
    labels = _labels(fig)
    assert {"$|\\dot x_A|$ [m/s]", "$P_{ext}$ [W]", "time $t$ [s]"} <= labels
    # One panel accepts a Result or a Trajectory too.
    r = liftoff.simulate(0.72 * F0, math.pi / 2, trajectory=True)
    ax = plots.power_panel(r, t_stop=1 / (0.72 * F0))
    assert ax.get_ylabel() == "$|\\dot x_A|$ [m/s]"
    assert any(np.allclose(line.get_xdata(), 1 / (0.72 * F0)) for line in ax.lines)  # actuator stop
    assert plots.power_panel(r.trajectory).get_xlabel() == "time $t$ [s]"
    with pytest.raises(ValueError, match="trajectory"):
        plots.power_panel(liftoff.simulate(8.0, 1.0))


def test_amin_curves(tmp_path):
    single = liftoff.min_amplitude(np.linspace(5, 25, 6), [0.0, math.pi], 1, progress=False)
    continuous = liftoff.min_amplitude(F0 * np.linspace(0.8, 1.2, 5), [0.0], 20, progress=False)
    ax = plots.amin_curves(pd.concat([single, continuous]))
    _save(ax.figure, tmp_path, "amin.png")
    assert ax.get_xlabel() == "drive frequency $f/f_0$ [-]"
    assert ax.get_ylabel() == "minimum lift-off amplitude $A_{min}$ [mm]"
    assert ax.get_yscale() == "log"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("continuous" in label for label in labels) and any("N = 1," in label for label in labels)


def test_case_figure(tmp_path):
    r = liftoff.simulate(8.0, math.pi / 2, trajectory=True)
    fig = plots.case_figure(r, t_stop=1 / 8.0, title="case")
    _save(fig, tmp_path, "case.png")
    assert {"position [mm]", "velocity [m/s]", "power [W]", "time $t$ [s]"} <= _labels(fig)


def test_helpers(grid):
    best = best_per_phase(grid)
    assert len(best) == grid["phase"].nunique()
    assert (best["h_max"].to_numpy() >= grid.groupby("phase")["h_max"].max().to_numpy()).all()
    robot = liftoff.Robot()
    x_static = -robot.m * robot.g / robot.k
    assert list(contact_state([1e-3, 0.0, 0.5 * x_static, x_static, 2 * x_static])) == [0, 1, 1, 2, 2]
    assert [format_phase(p) for p in (0, math.pi / 2, math.pi, 1.5 * math.pi, 1.0)] == ["0", "π/2", "π", "3π/2",
                                                                                        "0.318π"]
