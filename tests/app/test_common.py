"""app.common: URL values validated one by one, CSV/JSON/TOML payloads that read back, controls that fit their field."""

import asyncio
import copy
import csv
import io
import json
import tomllib
import zipfile
from typing import Any

import numpy as np
import panel_material_ui as pmui
import param
import pytest
from _sessions import session_document
from app.common import (
    PLOTLY_LAYOUT,
    SLIDER_SX,
    apply_query,
    control,
    csv_payload,
    plotly_pane,
    tables_to_csv,
    to_json,
    to_toml,
)
from app.updates import CONTROL_DEBOUNCE_MS
from bokeh.document import Document
from bokeh.document.events import ColumnDataChangedEvent
from panel.io.state import set_curdoc

from app import common


class _Form(param.Parameterized):
    depth = param.Number(0.2, bounds=(0.0, 0.5), label="Crack depth a/D [-]")
    n = param.Integer(10, bounds=(2, 100))
    model = param.Selector(default="open", objects=["open", "mayes"])
    gravity = param.Boolean(True)
    speeds = param.Range((0.0, 100.0), bounds=(0.0, 1000.0))


FIELDS = ("depth", "n", "model", "gravity", "speeds")


def test_valid_query_values_are_applied() -> None:
    form = _Form()
    query = {"depth": "0.35", "n": "20", "model": "mayes", "gravity": "false", "speeds": "[10, 500]"}
    assert apply_query(form, FIELDS, query) == []
    assert (form.depth, form.n, form.model, form.gravity, form.speeds) == (0.35, 20, "mayes", False, (10.0, 500.0))


@pytest.mark.parametrize(
    ("key", "raw"),
    [
        ("depth", "0.9"),  # above the bound
        ("depth", "nan"),
        ("depth", "inf"),
        ("depth", "__import__('os')"),  # never evaluated
        ("n", "2.5"),
        ("n", "1"),
        ("model", "gasch"),
        ("gravity", "maybe"),
        ("speeds", "[500, 10]"),
        ("speeds", "not json"),
    ],
)
def test_bad_query_value_is_reported_and_the_default_kept(key: str, raw: str) -> None:
    form, default = _Form(), _Form()
    problems = apply_query(
        form, FIELDS, {key: raw, "depth" if key != "depth" else "n": "0.3" if key != "depth" else "12"}
    )
    assert len(problems) == 1 and f"`{key}=" in problems[0]
    assert getattr(form, key) == getattr(default, key)
    # the good value given beside the bad one was still applied
    assert (form.depth == 0.3) if key != "depth" else (form.n == 12)


def test_unknown_query_keys_are_ignored() -> None:
    form = _Form()
    assert apply_query(form, FIELDS, {"name": "x", "other": "1"}) == []
    assert form.depth == 0.2


def test_csv_round_trip_and_zip_for_several_tables() -> None:
    table = {"speed [rpm]": np.array([0.0, 1.5, 3.25]), "amplitude [mm]": [1e-3, 2.0, 3.0]}
    rows = list(csv.reader(io.StringIO(tables_to_csv(table))))
    assert rows[0] == ["speed [rpm]", "amplitude [mm]"]
    assert np.allclose(np.array(rows[1:], dtype=float), np.column_stack(list(table.values())), rtol=0, atol=0)
    content, name = csv_payload("run", {"a": table})
    assert name == "run.csv" and content.decode().startswith("speed [rpm]")
    content, name = csv_payload("run", {"a": table, "b": {"t [s]": [0.0, 1.0]}})
    with zipfile.ZipFile(io.BytesIO(content)) as archive:
        assert name == "run_csv.zip" and sorted(archive.namelist()) == ["run_a.csv", "run_b.csv"]
    with pytest.raises(ValueError, match="equal lengths"):
        tables_to_csv({"x": [1.0, 2.0], "y": [1.0]})


def test_json_holds_parameters_and_tables_with_null_for_non_finite() -> None:
    doc = json.loads(to_json({"depth": 0.3}, {"run": {"x [m]": np.array([1.0, np.nan, np.inf])}}))
    assert doc == {"parameters": {"depth": 0.3}, "tables": {"run": {"x [m]": [1.0, None, None]}}}


def test_toml_reads_back_with_tomllib() -> None:
    data = {
        "title": 'rotor "A"',
        "n": np.int64(3),
        "on": True,
        "materials": {"steel": {"density": 7850.0, "youngs_modulus": 2.1e11}},
        "shaft": [{"length": 0.5, "outer_diameter": 0.02}, {"length": 0.25, "outer_diameter": 0.03}],
        "crack": {"position": 0.5, "depth_ratio": 0.3, "model": "mayes", "nothing": None},
        "speeds": np.array([1.0, 2.0]),
    }
    back = tomllib.loads(to_toml(data))
    expected = {**data, "n": 3, "speeds": [1.0, 2.0]}
    expected["crack"] = {k: v for k, v in data["crack"].items() if v is not None}  # type: ignore[union-attr]
    assert back == expected


def test_download_buttons_serve_the_current_payloads() -> None:
    """Built without warnings (the suite turns them into errors); each callback returns the current content."""
    from app.common import download_buttons

    state = {"depth": 0.1}
    row = download_buttons("run", lambda: {"a": {"x [m]": [state["depth"]]}}, lambda: dict(state))
    csv_button, json_button, toml_button = row.objects
    state["depth"] = 0.4  # pressed later: the newest values are written
    assert csv_button.callback().getvalue().decode().splitlines() == ["x [m]", "0.4"]
    assert json.loads(json_button.callback().getvalue())["parameters"] == {"depth": 0.4}
    assert tomllib.loads(toml_button.callback().getvalue().decode()) == {"depth": 0.4}


class _Fields(param.Parameterized):
    depth = param.Number(0.2, bounds=(0.0, 0.5), doc="Crack depth a/D.")
    modes = param.Integer(4, bounds=(1, 12), doc="Modes kept.")
    span = param.Range((100.0, 900.0), bounds=(0.0, 3000.0), doc="Speed range [rpm].")
    gravity = param.Boolean(True, doc="Gravity on.")
    drive = param.Selector(default="speed", objects=["speed", "torque"], doc="Drive.")


@pytest.mark.parametrize(
    ("name", "kind", "released"),
    [
        ("depth", pmui.FloatSlider, 0.35),
        ("modes", pmui.IntSlider, 7),
        ("span", pmui.EditableRangeSlider, (200.0, 800.0)),
        ("gravity", pmui.Switch, False),
        ("drive", pmui.Select, "torque"),
    ],
)
def test_control_fits_the_field_and_settles_on_release(name: str, kind: type, released: object) -> None:
    live, settled = _Fields(), _Fields()
    widget = control(live, name, settled)
    assert type(widget) is kind  # an Integer is a Number, but gets the integer slider (nearest in the MRO)
    assert widget._debounce == CONTROL_DEBOUNCE_MS  # acted on promptly
    assert widget.description.startswith(live.param[name].doc)  # tooltip: what it does...
    assert ("Range" in widget.description) is (name in ("depth", "modes", "span"))  # ...and, if numeric, its range
    slider = name in ("depth", "modes", "span")  # moves to a new value without Material UI's animation
    assert (widget.sx == SLIDER_SX) is slider and all(v == {"transition": "none"} for v in SLIDER_SX.values())
    before = getattr(settled, name)
    widget.value = released
    assert getattr(live, name) == released
    if "value_throttled" in widget.param:  # a slider: a drag moves only the live form...
        assert getattr(settled, name) == before
        with param.edit_constant(widget):  # as Panel sets it from the browser (constant on some sliders)
            widget.value_throttled = released  # ...its release the settled one too
    assert getattr(settled, name) == released


def test_control_kind_override_settles_the_value_not_the_index() -> None:
    class Fluid(param.Parameterized):
        viscosity = param.Selector(default=1e-3, objects=[0.0, 1e-3, 1e-2], doc="Viscosity [Pa s].")

    live, settled = Fluid(), Fluid()
    widget = control(live, "viscosity", settled, pmui.DiscreteSlider)
    assert isinstance(widget, pmui.DiscreteSlider)
    widget.value = 1e-2
    with param.edit_constant(widget):
        widget.value_throttled = 2  # DiscreteSlider sends the option's index on release
    assert settled.viscosity == 1e-2


def test_a_plotly_pane_draws_3d_at_css_resolution_and_restores_its_layout_in_the_browser() -> None:
    """The configuration (a caller's keys added) and the browser-side callback on the model's layout, which the
    browser test tests/ui/test_ui_models.py::test_the_fe_3d_figures_keep_their_layout_under_the_theme runs."""
    pane = plotly_pane({"data": [], "layout": {}}, config={"scrollZoom": True})
    assert pane.config == {"displaylogo": False, "plotGlPixelRatio": 1, "scrollZoom": True}
    assert pane.margin == (5, 0)  # Panel sizes the figure to the box with its margins
    model = pane.get_root()
    (callback,) = model.js_property_callbacks["change:layout"]
    assert callback.args["wanted"] == PLOTLY_LAYOUT and "cb_obj.layout =" in callback.code


def test_a_plotly_pane_sends_its_figures_with_the_kept_layout_so_the_browser_has_nothing_to_put_back() -> None:
    """The browser-side callback changes (and so sends back, and draws again) only a layout that lacks
    PLOTLY_LAYOUT's values: the server merges them into every figure it sends, the first and each new one."""
    wanted = copy.deepcopy(PLOTLY_LAYOUT)
    pane = plotly_pane({"data": [], "layout": {"legend": {"bgcolor": "white"}, "margin": {"t": 10, "pad": 2}}})
    model = pane.get_root()

    def kept(layout: dict[str, Any]) -> bool:  # the callback's test (app.common._KEEP_PLOTLY_LAYOUT)
        return all(layout.get(part, {}).get(k) == v for part, want in PLOTLY_LAYOUT.items() for k, v in want.items())

    assert kept(model.layout) and model.layout["legend"]["bgcolor"] == "white" and model.layout["margin"]["pad"] == 2
    title = {"text": "next"}
    pane.object = {"data": [{"type": "scatter3d", "x": [0.0], "y": [0.0], "z": [0.0]}], "layout": {"title": title}}
    assert kept(model.layout) and model.layout["title"] == {"text": "next"}
    assert wanted == PLOTLY_LAYOUT  # merged into copies


def test_a_plotly_pane_sends_a_figure_dictionary_as_binary_columns_without_changing_it() -> None:
    # The pane reads a figure dictionary directly (no plotly Figure built for each change): Panel pops a trace's
    # arrays, nested ones too, out of what it is given; the object itself must keep them for the next session.
    colour = np.linspace(0.0, 1.0, 3)
    trace = {"type": "scatter3d", "x": np.arange(3.0), "y": np.zeros(3), "z": np.ones(3), "line": {"color": colour}}
    figure = {"data": [trace], "layout": {"title": {"text": "t"}}}
    pane = plotly_pane(figure)
    for model in (pane.get_root(Document()), pane.get_root(Document())):  # two sessions
        (source,) = model.data_sources
        assert sorted(source.data) == ["line.color", "x", "y", "z"]
        np.testing.assert_array_equal(source.data["line.color"][0], colour)
        assert model.data == [{"type": "scatter3d", "line": {}}] and model.layout["title"] == {"text": "t"}
    assert pane.object is figure and trace["line"]["color"] is colour and sorted(trace) == sorted(figure["data"][0])


def test_a_plotly_pane_sends_only_the_arrays_that_changed_nan_gaps_and_all() -> None:
    # Panel compared arrays with !=, so an array with a NaN gap always differed and went out again
    gapped = np.array([0.0, 1.0, np.nan, 2.0, 3.0, np.nan])

    def figure(z: float) -> dict[str, Any]:
        trace = {"type": "scatter3d", "x": gapped.copy(), "y": gapped.copy(), "z": np.full(6, z)}
        return {"data": [trace], "layout": {"title": {"text": f"z = {z}"}}}

    pane = plotly_pane(figure(0.0))
    doc = Document()
    model = pane.get_root(doc)
    doc.add_root(model)
    events: list[Any] = []
    doc.on_change(events.append)
    pane.object = figure(1.0)
    changed = [e for e in events if isinstance(e, ColumnDataChangedEvent)]
    assert len(changed) == 1 and changed[0].cols == ["z"]  # x and y (with their gaps) stay, z in one event
    np.testing.assert_array_equal(model.data_sources[0].data["z"][0], np.ones(6))
    events.clear()
    pane.object = {"data": [{"type": "scatter3d", "x": gapped, "y": gapped}], "layout": {}}  # z gone
    assert sorted(model.data_sources[0].data) == ["x", "y"] and events


def test_the_link_follows_a_moment_after_the_last_change_and_passes_the_address_back_at_once() -> None:
    form = _Form()
    link = common._lagging(form, FIELDS, 0.05)
    assert type(link).param["depth"].bounds == (0.0, 0.5) and link.speeds == (0.0, 100.0)  # the same parameters
    form.depth = 0.25  # no session (tests, notebooks): at once
    assert link.depth == 0.25
    doc, ticks = session_document(), []
    doc.add_next_tick_callback = ticks.append  # type: ignore[method-assign]

    async def session() -> None:
        with set_curdoc(doc):
            form.depth, form.n = 0.3, 20  # a step, then another before the link follows
            await asyncio.sleep(0.02)
            form.depth = 0.35
        assert link.depth == 0.25 and ticks == []  # the views' updates go first
        await asyncio.sleep(0.1)
        assert len(ticks) == 1  # one rewrite of the address for both steps, on the session's tick
        ticks[0]()
        assert (link.depth, link.n) == (0.35, 20)
        with set_curdoc(doc):
            link.depth = 0.1  # the browser's address changed (back button): the form follows at once
        assert form.depth == 0.1
        link.speeds = (0.0, 200.0)
        assert form.speeds == (0.0, 200.0)

    asyncio.run(session())
    # the browser's arithmetic on a slider's step: the link shows the value a person set, the form keeps its own
    form.param.update(depth=0.1 + 0.2, speeds=(0.0, 0.1 + 0.2))
    assert (link.depth, link.speeds) == (0.3, (0.0, 0.3))
    assert form.depth == 0.30000000000000004 and form.speeds == (0.0, 0.30000000000000004)


def test_a_cloned_parameter_keeps_its_checks_and_leaves_its_form_behind() -> None:
    # A form's parameter read from the instance is owned by the instance; a deep copy copied that form with its
    # watchers and the page objects they are bound to, and failed on the study page (a Markdown pane that could
    # not be rebuilt). The clone takes only what the link checks.
    form, seen = _Form(), []
    form.param.watch(seen.append, "depth")
    form.param["depth"].bounds = (0.0, 0.45)  # a page's own change of a field (its instance's parameter)
    for name in FIELDS:
        parameter = form.param[name]
        assert parameter.owner is form
        clone = common.clone_parameter(parameter)
        assert type(clone) is type(parameter) and clone.label == parameter.label and clone.default == parameter.default
        assert getattr(clone, "bounds", None) == getattr(parameter, "bounds", None)
        assert clone.owner is not form and not isinstance(clone.owner, _Form)
    link = common._lagging(form, FIELDS, 0.05)
    with pytest.raises(ValueError):
        link.depth = 0.48  # the page's bounds still check
    form.depth = 0.4
    assert link.depth == 0.4 and len(seen) == 1
