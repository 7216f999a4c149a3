"""The Panel application of `wavegrity explore` (one :class:`Explorer` per browser session).

The page: a sidebar of controls built from the case schema (one card per
section, see :mod:`.controls`), "Load case" and "Save case", the status of
the computation with its progress; the views: the animated X-frame in the
waves (Bokeh, animated in the browser by a CustomJS callback on the frame
slider), the time series, the power with its bounds and flags, and the live
sweep.

Every change of a control bumps the session's *generation* and hands the
raw case to the session's worker thread. The worker waits a short debounce,
takes only the newest request (older ones are dropped, never queued),
validates it with the library, simulates, pushes the views to the page,
then runs the sweep; between stages and on every progress step it checks
the generation and abandons a computation a newer change has superseded.
Computations of all sessions share one lock (the compiled kernel runs one
batch at a time). The worker never touches the Bokeh document: it hands each
update to the session's event loop (:meth:`Explorer._push`). Library errors
(:class:`~wavegrity.errors.WavegrityError`) are shown in the page as the
library worded them.
"""

from __future__ import annotations

import asyncio
import copy
import html
import io
import logging
import math
import threading
import time
import traceback
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
import panel as pn
from bokeh.layouts import column as bk_column
from bokeh.layouts import row as bk_row
from bokeh.models import ColumnDataSource, CustomJS, HoverTool, Label, Range1d, Slider, Span, Toggle
from bokeh.plotting import figure
from panel.io.state import set_curdoc

from ..errors import WavegrityError
from ..flags import RUN_FLAG_BITS as FLAGS
from .compute import N_SWEEP, Superseded, simulate_views, sweep_views
from .controls import PRIMARY, Control, controls, visible
from .state import case_of, from_toml, to_toml

__all__ = ["Explorer", "DEBOUNCE", "COMPUTE_LOCK"]

log = logging.getLogger("wavegrity.explore")

#: Seconds a change waits for a newer one before the computation starts.
DEBOUNCE = 0.03
#: One computation at a time in the process (the compiled batch kernel is not re-entrant across threads).
COMPUTE_LOCK = threading.Lock()

_UNSET = "(default)"
_TIME_AXIS = "time (s)"


def _css_name(dotted: str) -> str:
    return dotted.replace(".", "-")


def _fmt(v, unit="", digits=4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:.{digits}g} {unit}".strip()


def _title(cls, text: str) -> dict:
    """The widget's title keyword: ``label`` (Panel >= 1.9), else ``name``."""
    return {"label": text} if "label" in cls.param and cls is not pn.widgets.FileDownload else {"name": text}


def _primary(cls) -> dict:
    return {"color": "primary"} if "color" in cls.param else {"button_type": "primary"}


def _nice_step(span: float) -> float:
    raw = span / 200.0
    if raw <= 0:
        return 0.01
    mag = 10 ** math.floor(math.log10(raw))
    for m in (1, 2, 5, 10):
        if raw <= m * mag:
            return m * mag
    return 10 * mag


# ----------------------------------------------------------------- controls


class ControlWidget:
    """The widget(s) of one schema key; ``on_change(dotted, value)`` on a user change (None: unset)."""

    def __init__(self, control: Control, value, data: dict, on_change):
        self.control = control
        self.on_change = on_change
        self._quiet = False
        c = control
        css = _css_name(c.dotted)
        desc = f"{c.help} (valid: {c.range_text})" + ("; unset: the library's default" if c.optional else "")
        self.slider = self.field = None
        if c.kind == "choice":
            options = ([_UNSET] if c.optional else []) + list(c.check)
            self.field = pn.widgets.Select(
                **_title(pn.widgets.Select, c.label),
                options=options,
                value=_UNSET if value is None else value,
                description=desc,
                css_classes=[f"wg-field-{css}"],
                sizing_mode="stretch_width",
            )
            self.field.param.watch(self._from_field, "value")
            self.panel = self.field
        elif c.kind == "bool":
            self.field = pn.widgets.Checkbox(
                **_title(pn.widgets.Checkbox, c.label), value=bool(value), css_classes=[f"wg-field-{css}"]
            )
            self.field.param.watch(self._from_field, "value")
            self.panel = pn.Row(self.field, pn.widgets.TooltipIcon(value=desc))
        elif c.kind == "text":
            self.field = pn.widgets.TextInput(
                **_title(pn.widgets.TextInput, c.label),
                value=value or "",
                placeholder=_UNSET if c.optional else "",
                description=desc,
                css_classes=[f"wg-field-{css}"],
                sizing_mode="stretch_width",
            )
            self.field.param.watch(self._from_field, "value")
            self.panel = self.field
        else:
            lo, hi = c.slider_range(data, value)
            integer = c.kind == "int"
            Slider_ = pn.widgets.IntSlider if integer else pn.widgets.FloatSlider
            Field_ = pn.widgets.IntInput if integer else pn.widgets.FloatInput
            start_val = lo if value is None else value
            kw = {} if integer else {"step": _nice_step(hi - lo)}
            self.slider = Slider_(
                **_title(Slider_, c.label),
                start=lo,
                end=hi,
                value=min(max(start_val, lo), hi),
                show_value=False,
                css_classes=[f"wg-slider-{css}"],
                sizing_mode="stretch_width",
                margin=(2, 5),
                **kw,
            )
            fkw = {} if integer else {"step": _nice_step(hi - lo)}
            self.field = Field_(
                value=value,
                start=c.low,
                placeholder=_UNSET if c.optional else "",
                description=desc,
                css_classes=[f"wg-field-{css}"],
                width=105,
                margin=(18, 5, 2, 0),
                **fkw,
            )
            self.slider.param.watch(self._from_slider, "value")
            self.field.param.watch(self._from_field, "value")
            self.panel = pn.Row(self.slider, self.field, sizing_mode="stretch_width", margin=0)

    # user changes
    def _from_slider(self, event):
        if self._quiet:
            return
        v = event.new
        v = (
            int(v) if self.control.kind == "int" else float(f"{float(v):.12g}")
        )  # no 0.30000000000000004 from the step grid
        self._set(self.field, value=v)
        self.on_change(self.control.dotted, v)

    def _from_field(self, event):
        if self._quiet:
            return
        c, v = self.control, event.new
        if c.kind == "choice":
            v = None if v == _UNSET else v
        elif c.kind == "text":
            v = v if v else (None if c.optional else "")
        elif c.kind == "bool":
            v = bool(v)
        elif v is not None:
            if isinstance(v, float) and math.isnan(v):
                v = None
            else:
                v = int(v) if c.kind == "int" else float(v)
                if self.slider is not None and math.isfinite(v):
                    self._show_on_slider(v)
        self.on_change(c.dotted, v)

    def _show_on_slider(self, v):
        """Move the slider to ``v``, widening its span to hold it."""
        lo, hi = min(self.slider.start, v), max(self.slider.end, v)
        if (lo, hi) != (self.slider.start, self.slider.end):
            if self.control.kind == "int":
                self._set(self.slider, start=int(lo), end=int(hi))
            else:
                self._set(self.slider, start=lo, end=hi, step=_nice_step(hi - lo))
        self._set(self.slider, value=v)

    def _set(self, widget, **values):
        """Update a widget without calling back."""
        quiet, self._quiet = self._quiet, True
        try:
            widget.param.update(**values)
        finally:
            self._quiet = quiet

    # programmatic
    def set_value(self, value, data: dict):
        """Show ``value`` (a loaded case, a refused value undone), without calling back."""
        c = self.control
        if c.kind == "choice":
            self._set(self.field, value=_UNSET if value is None else value)
        elif c.kind == "bool":
            self._set(self.field, value=bool(value))
        elif c.kind == "text":
            self._set(self.field, value=value or "")
        else:
            lo, hi = c.slider_range(data, value)
            kw = {} if c.kind == "int" else {"step": _nice_step(hi - lo)}
            self._set(self.slider, start=lo, end=hi, value=min(max(lo if value is None else value, lo), hi), **kw)
            self._set(self.field, value=value)

    @property
    def span(self):
        """(start, end) of the slider: the span of the live sweep."""
        return (self.slider.start, self.slider.end) if self.slider is not None else None


# ----------------------------------------------------------------- the animation


_POSE_JS = r"""
const F = frames.data, S = scene.data;
const n = F.t ? F.t.length : 0;
if (n == 0 || !S.mech) { return; }
const i = Math.min(Math.max(Math.round(slider.value), 0), n - 1);
const mech = S.mech[0] > 0, L0 = S.base_length[0], Z = S.height[0], d = S.draft[0];
const nx = S.n_surface[0], X = grid.data.x, E = surf.data.eta;
const wx = [], wy = [];
for (let j = 0; j < nx; j++) { wx.push(X[j]); wy.push(S.water[0] + E[i * nx + j]); }
water.data = {x: wx.concat([S.xmax[0], S.xmin[0]]), y: wy.concat([S.ymin[0], S.ymin[0]])};
const p1 = [F.p1x[i], F.p1z[i]], p2 = [F.p2x[i], F.p2z[i]];
let ux = p2[0] - p1[0], uz = p2[1] - p1[1];
const len = Math.hypot(ux, uz) || 1; ux /= len; uz /= len;
const vx = uz, vz = -ux;   // normal, up at the rest pose
const below = [-d * vx, -d * vz], above = [(Z - d) * vx, (Z - d) * vz];
fl.data = {x: [p1[0] + below[0], p2[0] + below[0], p2[0] + above[0], p1[0] + above[0]],
           z: [p1[1] + below[1], p2[1] + below[1], p2[1] + above[1], p1[1] + above[1]]};
function zig(a, b, coils, amp) {
  const dx = b[0] - a[0], dz = b[1] - a[1], l = Math.hypot(dx, dz);
  if (!l) { return [[a[0]], [a[1]]]; }
  const nx_ = -dz / l, nz_ = dx / l, m = 2 * coils + 3, xs = [], zs = [];
  for (let k = 0; k < m; k++) {
    const s = k / (m - 1), o = (k > 1 && k < m - 2) ? amp * ((k % 2 == 0) ? 1 : -1) : 0;
    xs.push(a[0] + s * dx + o * nx_); zs.push(a[1] + s * dz + o * nz_);
  }
  return [xs, zs];
}
const O = [0, 0], R = [L0, 0];
const lab_x = [S.xmin[0] + 0.03 * (S.xmax[0] - S.xmin[0])], lab_y = [S.ymax[0] - 0.08 * (S.ymax[0] - S.ymin[0])];
const lab_t = ["t = " + F.t[i].toFixed(2) + " s"], lab_c = ["#222"];
if (mech) {
  bars.data = {xs: [[O[0], R[0]], [O[0], p1[0]], [p2[0], R[0]], [p1[0], p2[0]]],
               ys: [[O[1], R[1]], [O[1], p1[1]], [p2[1], R[1]], [p1[1], p2[1]]],
               color: ["#444444", "#d62728", "#ff7f0e", "#1f4e9c"], width: [7, 3, 3, 6]};
  const amp = 0.03 * S.length[0], tmax = Math.max(S.tmax[0], 1e-9);
  const A = zig(O, p2, 8, amp), B = zig(R, p1, 8, amp);
  const sa = F.slack_a[i] > 0, sb = F.slack_b[i] > 0;
  ties.data = {xs: [A[0], B[0]], ys: [A[1], B[1]],
               color: [sa ? "#9e9e9e" : "#2ca02c", sb ? "#9e9e9e" : "#9467bd"],
               width: [1 + 3 * Math.min(F.ta[i] / tmax, 1), 1 + 3 * Math.min(F.tb[i] / tmax, 1)],
               dash: [sa ? [5, 4] : [], sb ? [5, 4] : []]};
  lab_x.push(0.5 * (O[0] + p2[0]) - 0.12 * L0, 0.5 * (R[0] + p1[0]) + 0.02 * L0);
  lab_y.push(0.5 * (O[1] + p2[1]), 0.5 * (R[1] + p1[1]));
  lab_t.push(sa ? "A slack" : "A " + F.ta[i].toFixed(0) + " N", sb ? "B slack" : "B " + F.tb[i].toFixed(0) + " N");
  lab_c.push(sa ? "#c62828" : "#2ca02c", sb ? "#c62828" : "#9467bd");
  joints.data = {x: [O[0], R[0], p1[0], p2[0]], z: [O[1], R[1], p1[1], p2[1]]};
} else {
  bars.data = {xs: [], ys: [], color: [], width: []};
  ties.data = {xs: [], ys: [], color: [], width: [], dash: []};
  joints.data = {x: [], z: []};
}
point.data = {x: [F.px[i]], z: [F.pz[i]]};
labels.data = {x: lab_x, y: lab_y, text: lab_t, color: lab_c};
for (const sp of spans) { sp.location = F.t[i]; }
"""

_PLAY_JS = r"""
if (toggle.active) {
  const dt = Math.max(30, Math.round(1000 * (scene.data.frame_dt ? scene.data.frame_dt[0] : 0.05)));
  toggle.label = "❚❚ pause";
  window._wg_timer = setInterval(() => {
    slider.value = slider.value >= slider.end ? slider.start : slider.value + 1;
  }, dt);
} else {
  toggle.label = "▶ play";
  if (window._wg_timer) { clearInterval(window._wg_timer); window._wg_timer = null; }
}
"""


def _assign(source: ColumnDataSource, data: dict) -> None:
    """Replace the data of ``source`` unless it is equal (then nothing is sent to the page)."""
    old = source.data
    if set(old) == set(data) and all(np.array_equal(np.asarray(old[k]), np.asarray(data[k])) for k in data):
        return
    source.data = dict(data)


def _empty(*cols):
    return {c: [] for c in cols}


def _time_figure(title: str, height: int = 165, **kw):
    """A plot over time, in the column of time plots (560 px wide, pan and zoom in time only)."""
    return figure(
        title=title, width=560, height=height, tools="xpan,xwheel_zoom,reset,save", toolbar_location="right", **kw
    )


def _corner_legend(fig) -> None:
    """The legend of a plot of the page: top left, small, half transparent."""
    fig.legend.location = "top_left"
    fig.legend.label_text_font_size = "9px"
    fig.legend.background_fill_alpha = 0.5


@dataclass
class _Request:
    generation: int
    raw: dict
    source: str
    sweep: tuple | None  # (Control, lo, hi)


class Explorer:
    """One session of the explorer: state, widgets, views, and the worker that computes.

    ``doc``: the Bokeh document of the session (None: compute synchronously, for tests and benchmarks).
    """

    def __init__(self, raw: dict, source: str = "", doc=None, start_worker: bool = True):
        self.raw = copy.deepcopy(raw)
        self.source = source
        self.doc = doc
        # The session's event loop, the one this constructor runs on (Bokeh builds a session's
        # document there): :meth:`_push` hands the worker's updates to it.
        self._loop = asyncio.get_running_loop() if doc is not None else None
        self.generation = 0
        self.finished = 0
        self._shown_sim = -1
        self._shown_sweep = -1
        self._pending: _Request | None = None
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._closed = False
        self.last_error = ""
        self.timings: dict[str, float] = {}
        try:
            data = case_of(self.raw, source).data
        except WavegrityError:
            data = {s: dict(v) for s, v in self.raw.items()}
        self.controls = controls()
        self.widgets: dict[str, ControlWidget] = {}
        for c in self.controls:
            self.widgets[c.dotted] = ControlWidget(c, self._shown_value(c, data), data, self.on_change)
        numeric = [c.dotted for c in self.controls if c.numeric]
        self.sweep_key = "pto.damping" if "pto.damping" in numeric else numeric[0]
        self._build_views()
        self._update_visibility(data)
        self._update_toml()
        self._worker = None
        if start_worker:
            self._worker = threading.Thread(target=self._run, name="wavegrity-explore-worker", daemon=True)
            self._worker.start()

    # ------------------------------------------------------------- layout

    def _build_views(self):
        """Build the page's widgets, data sources, plots, animation callbacks and layout, one section
        at a time (in the order they have always been made: the page's model ids stay as they were)."""
        self._build_status_panes()
        self._build_case_widgets()
        self._build_sources()
        anim = self._build_scene()
        series = self._build_time_series()
        power = self._build_power_plot(series[0].x_range)
        self._add_time_cursors((*series, power))
        sweep = self._build_sweep_plot()
        self._link_animation()
        self._build_layout(anim, series, power, sweep)

    def _build_status_panes(self):
        """The status line and progress bar, the error banner above the views, and the pane beside
        the power plot (headline numbers, bounds, validity flags and notes: :meth:`_render_power`)."""
        self.status = pn.pane.HTML(self._status_html("busy", "starting"), sizing_mode="stretch_width", margin=(0, 5))
        self.progress = pn.indicators.Progress(
            value=-1, max=100, active=True, bar_color="primary", sizing_mode="stretch_width", height=12, margin=(0, 5)
        )
        self.error = pn.pane.HTML(
            "",
            visible=False,
            sizing_mode="stretch_width",
            styles={
                "color": "#8a1c1c",
                "background": "#fdecea",
                "border": "1px solid #f5c2c0",
                "border-radius": "4px",
                "padding": "4px 8px",
            },
        )
        self.power = pn.pane.HTML("", width=330, margin=(5, 10))

    def _build_case_widgets(self):
        """The sidebar's case widgets: the pane of the case's TOML (its card is made with the
        sidebar), "Load case", "Save case" and the choice of the live sweep's control."""
        self.toml_pane = pn.pane.HTML("", width=370, height=400, styles={"overflow": "auto"})
        self.load = pn.widgets.FileInput(
            accept=".toml", multiple=False, css_classes=["wg-load"], sizing_mode="stretch_width"
        )
        self.load.param.watch(self._on_load, "value")
        self.save = pn.widgets.FileDownload(
            callback=self._save_file,
            filename=self._filename(),
            label="Save case",
            **_primary(pn.widgets.FileDownload),
            css_classes=["wg-save"],
            sizing_mode="stretch_width",
        )
        self.sweep_select = pn.widgets.Select(
            **_title(pn.widgets.Select, "Live sweep over (the control last moved)"),
            options=[c.dotted for c in self.controls if c.numeric],
            value=self.sweep_key,
            css_classes=["wg-sweep-key"],
            sizing_mode="stretch_width",
        )
        self.sweep_select.param.watch(self._on_sweep_key, "value")

    def _build_sources(self):
        """The data sources of every plot, empty until the first result (the named ones are read
        by the browser tests, ``wg-case`` holds the case's TOML as data)."""
        self.src_series = ColumnDataSource(
            _empty("t", "surge", "heave", "pitch", "s2", "s5", "p_abs", "p_wave", "eta"), name="wg-series"
        )
        self.src_periods = ColumnDataSource(_empty("t_end", "p"), name="wg-periods")
        self.src_frames = ColumnDataSource(
            _empty("t", "p1x", "p1z", "p2x", "p2z", "px", "pz", "ta", "tb", "slack_a", "slack_b", "la", "lb"),
            name="wg-frames",
        )
        self.src_surface = ColumnDataSource({"eta": []}, name="wg-surface")
        self.src_grid = ColumnDataSource({"x": []}, name="wg-grid")
        self.src_scene = ColumnDataSource({}, name="wg-scene")
        self.src_water = ColumnDataSource(_empty("x", "y"), name="wg-water")
        self.src_float = ColumnDataSource(_empty("x", "z"))
        self.src_bars = ColumnDataSource(_empty("xs", "ys", "color", "width"))
        self.src_ties = ColumnDataSource(_empty("xs", "ys", "color", "width", "dash"), name="wg-ties")
        self.src_joints = ColumnDataSource(_empty("x", "z"), name="wg-joints")
        self.src_point = ColumnDataSource(_empty("x", "z"))
        self.src_labels = ColumnDataSource(_empty("x", "y", "text", "color"), name="wg-labels")
        self.src_case = ColumnDataSource({"toml": [""]}, name="wg-case")
        self.src_sweep = ColumnDataSource(_empty("x", "p", "budal", "pal", "flagged", "flags"), name="wg-sweep")
        self.src_sweep_bad = ColumnDataSource(_empty("x", "p", "flags"))
        self.src_current = ColumnDataSource(_empty("x", "p"), name="wg-sweep-current")

    def _build_scene(self):
        """The animated scene: the X-frame (or the float alone) in the waves, with its legend below,
        the ▶ play toggle and the frame slider. Returns the figure; :meth:`_link_animation` moves it."""
        self.x_range, self.y_range = Range1d(-2, 8), Range1d(-1, 9)
        anim = figure(
            width=560,
            height=430,
            x_range=self.x_range,
            y_range=self.y_range,
            match_aspect=True,
            title="X-frame in the waves",
            tools="pan,wheel_zoom,reset,save",
            toolbar_location="right",
            name="wg-animation",
        )
        anim.patch(
            "x",
            "y",
            source=self.src_water,
            fill_color="#9ecae1",
            fill_alpha=0.55,
            line_color="#2171b5",
            line_width=2,
            legend_label="free surface",
        )
        anim.patch(
            "x",
            "z",
            source=self.src_float,
            fill_color="#fdd49e",
            fill_alpha=0.9,
            line_color="#8c510a",
            legend_label="float",
        )
        anim.multi_line(
            "xs",
            "ys",
            source=self.src_ties,
            line_color="color",
            line_width="width",
            line_dash="dash",
            legend_label="ties A, B: width ∝ tension, grey dashed = slack",
        )
        anim.multi_line(
            "xs",
            "ys",
            source=self.src_bars,
            line_color="color",
            line_width="width",
            line_cap="round",
            legend_label="base, generators 1S2 (red) 4S5 (orange), platform",
        )
        anim.scatter("x", "z", source=self.src_joints, size=7, color="black")
        anim.scatter("x", "z", source=self.src_point, marker="star", size=12, color="black")
        anim.text("x", "y", text="text", text_color="color", source=self.src_labels, text_font_size="11px")
        self.anim_fig = anim
        leg = anim.legend[0]
        leg.label_text_font_size = "9px"
        leg.ncols = 2
        leg.padding = 2
        leg.spacing = 0
        leg.margin = 2
        anim.add_layout(leg, "below")
        anim.xaxis.axis_label = "x (m)"
        anim.yaxis.axis_label = "z (m)"
        self.frame_slider = Slider(
            start=0, end=1, value=0, step=1, title="frame", sizing_mode="stretch_width", name="wg-frame"
        )
        self.play = Toggle(label="▶ play", active=False, width=90, name="wg-play")
        return anim

    def _build_time_series(self):
        """The time series: surge, heave and the wave at the float; pitch; the generator strokes.
        Returns the three figures; the first one's time range is shared by the others and the power."""
        motion = _time_figure("surge, heave (from rest) and wave at the float")
        motion.line("t", "surge", source=self.src_series, color="#1f77b4", legend_label="surge (m)")
        motion.line("t", "heave", source=self.src_series, color="#d62728", legend_label="heave (m)")
        motion.line(
            "t", "eta", source=self.src_series, color="#7fbfdf", line_dash="dashed", legend_label="η at float (m)"
        )
        pitch = _time_figure("pitch", x_range=motion.x_range)
        pitch.line("t", "pitch", source=self.src_series, color="#2ca02c", legend_label="pitch (deg)")
        strokes = _time_figure("generator strokes (length from the rest pose)", x_range=motion.x_range)
        strokes.line("t", "s2", source=self.src_series, color="#d62728", legend_label="1S2 (m)")
        strokes.line("t", "s5", source=self.src_series, color="#ff7f0e", legend_label="4S5 (m)")
        return motion, pitch, strokes

    def _build_power_plot(self, x_range):
        """The absorbed power over time on ``x_range``: instantaneous, the wave-force power (hidden,
        shown from the legend), the mean of each wave period (steps and dots) and its last value
        (the dotted line ``mean_line``)."""
        power = _time_figure(
            "absorbed power: instantaneous and per-period mean", height=230, x_range=x_range, name="wg-power-plot"
        )
        power.line(
            "t",
            "p_abs",
            source=self.src_series,
            color="#6a3d9a",
            legend_label="absorbed P(t) (W)",
            name="wg-power-line",
        )
        wave_line = power.line(
            "t", "p_wave", source=self.src_series, color="#b0b0b0", legend_label="wave-force power (W)"
        )
        wave_line.visible = False
        power.step(
            "t_end",
            "p",
            source=self.src_periods,
            mode="before",
            color="#e6550d",
            line_width=2,
            legend_label="mean per period (W)",
        )
        power.scatter("t_end", "p", source=self.src_periods, color="#e6550d", size=4)
        self.mean_line = Span(location=0, dimension="width", line_color="#e6550d", line_dash="dotted")
        power.add_layout(self.mean_line)
        return power

    def _add_time_cursors(self, figures):
        """On each plot over time: the animation's time cursor (a vertical line in ``spans``), a
        horizontal legend whose entries hide their line on a click, the time axis, a small title,
        and a y range over the visible lines only."""
        self.spans = []
        for f in figures:
            sp = Span(location=0, dimension="height", line_color="#444", line_alpha=0.5)
            f.add_layout(sp)
            self.spans.append(sp)
            _corner_legend(f)
            f.legend.click_policy = "hide"
            f.legend.orientation = "horizontal"
            f.xaxis.axis_label = _TIME_AXIS
            f.title.text_font_size = "11px"
            f.y_range.only_visible = True

    def _build_sweep_plot(self):
        """The live sweep: the mean absorbed power against the sweep's control, with Budal's bound and
        the point-absorber limit, the flagged points circled (hover: which flags), the current value
        (★ and a dashed line), and a note for bounds far above the plot. Returns the figure."""
        self.sweep_y = Range1d(0, 1)
        sweep = figure(
            width=560,
            height=300,
            title="live sweep",
            y_range=self.sweep_y,
            tools="pan,wheel_zoom,reset,save",
            toolbar_location="right",
            name="wg-sweep-plot",
        )
        sweep.line("x", "budal", source=self.src_sweep, color="#999999", line_dash="dashed", legend_label="Budal bound")
        sweep.line(
            "x",
            "pal",
            source=self.src_sweep,
            color="#555555",
            line_dash="dotdash",
            legend_label="point-absorber limit (J λ/2π heave, 3 J λ/2π all modes)",
        )
        sweep.line(
            "x", "p", source=self.src_sweep, color="#6a3d9a", line_width=2, legend_label="mean absorbed power (W)"
        )
        pts = sweep.scatter("x", "p", source=self.src_sweep, color="#6a3d9a", size=5)
        sweep.scatter(
            "x",
            "p",
            source=self.src_sweep_bad,
            marker="circle",
            fill_alpha=0,
            line_color="#c62828",
            size=9,
            legend_label="flagged (hover: which)",
        )
        sweep.scatter(
            "x",
            "p",
            source=self.src_current,
            marker="star",
            size=16,
            color="#e6550d",
            line_color="black",
            legend_label="current",
        )
        self.sweep_span = Span(location=0, dimension="height", line_color="#e6550d", line_dash="dashed", line_width=1.5)
        sweep.add_layout(self.sweep_span)
        self.sweep_note = Label(
            x=8,
            y=8,
            x_units="screen",
            y_units="screen",
            text="",
            text_font_size="10px",
            text_color="#555555",
            background_fill_color="white",
            background_fill_alpha=0.7,
        )
        sweep.add_layout(self.sweep_note)
        sweep.add_tools(
            HoverTool(
                renderers=[pts], tooltips=[("value", "@x{0.[0000]}"), ("power (W)", "@p{0.[000]}"), ("flags", "@flags")]
            )
        )
        _corner_legend(sweep)
        sweep.yaxis.axis_label = "mean absorbed power (W)"
        self.sweep_fig = sweep
        return sweep

    def _link_animation(self):
        """The animation in the browser: the pose of the frame picked by the slider (on a move of the
        slider and on new frames or a new scene) and ▶ play, as CustomJS callbacks."""
        # (``case_toml`` rides along so that the page holds the case's TOML as data, for scripts and tests.)
        args = dict(
            case_toml=self.src_case,
            frames=self.src_frames,
            scene=self.src_scene,
            grid=self.src_grid,
            surf=self.src_surface,
            water=self.src_water,
            fl=self.src_float,
            bars=self.src_bars,
            ties=self.src_ties,
            joints=self.src_joints,
            point=self.src_point,
            labels=self.src_labels,
            slider=self.frame_slider,
            spans=self.spans,
        )
        pose = CustomJS(args=args, code=_POSE_JS)
        self.frame_slider.js_on_change("value", pose)
        self.src_frames.js_on_change("data", pose)
        self.src_scene.js_on_change("data", pose)
        self.play.js_on_change(
            "active",
            CustomJS(args=dict(toggle=self.play, slider=self.frame_slider, scene=self.src_scene), code=_PLAY_JS),
        )

    def _build_layout(self, anim, series, power, sweep):
        """The page (``view``): the sidebar left; right of it the header (title, status, progress,
        error), the scene beside the power pane, and the time series beside the power and sweep plots."""
        anim_block = pn.pane.Bokeh(
            bk_column(anim, bk_row(self.play, self.frame_slider, sizing_mode="stretch_width"), width=560), margin=(5, 5)
        )
        series_block = pn.pane.Bokeh(bk_column(*series), margin=(5, 5))
        right_block = pn.pane.Bokeh(bk_column(power, sweep), margin=(5, 5))
        sidebar = self._build_sidebar()
        header = pn.Column(
            pn.pane.HTML("<h2 style='margin:4px 0'>wavegrity explore</h2>", margin=(0, 5)),
            self.status,
            self.progress,
            self.error,
            sizing_mode="stretch_width",
        )
        main = pn.Column(
            header,
            pn.Row(anim_block, self.power),
            pn.Row(series_block, right_block),
        )
        self.view = pn.Row(sidebar, main, css_classes=["wg-root"])

    def _build_sidebar(self):
        """The sidebar: "Load case", "Save case", the sweep's control, one card of controls per
        section of the schema (the less used ones collapsed) and the card of the case's TOML."""
        cards = []
        for section in dict.fromkeys(c.section for c in self.controls):
            items = [self.widgets[c.dotted].panel for c in self.controls if c.section == section]
            cards.append(
                pn.Card(
                    *items,
                    title=f"[{section}]",
                    collapsed=section not in PRIMARY,
                    sizing_mode="stretch_width",
                    margin=(3, 0),
                    css_classes=[f"wg-card-{section}"],
                )
            )
        self.toml_card = pn.Card(
            self.toml_pane,
            title="Case file (TOML) of the current settings",
            collapsed=True,
            sizing_mode="stretch_width",
        )
        self.toml_card.param.watch(self._update_toml, "collapsed")
        return pn.Column(
            pn.pane.HTML("<b>Case</b>: load a TOML file, or save the current settings", margin=(0, 5)),
            self.load,
            self.save,
            self.sweep_select,
            *cards,
            self.toml_card,
            width=400,
            scroll=True,
            height=960,
            margin=(0, 10, 0, 0),
        )

    # ------------------------------------------------------------- state changes (Bokeh thread)

    def on_change(self, dotted: str, value):
        section, key = dotted.split(".")
        c = self.widgets[dotted].control
        if value is not None and not c.accepts(value):
            # Out of the key's type or range (the fields refuse these; a script might not):
            # not applied; the library's own message says why.
            trial = copy.deepcopy(self.raw)
            trial.setdefault(section, {})[key] = value
            try:
                case_of(trial, self.source)
                msg = f"{dotted}: {value!r} is not accepted ({c.range_text})"
            except WavegrityError as exc:
                msg = str(exc)
            self._show_error(msg)
            self.widgets[dotted].set_value(
                self._shown_value(c, self._data_for_visibility()), self._data_for_visibility()
            )
            return
        if value is None:
            self.raw.get(section, {}).pop(key, None)
            if section in self.raw and not self.raw[section]:
                del self.raw[section]
        else:
            self.raw.setdefault(section, {})[key] = value
            if dotted == "wave.type" and value not in ("regular",):
                self._prefill_irregular()
        if c.numeric and self.sweep_key != dotted:
            self.sweep_key = dotted
            self.sweep_select.param.update(value=dotted)
        if c.kind == "choice":
            self._update_visibility(self._data_for_visibility())
        self._update_toml()
        self.submit()

    def _prefill_irregular(self):
        """Switching to an irregular sea: H_m0 = √2 H and T_p = T when neither is given (the same energy)."""
        w = self.raw.setdefault("wave", {})
        if w.get("hm0") is None and w.get("height") is not None and "wave.hm0" in self.widgets:
            w["hm0"] = round(math.sqrt(2.0) * float(w["height"]), 6)
            self.widgets["wave.hm0"].set_value(w["hm0"], self._data_for_visibility())
        if w.get("tp") is None and w.get("te") is None and w.get("period") is not None and "wave.tp" in self.widgets:
            w["tp"] = float(w["period"])
            self.widgets["wave.tp"].set_value(w["tp"], self._data_for_visibility())

    def _shown_value(self, c: Control, data: dict):
        """What a control shows: the value the case sets, else the library's default (None: computed)."""
        given = self.raw.get(c.section, {}).get(c.key)
        if given is not None:
            return given
        value = data.get(c.section, {}).get(c.key)
        if value is None and not c.required and c.default is not None:
            value = c.default
        return value

    def _data_for_visibility(self) -> dict:
        data = {}
        for c in self.controls:
            v = self.raw.get(c.section, {}).get(c.key, c.default if not c.required else None)
            data.setdefault(c.section, {})[c.key] = v
        return data

    def _update_visibility(self, data: dict):
        for c in self.controls:
            self.widgets[c.dotted].panel.visible = visible(c, data)

    def _on_sweep_key(self, event):
        if event.new != self.sweep_key:
            self.sweep_key = event.new
            self.submit()

    def _filename(self) -> str:
        stem = Path(self.source).stem if self.source else "case"
        return f"{stem}-explore.toml"

    def toml_text(self) -> str:
        try:
            case = case_of(self.raw, self.source)
        except WavegrityError:
            case = None
        return to_toml(self.raw, case)

    def _save_file(self):
        return io.BytesIO(self.toml_text().encode())

    def _update_toml(self, *_):
        text = self.toml_text()
        self.src_case.data = {"toml": [text]}  # data only: no layout work in the page
        if not self.toml_card.collapsed:  # the visible copy, only while its card is open
            self.toml_pane.object = f"<pre data-wg='case-toml' style='font-size:11px;white-space:pre-wrap;margin:0'>{html.escape(text)}</pre>"

    def _on_load(self, event):
        if not event.new:
            return
        name = self.load.filename or "uploaded.toml"
        try:
            raw = from_toml(event.new.decode("utf-8", errors="replace"), name)
            source = str(Path.cwd() / Path(name).name)
            data = case_of(raw, source).data
        except WavegrityError as exc:
            self._show_error(str(exc))
            return
        self.load_raw(raw, source, data)

    def load_raw(self, raw: dict, source: str, data: dict | None = None):
        """Replace the state by a case (every widget shows its value) and recompute."""
        self.raw = copy.deepcopy(raw)
        self.source = source
        data = data if data is not None else case_of(raw, source).data
        for c in self.controls:
            self.widgets[c.dotted].set_value(self._shown_value(c, data), data)
        self.save.filename = self._filename()
        self._update_visibility(data)
        self._update_toml()
        self.submit()

    # ------------------------------------------------------------- the worker

    def submit(self) -> int:
        """Queue the current state for computation (replacing any request not yet started)."""
        self.generation += 1
        sweep = None
        w = self.widgets.get(self.sweep_key)
        if w is not None and w.span is not None:
            sweep = (w.control, *w.span)
        req = _Request(self.generation, copy.deepcopy(self.raw), self.source, sweep)
        self.status.object = self._status_html("busy", "waiting to compute")
        with self._lock:
            self._pending = req
        self._wake.set()
        return self.generation

    def close(self):
        self._closed = True
        self._wake.set()

    def _run(self):
        while not self._closed:
            self._wake.wait()
            self._wake.clear()
            if self._closed:
                break
            time.sleep(DEBOUNCE)
            with self._lock:
                req, self._pending = self._pending, None
            if req is None:
                continue
            try:
                self.compute(req)
            except Exception:  # a bug, not the user's input: keep serving, and say so
                log.error("explorer computation failed:\n%s", traceback.format_exc())
                self._push(self._apply_error, req.generation, "internal error of the explorer (see the server log)")

    def _check(self, req):
        if self._closed or self.generation != req.generation:
            raise Superseded

    def _push(self, fn, *args):
        """Run ``fn(*args)`` on the session's event loop (now, without a document); from any thread.

        The worker never touches the document itself. Bokeh's ``add_next_tick_callback`` tells the
        server session of the new callback with an event. While the loop thread holds the document
        (every update is applied under a hold) that event goes to the list of held events, which
        the hold's exit on the loop (Panel's ``unlocked``, or its dispatch of an unconnected
        document's events, then Bokeh's ``unhold``) copies and replaces without a lock the worker
        takes: an event added from another thread in that instant is lost, and its callback never
        runs (a lost last update left the page "busy" for good), or runs late, out of order. And
        when the document is not held, the call runs the session's change callbacks on the
        worker's thread. So the update goes to the loop thread through the loop's thread-safe
        ``call_soon_threadsafe``, and :meth:`_schedule` adds the callback there, in order.
        """
        if self.doc is None:
            fn(*args)
            return
        try:
            self._loop.call_soon_threadsafe(self._schedule, fn, args)
        except RuntimeError:  # the loop is closed: the server is stopping, the page is gone
            pass

    def _schedule(self, fn, args):
        """On the loop thread: run ``fn(*args)`` as the document's next-tick callback (under its lock)."""
        if self._closed or self.doc.session_context is None:  # the session is gone, its document destroyed
            return
        self.doc.add_next_tick_callback(partial(self._in_doc, fn, *args))

    def _in_doc(self, fn, *args):
        # With the document as Panel's current one, Panel applies the changes now, in order,
        # instead of scheduling them behind this callback.
        with set_curdoc(self.doc), pn.io.hold(self.doc):  # one message to the page per stage
            fn(*args)

    def compute(self, req: _Request | None = None):
        """Compute ``req`` (default: the current state) and show it; synchronous."""
        if req is None:
            self.generation += 1
            w = self.widgets.get(self.sweep_key)
            req = _Request(
                self.generation, copy.deepcopy(self.raw), self.source, (w.control, *w.span) if w and w.span else None
            )
        check = partial(self._check, req)
        t0 = time.perf_counter()
        with COMPUTE_LOCK:
            try:
                check()
                self._push(self._apply_status, req.generation, "busy", "simulating", -1)
                case = case_of(req.raw, req.source)
                sim = simulate_views(case, check)
                t1 = time.perf_counter()
                self._push(self._apply_sim, req.generation, sim)
                t2 = time.perf_counter()
                sw = None
                if req.sweep is not None:
                    control, lo, hi = req.sweep
                    last = [0.0]

                    def progress(done, total):
                        now = time.perf_counter()
                        if now - last[0] > 0.1:
                            last[0] = now
                            self._push(
                                self._apply_status,
                                req.generation,
                                "busy",
                                f"live sweep of {control.dotted}: {done}/{total}",
                                int(100 * done / max(total, 1)),
                            )

                    sw = sweep_views(case, req.raw, req.source, control, lo, hi, N_SWEEP, progress, check)
                t3 = time.perf_counter()
                # Before the push: the status "up to date (… s)" shows this computation's time.
                self.timings = {"simulate": t1 - t0, "apply_simulate": t2 - t1, "sweep": t3 - t2, "total": t3 - t0}
                self._push(self._apply_sweep, req.generation, sw, sim)
            except Superseded:
                return
            except WavegrityError as exc:
                self._push(self._apply_error, req.generation, str(exc))

    # ------------------------------------------------------------- showing results (Bokeh thread)

    def _status_html(self, state: str, text: str) -> str:
        return (
            f"<span data-wg='status' data-state='{state}' data-generation='{self.finished}' data-requested='{self.generation}' "
            f"style='font-size:12px;color:#555'>{html.escape(text)}</span>"
        )

    def _apply_status(self, gen, state, text, pct):
        if gen != self.generation or gen <= self.finished:
            return
        self.status.object = self._status_html(state, text)
        self.progress.param.update(value=pct, active=pct < 0)

    def _show_error(self, msg: str):
        self.last_error = msg
        self.error.object = f"<span data-wg='error'>{html.escape(msg)}</span>"
        self.error.visible = True

    def _apply_error(self, gen, msg):
        if gen < self._shown_sim:
            return
        self._show_error(msg)
        self.finished = max(self.finished, gen)
        self.status.object = self._status_html("error", "the case is refused; the views show the last valid one")
        self.progress.param.update(value=0, active=False)

    def _apply_sim(self, gen, sim):
        if gen < self._shown_sim:
            return
        self._shown_sim = gen
        self.error.visible = False
        self.last_error = ""
        sc = sim["scene"]
        fr = sim["frames"]
        tmax = float(np.nanmax(np.concatenate([fr["ta"], fr["tb"], [0.0]])))
        self.src_series.data = dict(sim["series"])
        self.src_periods.data = dict(sim["periods"])
        _assign(self.src_grid, sim["surface_x"])
        _assign(self.src_surface, sim["surface"])  # unchanged unless the sea or the run changes
        n = sc["n_frames"]
        i = self.frame_slider.value
        if self._shown_sweep < 0 or i > n - 1 or i == 0:
            per = sim["summary"]["wave_period"]
            i = int(max(0, n - 1 - round(per / sc["frame_dt"])))
        self.frame_slider.update(end=max(n - 1, 1), value=min(i, max(n - 1, 0)))
        # XY ranges: the scene at equal scale.
        self.x_range.update(start=sc["xmin"], end=sc["xmax"])
        self.y_range.update(start=sc["ymin"], end=sc["ymax"])
        self.src_scene.data = {k: [v] for k, v in {**sc, "tmax": tmax}.items()}
        self.anim_fig.title.text = (
            "X-frame in the waves" if sc["mech"] else f"the float in the waves ({sim['system']} system)"
        )
        _assign(self.src_frames, fr)
        s = sim["summary"]
        self.mean_line.location = s.get("mean_absorbed_power", 0.0)
        self._sim = sim
        self._render_power(sim, None)

    def _apply_sweep(self, gen, sw, sim):
        if gen < self._shown_sweep:
            return
        self._shown_sweep = gen
        self.finished = max(self.finished, gen)
        if sw is not None:
            src = sw.as_source()
            self.src_sweep.data = src
            bad = np.asarray(src["flagged"]) > 0
            self.src_sweep_bad.data = {
                "x": src["x"][bad],
                "p": src["p"][bad],
                "flags": [f for f, b in zip(src["flags"], bad) if b],
            }
            self.src_current.data = {
                "x": [] if sw.current_value is None else [sw.current_value],
                "p": [] if sw.current_value is None else [sw.current_power],
            }
            if sw.current_value is not None:
                self.sweep_span.location = sw.current_value
            unit = f" ({sw.unit})" if sw.unit and sw.unit != "-" else ""
            self.sweep_fig.title.text = f"mean absorbed power vs {sw.key} ({len(sw.values)} points, {'one compiled batch' if sw.batch_calls == 1 else f'{sw.batch_calls} compiled batches'})"
            p = sw.power[np.isfinite(sw.power)]
            top = float(max(p.max(), sw.current_power if math.isfinite(sw.current_power) else 0.0)) if p.size else 1.0
            bottom = float(min(p.min(), 0.0)) if p.size else 0.0
            top = top if top > bottom else bottom + 1.0
            self.sweep_y.update(start=bottom - 0.05 * (top - bottom), end=top + 0.25 * (top - bottom))
            above = []
            for label, arr in (("Budal bound", sw.budal), ("point-absorber limit", sw.point_absorber)):
                a = arr[np.isfinite(arr)]
                if a.size and a.min() > self.sweep_y.end:
                    above.append(
                        f"{label} {a.min():.3g}–{a.max():.3g} W"
                        if a.max() > a.min() * 1.0001
                        else f"{label} {a.min():.3g} W"
                    )
            self.sweep_note.text = ("above the plot: " + "; ".join(above)) if above else ""
            self.sweep_fig.xaxis.axis_label = f"{sw.key}{unit}"
        self._render_power(sim, sw)
        if gen == self.generation:
            self.status.object = self._status_html("idle", f"up to date ({self.timings.get('total', 0.0):.2f} s)")
            self.progress.param.update(value=100, active=False)

    def _render_power(self, sim, sw):
        s, b = sim["summary"], sim["bounds"]
        e = html.escape

        def val(name, v, unit, digits=4):
            return f"<span data-wg='{name}' data-value='{v!r}'>{e(_fmt(v, unit, digits))}</span>"

        rows = [
            ("mean absorbed power", val("mean_absorbed_power", s.get("mean_absorbed_power"), "W")),
            ("electrical power", val("mean_electrical_power", s.get("mean_electrical_power"), "W")),
            ("mean wave-force power", val("mean_excitation_power", s.get("mean_excitation_power"), "W")),
            ("incident wave power J", val("wave_power", s.get("wave_power"), "W/m")),
        ]
        if "absorbed_standard_error" in s:
            rows.append(("standard error", val("absorbed_standard_error", s["absorbed_standard_error"], "W")))
        for g, name in (("2", "1S2"), ("5", "4S5")):
            if f"mean_generator_power_{g}" in s:
                rows.append(
                    (
                        f"generator {name}",
                        f"{val(f'mean_generator_power_{g}', s[f'mean_generator_power_{g}'], 'W')}, stroke {val(f'stroke_{g}', s.get(f'stroke_{g}'), 'm', 3)}",
                    )
                )
        if b:
            rows += [
                ("Budal bound", val("budal", b.get("budal"), "W")),
                ("point absorber J λ/2π", val("point_absorber_heave", b.get("point_absorber_heave"), "W")),
                ("all modes J 3λ/2π", val("point_absorber_all_modes", b.get("point_absorber_all_modes"), "W")),
                ("capture width", val("capture_width", b.get("capture_width"), "m", 3)),
            ]
        for side in ("a", "b"):
            if f"slack_time_{side}" in s:
                t = s[f"slack_time_{side}"]
                rows.append(
                    (f"tie {side.upper()} first slack", e("never") if not math.isfinite(t) else e(f"t = {t:.3g} s"))
                )
        table = "".join(f"<tr><td style='color:#555;padding-right:8px'>{e(k)}</td><td>{v}</td></tr>" for k, v in rows)
        if sw is None:
            flag_html = "<i>validity flags: computing…</i>"
        else:
            items = "".join(
                f"<li data-flag='{e(name)}' data-set='{int(name in sw.current_flags)}' style='color:{'#c62828' if name in sw.current_flags else '#2e7d32'}'>"
                f"{'⚑' if name in sw.current_flags else '✓'} {e(name.replace('_', ' '))}</li>"
                for name in FLAGS
            )
            flag_html = f"<b>validity flags</b> (of the current configuration)<ul data-wg='flags' data-bits='{sw.current_bits}' style='margin:2px 0;padding-left:16px;columns:2;font-size:11px'>{items}</ul>"
            if sw.refused:
                v, msg = sw.refused[0]
                flag_html += f"<div style='font-size:11px;color:#8a5a00'>sweep: {len(sw.refused)} of {len(sw.values)} values refused by the library, e.g. at {v:g}: {e(msg)}</div>"
        notes = sim["bound_flags"] + sim["warnings"]
        note_html = "".join(f"<li>{e(n)}</li>" for n in dict.fromkeys(notes))
        note_html = (
            f"<b>notes</b><ul data-wg='notes' style='margin:2px 0;padding-left:16px;font-size:11px;color:#8a5a00'>{note_html}</ul>"
            if note_html
            else ""
        )
        self.power.object = (
            "<div style='font-size:12px'>"
            f"<div style='font-size:20px;margin-bottom:4px'>{val('headline_power', s.get('mean_absorbed_power'), 'W')}</div>"
            f"<div style='color:#555;margin-bottom:6px'>mean absorbed power over the last full wave period (irregular sea: over the analysis window)</div>"
            f"<table>{table}</table>{flag_html}{note_html}</div>"
        )
