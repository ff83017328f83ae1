"""The Dash app: controls on the left, the map and the selected jump on the right.

Three server callbacks: ``update`` (any control -> the map, messages, timing, command),
``select`` (a picked map point, or a new map -> the selected jump) and ``download``. Two kinds
run in the browser: each slider and its text box are kept in step (the server only ever reads
the text boxes), and a click, or a hover in hover mode, becomes the picked point. No callback raises: a bad value becomes a message
next to its control, anything unexpected a one-line message on the page and a traceback in the
server's log, and the map keeps its last good state.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any, Optional

import dash
from dash import Input, Output, Patch, State, dcc, html, no_update

from ..analysis import format_phase
from ..cli import number
from .compute import (
    KNOBS,
    RANGES,
    Knob,
    Range,
    Settings,
    _target,
    case_data,
    compute_map,
    nearest_cell,
    parse,
    python_snippet,
    sweep_command,
    table_bytes,
)
from .figures import SELECTED_SHAPE, _phase_ticks, case_figure, map_data_traces, map_layers, selected_shape

__all__ = ["create_app", "MESSAGE_TARGETS"]

log = logging.getLogger("liftoff.explore")

#: Controls that can carry a message, by id: each knob, each map axis, the ground, the method.
MESSAGE_TARGETS = tuple(k.name for k in KNOBS) + tuple(r.name for r in RANGES) + ("substrate", "method")
#: The text inputs the server reads, by id, in callback order.
INPUT_IDS = tuple(k.name for k in KNOBS) + tuple(
    f"{r.name}_{part}" for r in RANGES for part in ("start", "stop", "count")) + ("substrate", "method")
ASSETS = Path(__file__).with_name("assets")

_SYNC_JS = """
function(sliderValue, text) {
    // Keeps a slider and its text box in step; the text box is what the server reads.
    const dc = window.dash_clientside;
    const trigger = dc.callback_context.triggered_id;
    if (trigger === '%(slider)s') {
        if (sliderValue === null || sliderValue === undefined) { return [dc.no_update, dc.no_update]; }
        if (String(text).trim() !== '' && Number(text) === sliderValue) { return [dc.no_update, dc.no_update]; }
        return [dc.no_update, String(sliderValue)];
    }
    if (trigger === '%(input)s') {
        const value = Number(String(text).trim());
        if (String(text).trim() === '' || !Number.isFinite(value) || value < %(low)r || value > %(high)r
                || value === sliderValue) {
            return [dc.no_update, dc.no_update];
        }
        return [value, dc.no_update];
    }
    return [dc.no_update, dc.no_update];
}
"""


_PICK_JS = """
function(click, hover, mode) {
    // The map point to show: a click, or a hover in hover mode. In the browser, so that hover
    // events never reach the server in click mode (a request they start would cancel a click's).
    const dc = window.dash_clientside;
    const triggered = dc.callback_context.triggered;
    const prop = triggered.length ? triggered[0].prop_id : '';
    const data = prop === 'map.clickData' ? click : (prop === 'map.hoverData' && mode === 'hover' ? hover : null);
    if (!data || !data.points || !data.points.length) { return dc.no_update; }
    const point = data.points[0];
    if (typeof point.x !== 'number' || typeof point.y !== 'number') { return dc.no_update; }
    return {x: point.x, y: point.y};
}
"""


def _message(target: str) -> html.Div:
    return html.Div(id=f"{target}-msg", className="msg", role="alert")


def _knob_row(knob: Knob) -> html.Div:
    unit = f" [{knob.unit}]" if knob.unit else ""
    return html.Div(className="knob", children=[
        html.Div(className="knob-line", children=[
            html.Label(knob.label, htmlFor=knob.name, title=f"{knob.help}{unit}", className="knob-label"),
            dcc.Slider(id=f"{knob.name}-slider", min=knob.low, max=knob.high, step=knob.step,
                       value=_slider_start(knob), updatemode="drag", allow_direct_input=False, marks=None,
                       className="knob-slider"),
            dcc.Input(id=knob.name, type="text", value=knob.default, debounce=False, className="knob-input",
                      spellCheck=False),
            html.Span(knob.unit, className="unit"),
        ]),
        _message(knob.name),
    ])


def _slider_start(knob: Knob) -> float:
    return number(knob.default)


def _range_row(axis: Range) -> html.Div:
    def box(part: str, value: str, width: str) -> dcc.Input:
        return dcc.Input(id=f"{axis.name}_{part}", type="text", value=value, debounce=False, spellCheck=False,
                         className="range-input", style={"width": width})

    return html.Div(className="knob", children=[
        html.Div(className="knob-line", children=[
            html.Label(axis.label, className="knob-label", title=f"{axis.name} [{axis.unit}]: from, to, values"),
            box("start", axis.start, "4em"), html.Span("to", className="to"),
            box("stop", axis.stop, "7.8em"), html.Span(axis.unit, className="unit"),
            box("count", axis.count, "3.6em"), html.Span("values", className="unit"),
        ]),
        _message(axis.name),
    ])


def _ground_row() -> html.Div:
    """The ground: a text box in ``liftoff sweep --substrate``'s syntax, with its message."""
    # debounce: the map follows on Enter or leaving the box, not each key of a long spec (a
    # substrate map runs cvode, and a half-typed spec like k_s=5 would be a valid, slow one).
    return html.Div(className="knob", children=[
        html.Div(className="knob-line", children=[
            html.Label("ground", htmlFor="substrate", className="knob-label ground-label",
                       title="what the robot stands on, as liftoff sweep --substrate takes it"),
            dcc.Input(id="substrate", type="text", value="rigid", debounce=True, spellCheck=False,
                      className="substrate-input"),
        ]),
        _message("substrate"),
    ])


def _section(title: str, *children: Any, note: Optional[str] = None) -> html.Section:
    parts = [html.H2(title)]
    if note:
        parts.append(html.P(note, className="note"))
    return html.Section(parts + list(children), className="panel")


def _layout() -> html.Div:
    drive = [_knob_row(k) for k in KNOBS if k.group == "drive"]
    robot = [_knob_row(k) for k in KNOBS if k.group == "robot"]
    controls = html.Aside(className="controls", children=[
        _section("Drive", *drive, note="x_a = A sin(2π f t + φ) for N cycles, from rest."),
        _section("Map", *[_range_row(r) for r in RANGES],
                 note="Numbers as in liftoff sweep: 0.004, 3*pi/2, 0.72*f0 (f0 of the paper's robot)."),
        _section("Robot", *robot, _ground_row(),
                 note="The paper's robot; drag a slider or type a value. Ground (Enter to apply): rigid, "
                      "compliant:m_s=1.178,k_s=5800 or granular[:m_f=0.05], as liftoff sweep --substrate."),
        _section("Method", dcc.RadioItems(id="method", options=[
            {"label": " exact (closed form)", "value": "exact"},
            {"label": " cvode (SUNDIALS)", "value": "cvode"}], value="exact", inline=True), _message("method"),
                 note="Both integrate Eq. 1; cvode takes about 100 times longer per map."),
        _section("Export",
                 html.Div(className="export-line", children=[
                     dcc.RadioItems(id="download-format", options=[
                         {"label": " Parquet", "value": "parquet"}, {"label": " CSV", "value": "csv"}],
                         value="parquet", inline=True),
                     html.Button("Download this map", id="download-button", n_clicks=0),
                     dcc.Download(id="download"),
                 ]),
                 html.Div(className="command-head", children=[
                     html.Span("The command that computes this map:"),
                     dcc.Clipboard(id="command-copy", target_id="command", title="copy the command", className="clipboard"),
                 ]),
                 html.Pre(id="command", className="command")),
    ])
    # The map before its first data: as many traces as map_data_traces gives, so that every
    # update can be a Patch of them.
    skeleton = {"data": [{"type": "heatmap", "z": []}] + [{"type": "scatter", "x": [], "y": []}] * 3,
                "layout": {"xaxis": {"title": {"text": "drive frequency f/f0"}},
                           "yaxis": {"title": {"text": "phase offset φ [rad]"}},
                           "margin": {"l": 60, "r": 10, "t": 36, "b": 48}, "uirevision": "map",
                           "hovermode": "closest", "hoverdistance": 6, "clickmode": "event", "plot_bgcolor": "#ffffff",
                           "legend": {"orientation": "h", "x": 0, "y": -0.16, "font": {"size": 11},
                                      "bgcolor": "#d9d9d9"}}}
    main = html.Main(className="views", children=[
        html.Div(id="page-msg", className="banner", role="alert"),
        html.Div(className="map-head", children=[
            html.H2("Jump height over drive frequency and phase", className="nowrap"),
            html.Span(className="timing", children=[
                html.Span(id="timing"), " · drawn ", html.Span("–", id="draw-ms"), " ms after the request"]),
        ]),
        dcc.Graph(id="map", figure=skeleton, className="map", config={"displaylogo": False, "scrollZoom": False}),
        html.Div(id="optima", className="optima"),
        html.Div(className="case-head", children=[
            html.H2("The selected jump"),
            dcc.RadioItems(id="select-mode", options=[
                {"label": " on click", "value": "click"}, {"label": " on hover", "value": "hover"}],
                value="click", inline=True, className="select-mode"),
            html.Span(id="case-timing", className="timing"),
        ]),
        html.Div(className="case", children=[
            dcc.Graph(id="case", className="case-figure", config={"displaylogo": False},
                      figure={"data": [], "layout": {"margin": {"l": 60, "r": 10, "t": 34, "b": 40}}}),
            html.Div(id="case-numbers", className="numbers"),
        ]),
        html.P("Shaded: the robot in the air. Dotted: the actuator stops (t = N/f). P_def: deformation power "
               "(centre-of-mass frame); P_ext: power of the external forces. The motor's force and power "
               "appear here once the engine computes them.", className="note"),
    ])
    return html.Div(className="page", children=[
        html.Header(className="top", children=[
            html.H1("liftoff explore"),
            html.Span("Aguilar et al., PRL 2012: a spring-mass robot jumps from one sine cycle of its actuator. "
                      "Drag a slider: the map redraws. Click a cell: its jump appears below.", className="lede"),
        ]),
        html.Div(className="body", children=[controls, main]),
        dcc.Store(id="settings"),
        dcc.Store(id="selected"),
        dcc.Store(id="pick"),
    ])


def _numbers_table(case) -> html.Table:
    f0 = case.f0
    inputs = [
        ("frequency", "f", "Hz", case.frequency, f"{case.frequency:.4g}"),
        ("f_ratio", "f/f0", "", case.frequency / f0, f"{case.frequency / f0:.4g}"),
        ("phase", "φ", "rad", case.phase, f"{case.phase:.4g} ({format_phase(case.phase)})"),
        ("amplitude", "A", "mm", case.amplitude, f"{case.amplitude * 1e3:.4g}"),
        ("cycles", "N", "", case.cycles, f"{case.cycles:g}"),
    ]

    def row(field: str, label: str, unit: str, value: Any, shown: str, kind: str) -> html.Tr:
        raw = repr(value) if isinstance(value, float) else str(value)
        return html.Tr(className=kind, children=[
            html.Th(label), html.Td(shown, className="value", **{"data-field": field, "data-value": raw}),
            html.Td(unit, className="unit")])

    rows = [row(*item, "input") for item in inputs] + [row(*item, "result") for item in case.numbers]
    if case.result.status != "ok" and case.result.message:
        rows.append(html.Tr([html.Th("message"), html.Td(case.result.message, colSpan=2)]))
    return html.Table(html.Tbody(rows), id="case-table")


def _optima_text(data) -> list:
    parts: list = []
    for name, row in data.best.items():
        times_a = f" ({row['h_max'] / data.settings.amplitude:.1f} A)" if data.settings.amplitude > 0 else ""
        parts.append(html.Span(className=f"best best-{name}", children=[
            html.B(f"{name} optimum: "),
            f"{row['h_max'] * 1e3:.1f} mm{times_a} at f/f0 = {row['frequency'] / data.f0:.3f}, "
            f"φ = {format_phase(row['phase'])}",
        ]))
    if not parts:
        parts.append(html.Span("No case of this map lifts off."))
    return parts


def _command(settings: Settings) -> str:
    if settings.is_paper_robot():
        return sweep_command(settings)
    return ("# liftoff sweep runs the paper's robot only; this map's robot needs Python:\n"
            + python_snippet(settings))


def create_app() -> dash.Dash:
    """The explore app (not started: see liftoff.explore.serve)."""
    hooks = {"request_pre": "(payload) => window.liftoffExplore.requestPre(payload)",  # assets/timing.js
             "request_post": "(payload, response) => window.liftoffExplore.requestPost(payload, response)"}
    app = dash.Dash(__name__, title="liftoff explore", assets_folder=str(ASSETS), update_title=None,
                    serve_locally=True, hooks=hooks)
    app.layout = _layout()

    for knob in KNOBS:
        app.clientside_callback(
            _SYNC_JS % {"slider": f"{knob.name}-slider", "input": knob.name, "low": knob.low, "high": knob.high},
            Output(f"{knob.name}-slider", "value"), Output(knob.name, "value"),
            Input(f"{knob.name}-slider", "value"), Input(knob.name, "value"),
        )

    message_outputs = [Output(f"{t}-msg", "children") for t in MESSAGE_TARGETS]

    @app.callback(
        Output("map", "figure"), Output("settings", "data"), Output("timing", "children"),
        Output("command", "children"), Output("optima", "children"), Output("page-msg", "children"),
        *message_outputs,
        *[Input(i, "value") for i in INPUT_IDS],
        State("selected", "data"),
    )
    def update(*args):
        start = time.perf_counter()
        values = dict(zip(INPUT_IDS, args[:len(INPUT_IDS)]))
        selected = args[len(INPUT_IDS)]
        messages = {t: "" for t in MESSAGE_TARGETS}
        keep = [no_update] * 5

        def answer(head: list, page: str) -> list:
            return head + [page] + [messages[t] for t in MESSAGE_TARGETS]

        try:
            parsed = parse(values)
            if parsed.errors:
                messages.update({t: m for t, m in parsed.errors.items() if t in messages})
                others = [m for t, m in parsed.errors.items() if t not in messages]
                return answer(keep, " ".join(others) or "The map shows the last valid values: fix the marked value.")
            settings = parsed.settings
            try:
                data = compute_map(settings)
            except ValueError as error:  # the sweep's own checks: amplitude, cycles, frequency, phase
                text = str(error).splitlines()[0]
                target = _target(text)
                if target in messages:
                    messages[target] = text
                    return answer(keep, "The map shows the last valid values: fix the marked value.")
                return answer(keep, text)
            mark = None
            if selected:
                mark = nearest_cell(settings, selected["frequency"], selected["phase"])
            patch = Patch()
            for index, trace in enumerate(map_data_traces(data)):
                patch["data"][index] = trace
            layers = map_layers(data, mark)
            patch["layout"]["shapes"] = layers["shapes"]
            patch["layout"]["annotations"] = layers["annotations"]
            patch["layout"]["yaxis"].update(_phase_ticks(settings.phase))
            unfinished = ", ".join(f"{n} {status}" for status, n in data.unfinished.items())
            page = f"Cases that did not end normally: {unfinished}." if unfinished else ""
            elapsed = (time.perf_counter() - start) * 1e3
            timing = html.Span(f"{len(data.frame)} jumps · sweep {data.sweep_s * 1e3:.0f} ms · "
                               f"update {elapsed:.0f} ms on the server",
                               **{"data-sweep-ms": f"{data.sweep_s * 1e3:.3f}", "data-update-ms": f"{elapsed:.3f}"})
            store = settings.to_store()
            top = data.frame.loc[data.frame["h_max"].idxmax()]
            store["highest"] = {"frequency": float(top["frequency"]), "phase": float(top["phase"])}
            return answer([patch, store, timing, _command(settings), _optima_text(data)], page)
        except Exception as error:  # never a traceback on the page: one line there, the traceback in the log
            log.exception("update failed")
            return answer(keep, f"Internal error ({type(error).__name__}): the map was not updated; "
                                f"the server's log has the details.")

    app.clientside_callback(_PICK_JS, Output("pick", "data"), Input("map", "clickData"), Input("map", "hoverData"),
                            State("select-mode", "value"), prevent_initial_call=True)

    @app.callback(
        Output("case", "figure"), Output("case-numbers", "children"), Output("selected", "data"),
        Output("map", "figure", allow_duplicate=True), Output("case-timing", "children"),
        Input("pick", "data"), Input("settings", "data"), State("selected", "data"),
        prevent_initial_call=True,
    )
    def select(pick, stored, selected):
        nothing = [no_update] * 5
        try:
            if not stored:
                return nothing
            trigger = dash.ctx.triggered_id
            settings = Settings.from_store(stored)
            f0 = settings.make_robot().f0
            if trigger == "pick":
                if not pick:
                    return nothing
                frequency, phase = nearest_cell(settings, float(pick["x"]) * f0, float(pick["y"]))
            elif selected:
                frequency, phase = nearest_cell(settings, selected["frequency"], selected["phase"])
            else:  # a first map: show its highest jump
                frequency, phase = stored["highest"]["frequency"], stored["highest"]["phase"]
            if selected and trigger == "pick" and (frequency, phase) == (selected["frequency"], selected["phase"]):
                return nothing
            case = case_data(settings, frequency, phase)
            marker = Patch()
            marker["layout"]["shapes"][SELECTED_SHAPE] = selected_shape(settings, f0, (frequency, phase))
            timing = f"simulated in {case.seconds * 1e3:.1f} ms"
            return [case_figure(case), _numbers_table(case), {"frequency": frequency, "phase": phase}, marker, timing]
        except Exception as error:
            log.exception("select failed")
            return [no_update, html.P(f"Internal error ({type(error).__name__}): the server's log has the details.",
                                      className="msg"), no_update, no_update, no_update]

    @app.callback(
        Output("download", "data"), Output("page-msg", "children", allow_duplicate=True),
        Input("download-button", "n_clicks"), State("download-format", "value"), State("settings", "data"),
        prevent_initial_call=True,
    )
    def download(clicks, fmt, stored):
        try:
            if not clicks or not stored:
                return no_update, no_update
            data = compute_map(Settings.from_store(stored))
            suffix = "parquet" if fmt == "parquet" else "csv"
            return dcc.send_bytes(table_bytes(data.frame, suffix), f"liftoff-map.{suffix}"), ""
        except Exception as error:
            log.exception("download failed")
            return no_update, f"Internal error ({type(error).__name__}): no download; the server's log has the details."

    return app
