"""The page's Plotly figures as plain dicts: the map (whole, or as a Patch of its data) and the case.

Arrays travel as Plotly's typed-array form (``{"dtype": "f8", "bdata": base64}``): exact, about
half the size of JSON numbers and far faster to encode, which is most of an update's cost.
"""

from __future__ import annotations

import base64
import math
from typing import Any, Optional

import numpy as np

from ..analysis import MODES, format_phase
from ..plots import MODE_COLOURS
from .compute import CaseData, MapData, Settings

__all__ = ["boundary_path", "case_figure", "map_data_traces", "map_figure", "map_layers", "selected_shape",
           "typed"]

#: The map's traces, in this order (a Patch addresses them by index). The mode boundaries and the
#: selected cell are layout shapes, not traces: Plotly redraws a changed shape without recomputing
#: the traces (about 10 ms against 100 to 200 for the whole map here), and draws one SVG path
#: faster than a scatter line with hundreds of gaps.
MAP_TRACES = ("height", "boundaries (legend)", "per-phase optima", "optima")
#: The map's layout shapes, in this order: the f0 line, the mode boundaries, the selected cell.
MAP_SHAPES = ("f0", "boundaries", "selected")
SELECTED_SHAPE = MAP_SHAPES.index("selected")
FLIGHT_COLOUR = "rgba(27, 106, 201, 0.13)"


def typed(values: Any) -> dict[str, str]:
    """A float array in Plotly's typed-array form (shape kept for 2-d arrays)."""
    array = np.ascontiguousarray(values, dtype="<f8")
    spec = {"dtype": "f8", "bdata": base64.b64encode(array.tobytes()).decode("ascii")}
    if array.ndim > 1:
        spec["shape"] = ", ".join(str(n) for n in array.shape)
    return spec


def _phase_ticks(phase: np.ndarray) -> dict[str, list]:
    lo, hi = float(np.min(phase)), float(np.max(phase))
    ticks = np.arange(math.ceil(lo / (math.pi / 2) - 1e-9), math.floor(hi / (math.pi / 2) + 1e-9) + 1) * math.pi / 2
    return {"tickvals": ticks.tolist(), "ticktext": [format_phase(t) for t in ticks]}


def _number(value: float) -> str:
    return f"{value:.7g}"


def boundary_path(segments: list[tuple[float, float, float, float]]) -> str:
    """The mode boundaries as one SVG path in data coordinates ('M x0,y0 L x1,y1 ...')."""
    return "".join(f"M{_number(a)},{_number(b)}L{_number(c)},{_number(d)}" for a, b, c, d in segments)


def selected_shape(settings: Settings, f0: float, selected: Optional[tuple[float, float]]) -> dict[str, Any]:
    """An outline around the selected cell (frequency, phase) of the map, or an invisible shape for none."""
    if selected is None:
        return {"type": "rect", "xref": "x", "yref": "y", "x0": 0, "x1": 0, "y0": 0, "y1": 0, "visible": False}
    s = settings
    dx = (s.frequency[-1] - s.frequency[0]) / (len(s.frequency) - 1) / f0 / 2
    dy = (s.phase[-1] - s.phase[0]) / (len(s.phase) - 1) / 2
    x, y = selected[0] / f0, selected[1]
    return {"type": "rect", "xref": "x", "yref": "y", "x0": x - dx, "x1": x + dx, "y0": y - dy, "y1": y + dy,
            "line": {"color": "#ff2d55", "width": 2.5}, "fillcolor": "rgba(0,0,0,0)", "visible": True}


def map_data_traces(data: MapData) -> list[dict[str, Any]]:
    """The map's traces (MAP_TRACES): heights, the boundaries' legend entry, per-phase optima, optima."""
    s = data.settings
    names = np.asarray(MODES, dtype=object)[data.codes]
    height = {
        "type": "heatmap", "x": typed(data.ratio), "y": typed(s.phase), "z": typed(data.height_mm),
        "text": names.tolist(), "colorscale": "Viridis", "zmin": 0, "zsmooth": False,
        "colorbar": {"title": {"text": "h [mm]", "side": "right"}, "thickness": 14, "len": 0.9},
        "hovertemplate": "f/f0 %{x:.3f}<br>φ %{y:.3f} rad<br>h %{z:.2f} mm<br>%{text}<extra></extra>",
        "name": "jump height",
    }
    boundaries = {"type": "scatter", "x": [None], "y": [None], "mode": "lines", "name": "mode boundaries",
                  "line": {"color": "white", "width": 1.6}, "hoverinfo": "skip"}  # drawn as a shape
    optima = data.optima
    modes = optima["mode"].astype(str).to_numpy()
    per_phase = {
        "type": "scatter", "x": typed(optima["f_ratio"]), "y": typed(optima["phase"]), "mode": "markers",
        "name": "best f at each φ",
        "marker": {"size": 6, "color": [MODE_COLOURS[m] for m in modes], "line": {"color": "white", "width": 1}},
        "customdata": typed(optima["h_max"].to_numpy() * 1e3), "text": modes.tolist(),
        "hovertemplate": "best at φ %{y:.3f}: f/f0 %{x:.3f}, h %{customdata:.2f} mm (%{text})<extra></extra>",
    }
    best = list(data.best.items())
    best_trace = {
        "type": "scatter", "mode": "markers+text", "name": "optima (peaks over φ)",
        "x": [float(row["frequency"]) / data.f0 for _, row in best],
        "y": [float(row["phase"]) for _, row in best],
        "text": [f"{name} optimum: {row['h_max'] * 1e3:.1f} mm" for name, row in best],
        "textposition": "top center", "textfont": {"color": "white", "size": 12},
        "marker": {"symbol": "star", "size": 17, "color": [MODE_COLOURS[name] for name, _ in best],
                   "line": {"color": "white", "width": 1.5}},
        "hovertemplate": "%{text}<br>f/f0 %{x:.3f}, φ %{y:.3f}<extra></extra>",
    }
    return [height, boundaries, per_phase, best_trace]


def map_layers(data: MapData, selected: Optional[tuple[float, float]] = None) -> dict[str, Any]:
    """The layout parts that follow the data: the shapes (MAP_SHAPES) and the mode labels."""
    shapes = [{"type": "line", "xref": "x", "yref": "paper", "x0": 1, "x1": 1, "y0": 0, "y1": 1,
               "line": {"color": "black", "width": 1.5, "dash": "dashdot"}},
              {"type": "path", "xref": "x", "yref": "y", "path": boundary_path(data.boundary) or "M0,0",
               "line": {"color": "white", "width": 1.6}, "visible": bool(data.boundary)},
              selected_shape(data.settings, data.f0, selected)]
    annotations = [{"x": 1, "y": 1.0, "xref": "x", "yref": "paper", "yanchor": "bottom", "showarrow": False,
                    "text": f"f0 = {data.f0:.2f} Hz", "font": {"size": 12}}]
    for name, x, y in data.labels:
        annotations.append({"x": x, "y": y, "text": name, "showarrow": False, "font": {"size": 12, "color": "#222"},
                            "bgcolor": "rgba(255,255,255,0.8)", "borderpad": 2})
    return {"shapes": shapes, "annotations": annotations}


def map_figure(data: MapData, selected: Optional[tuple[float, float]] = None) -> dict[str, Any]:
    """The whole map figure (the first draw); later updates patch data, shapes and annotations."""
    layout = {
        "margin": {"l": 60, "r": 10, "t": 36, "b": 48},
        "xaxis": {"title": {"text": "drive frequency f/f0"}, "zeroline": False},
        "yaxis": {"title": {"text": "phase offset φ [rad]"}, "zeroline": False, **_phase_ticks(data.settings.phase)},
        "legend": {"orientation": "h", "x": 0, "y": -0.16, "font": {"size": 11}, "bgcolor": "#d9d9d9"},
        "uirevision": "map",  # keeps a zoom while the sliders move
        "hovermode": "closest", "hoverdistance": 6,
        "clickmode": "event",
        "plot_bgcolor": "#ffffff",
    }
    layout.update(map_layers(data, selected))
    return {"data": map_data_traces(data), "layout": layout}


def case_figure(case: CaseData) -> dict[str, Any]:
    """The selected jump against time: x and x_a, then the powers, its flights shaded."""
    traj = case.trajectory
    t = traj["t"].to_numpy()
    result = case.result
    t_stop = case.cycles / case.frequency

    def line(column: str, name: str, colour: str, axis: str, scale: float = 1.0, dash: str = "solid"):
        return {"type": "scatter", "mode": "lines", "x": typed(t), "y": typed(traj[column].to_numpy() * scale),
                "name": name, "line": {"color": colour, "width": 1.6, "dash": dash}, "xaxis": "x", "yaxis": axis,
                "hovertemplate": f"{name}: %{{y:.4g}}<extra>t = %{{x:.4f}} s</extra>"}

    # One row per quantity; the motor's force and power (MODEL.md, "The motor") get a row here once
    # the trajectory carries them.
    traces = [
        line("x", "x (spring top)", "#1b6ac9", "y", 1e3),
        line("x_a", "x_a (actuator)", "#d95f02", "y", 1e3),
        line("p_def", "P_def", "#7b3294", "y2"),
        line("p_ext", "P_ext", "#d62728", "y2"),
    ]
    shapes = []
    for flight in result.flights:
        end = flight.t_touchdown if math.isfinite(flight.t_touchdown) else float(t[-1])
        shapes.append({"type": "rect", "xref": "x", "yref": "paper", "x0": flight.t_liftoff, "x1": end,
                       "y0": 0, "y1": 1, "fillcolor": FLIGHT_COLOUR, "line": {"width": 0}, "layer": "below"})
    shapes.append({"type": "line", "xref": "x", "yref": "paper", "x0": t_stop, "x1": t_stop, "y0": 0, "y1": 1,
                   "line": {"color": "#444", "width": 1.2, "dash": "dot"}})
    title = (f"f = {case.frequency:.3f} Hz (f/f0 = {case.frequency / case.f0:.3f}), φ = {format_phase(case.phase)}"
             f" ({case.phase:.3f} rad): {result.mode}, h = {result.h_max * 1e3:.2f} mm")
    layout = {
        "title": {"text": title, "font": {"size": 13}, "x": 0.01, "xanchor": "left"},
        "margin": {"l": 60, "r": 10, "t": 34, "b": 76},
        "xaxis": {"title": {"text": "time t [s]"}, "anchor": "y2", "range": [float(t[0]), float(t[-1])]},
        "yaxis": {"title": {"text": "position [mm]"}, "domain": [0.56, 1.0]},
        "yaxis2": {"title": {"text": "power [W]"}, "domain": [0.0, 0.44]},
        "shapes": shapes,
        "annotations": [{"x": t_stop, "y": 1, "xref": "x", "yref": "paper", "yanchor": "bottom", "xanchor": "left",
                         "text": "actuator stops", "showarrow": False, "font": {"size": 10, "color": "#444"}}],
        "legend": {"orientation": "h", "x": 0, "y": -0.2, "yanchor": "top", "font": {"size": 11}},
        "hovermode": "x unified",
        "uirevision": "case",
    }
    return {"data": traces, "layout": layout}
