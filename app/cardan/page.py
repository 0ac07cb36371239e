"""The Cardan-in-fluid and signal-analysis page (paper 002): :class:`CardanPage` and a standalone app.

The simulation (RK4 at 1 ms, numba: milliseconds), the spectrum, the spectrogram and the orbit follow the
sliders live; the synchrosqueezing (hundreds of ms) follows the *settled* form, which copies a slider's value
only on release (``value_throttled``), and shows a busy indicator while it runs.
"""

from __future__ import annotations

from typing import Any

import holoviews as hv
import numpy as np
import panel as pn
import panel_material_ui as pmui
import param
from panel_material_ui.template.base import Page

from app.cardan import compute, plots
from app.cardan.forms import FORM_FIELDS, SIGNALS, CardanForm, CardanSettings
from rotorlab.analyses.cardan import CardanResult
from rotorlab.elements.fluid import LAMINAR_REYNOLDS_LIMIT

TITLE = "rotorlab · Cardan twin-rotor in fluid"
INTRO = (
    "Two de Laval shafts joined by a Hooke's joint, driven by a motor with an oscillating torque; the drive "
    "shaft runs in a viscous fluid and may carry a breathing crack (paper 002 of this project; parameters of "
    "`assets/presets/paper002_cardan.toml`). The simulation, spectrum, spectrogram and orbit follow the sliders "
    "live; the synchrosqueezed view follows when a slider is released."
)

WAVEFORM_NOTE = """
**What to look for.** The drive disc whirls at 1X (the shaft frequency) about its static sag under gravity;
the torsional deflections sit at the static wind-up under the 100 N m load. The Hooke's joint's non-uniform
output speed, ``tan Θ = tan θ₁ / cos β``, winds the shafts at 2X, and the 5 Hz torque oscillation adds a slow
beat. A crack adds 2X and 3X to the lateral motion.
"""
SPECTRUM_NOTE = """
**What to look for.** Amplitudes (peak, flat-top window, steady second half of the record) in the signal's
unit; the dotted lines mark 1X, 2X, 3X. More viscous fluid damps the drive disc, lowering 1X (most near the
critical speed, about 1280 rpm). A breathing crack makes the shaft stiffness vary with the angle, which puts
energy into 2X and 3X: compare with the dashed healthy rotor. With misalignment the joint's own 2X can hide
the crack's 2X (they add with a phase), so 3X is then the clearer sign.
"""
SPECTROGRAM_NOTE = """
**What to look for.** How the spectrum changes in time (|STFT|, 0.256 s windows, dB re the largest cell);
the dashed order lines are k·ω₁/2π from the simulated drive-disc speed ω₁. Bright bands that follow an
order line are synchronous vibration; the torque oscillation modulates them at 5 Hz.
"""
SQUEEZE_NOTE = """
**What to look for.** The synchrosqueezed wavelet transform sharpens each component to its instantaneous
frequency (IF); the cyan line is the strongest ridge. A breathing crack makes the IF oscillate within each
revolution: paper 002's crack index is the mean range of the IF over the revolutions,
R = (1/n) Σⱼ (IF_max,j − IF_min,j). Computed when a slider is released.
"""
ORBIT_NOTE = """
**What to look for.** The path of the drive-disc centre (X vertical, gravity down, equal scales). Healthy
and aligned, it is a circle at 1X around the static sag; 2X from a crack or the joint adds an inner loop or
flattens it. The fluid's added mass and damping shrink and shift it.
"""

#: Height kept for the synchrosqueezed view while it is computed [px] (its readout and plot).
SQUEEZE_MIN_HEIGHT = plots.PLOT_HEIGHT + 120

_WIDGETS: dict[type[param.Parameter[Any]], type[Any]] = {
    param.Number: pmui.FloatSlider,
    param.Boolean: pmui.Switch,
}


def reynolds_readout(result: CardanResult) -> tuple[str, str]:
    """Markdown line on the fluid's Reynolds number and the alert severity ("success", "warning", "info")."""
    if not np.isfinite(result.reynolds):
        return "**No fluid** around the drive shaft (in air): no added mass, no fluid damping.", "info"
    flag = "laminar" if result.laminar else "**turbulent**"
    text = (
        f"**Reynolds number Re = {result.reynolds:,.0f}**: {flag} (limit {LAMINAR_REYNOLDS_LIMIT:,.0f}). "
        f"Added mass {result.added_mass:.3g} kg, fluid damping {result.fluid_damping:.3g} N s/m at the drive disc."
    )
    if not result.laminar:
        text += " The fluid model assumes laminar flow: its added mass and damping are not valid here."
        return text, "warning"
    return text, "success"


def compare_readout(cracked: compute.SignalAnalysis, healthy: compute.SignalAnalysis, crack: bool) -> str:
    """Markdown line: 1X/2X/3X amplitudes of this rotor, and the 2X/3X growth against the healthy rotor."""
    convert, label = plots.to_display(cracked.signal), SIGNALS[cracked.signal]
    unit = label.rsplit("[", 1)[-1].rstrip("]")
    amps = convert(cracked.order_amplitudes)
    line = ", ".join(f"{k}X {a:.3g}" for k, a in zip(compute.ORDERS, amps, strict=True))
    text = f"**{label.split(' [')[0]}** at {cracked.shaft_frequency:.2f} Hz shaft frequency: {line} {unit}."
    if not crack:
        return text + " Switch the crack on to compare with this healthy rotor."
    ratios = []
    for i in (1, 2):
        ref = healthy.order_amplitudes[i]
        ratios.append(f"{i + 1}X ×{cracked.order_amplitudes[i] / ref:.3g}" if ref > 0 else f"{i + 1}X new")
    return text + " **Against the healthy rotor:** " + ", ".join(ratios) + "."


def squeeze_readout(sq: compute.SqueezeAnalysis) -> str:
    """Markdown line with the IF-oscillation index of paper 002."""
    osc = sq.oscillation
    mean = float(np.mean(sq.ridge.frequency))
    row = int(np.clip(np.searchsorted(sq.frequency, mean), 1, sq.frequency.size - 1))
    grid = float(sq.frequency[row] - sq.frequency[row - 1])
    return (
        f"**IF-oscillation index R = {osc.mean_range:.3g} Hz** (mean IF range over {osc.n_cycles} revolutions; "
        f"ridge mean {mean:.2f} Hz). The ridge moves on the transform's frequency grid, {grid:.2g} Hz apart "
        "there: a smaller R cannot be resolved."
    )


def _card(title: str, *body: Any) -> pmui.Card:
    return pmui.Card(*body, title=title, collapsible=False, sizing_mode="stretch_width", margin=(5, 5))


class CardanPage(pn.viewable.Viewer):
    """The Cardan page: ``.sidebar`` holds the controls, ``__panel__`` the views."""

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        #: Live form: follows every slider movement (simulation, spectra, orbit).
        self.form = CardanForm()
        #: Settled form: follows a slider when it is released (synchrosqueezing).
        self.settled = CardanForm()
        self.widgets = {name: self._widget(name) for name in FORM_FIELDS}
        self.sidebar = pmui.Column(*self._sidebar_items(), sizing_mode="stretch_width")

    def _widget(self, name: str) -> Any:
        parameter = self.form.param[name]
        if name == "viscosity":
            widget: Any = pmui.DiscreteSlider.from_param(parameter, sizing_mode="stretch_width")
        elif isinstance(parameter, param.Selector):
            widget = pmui.Select.from_param(parameter, sizing_mode="stretch_width")
        else:
            widget = _WIDGETS[type(parameter)].from_param(parameter, sizing_mode="stretch_width")
        widget.description = parameter.doc
        event = "value_throttled" if "value_throttled" in widget.param else "value"

        def settle(change: param.parameterized.Event) -> None:
            # the widget's value, not change.new: DiscreteSlider's value_throttled is the option *index*
            setattr(self.settled, name, widget.value)

        widget.param.watch(settle, event)
        return widget

    def _sidebar_items(self) -> list[Any]:
        w = self.widgets
        head = {"fluid": "Fluid", "crack": "Crack", "misalignment": "Drive line", "signal": "Analysis"}
        items: list[Any] = []
        for name in FORM_FIELDS:
            if name in head:
                items.append(pmui.Typography(head[name], variant="subtitle2"))
            items.append(w[name])
        return items

    def settle(self) -> None:
        """Copy the live values into the settled form (e.g. after a programmatic change)."""
        self.settled.param.update(**{n: getattr(self.form, n) for n in FORM_FIELDS})

    # pure views of a settings value (tests call them directly)
    @staticmethod
    def spectrum(settings: CardanSettings) -> hv.Overlay:
        """Spectrum of the selected signal with the healthy rotor overlaid."""
        return plots.spectrum_plot(compute.analyse(settings), compute.analyse(settings.healthy()))

    @staticmethod
    def lateral(settings: CardanSettings) -> hv.Overlay:
        """Lateral waveforms."""
        return plots.waveform_plots(compute.simulate(settings))[0]

    @staticmethod
    def torsion(settings: CardanSettings) -> hv.Overlay:
        """Torsional waveforms."""
        return plots.waveform_plots(compute.simulate(settings))[1]

    @staticmethod
    def spectrogram(settings: CardanSettings) -> hv.Overlay:
        """Spectrogram with order lines."""
        return plots.spectrogram_plot(compute.analyse(settings))

    @staticmethod
    def orbit(settings: CardanSettings) -> hv.Overlay:
        """Drive-disc orbit."""
        return plots.orbit_plot(compute.simulate(settings))

    @staticmethod
    def squeezed(settings: CardanSettings) -> hv.Overlay:
        """Synchrosqueezed view with its ridge (bound to the settled form)."""
        return plots.squeeze_plot(compute.squeeze(settings))

    @staticmethod
    def squeeze_index(settings: CardanSettings) -> str:
        """The IF-oscillation readout (bound to the settled form; it runs the synchrosqueezing first)."""
        return squeeze_readout(compute.squeeze(settings))

    @staticmethod
    def compare(settings: CardanSettings) -> str:
        """The 1X/2X/3X readout and the growth against the healthy rotor."""
        return compare_readout(compute.analyse(settings), compute.analyse(settings.healthy()), settings.crack)

    def _plot(self, fn: Any, *, stretch: bool = True) -> pn.pane.HoloViews:
        sizing = {"sizing_mode": "stretch_width"} if stretch else {}
        return pn.pane.HoloViews(hv.DynamicMap(pn.bind(fn, self.form.param.settings)), **sizing)

    def _reynolds(self) -> pmui.Alert:
        text = self.form.param.settings.rx.pipe(lambda s: reynolds_readout(compute.simulate(s))[0])
        severity = self.form.param.settings.rx.pipe(lambda s: reynolds_readout(compute.simulate(s))[1])
        return pmui.Alert(object=text, severity=severity, sizing_mode="stretch_width")

    def __panel__(self) -> pn.viewable.Viewable:
        live = self.form.param.settings
        settled = self.settled.param.settings
        # The readout runs the synchrosqueezing (cached) under a busy indicator; the plot is a DynamicMap, so an
        # update patches its data instead of rebuilding the figure in the browser.
        squeezed = pmui.Column(
            pn.panel(pn.bind(self.squeeze_index, settled), loading_indicator=True, sizing_mode="stretch_width"),
            pn.pane.HoloViews(
                hv.DynamicMap(pn.bind(self.squeezed, settled)), sizing_mode="stretch_width", linked_axes=False
            ),
            sizing_mode="stretch_width",
            min_height=SQUEEZE_MIN_HEIGHT,
        )
        compare = pn.pane.Markdown(pn.bind(self.compare, live), sizing_mode="stretch_width")
        return pmui.Column(
            pn.pane.Markdown(INTRO, sizing_mode="stretch_width"),
            self._reynolds(),
            _card(
                "Spectrum: compare with the healthy rotor",
                compare,
                self._plot(self.spectrum),
                pn.pane.Markdown(SPECTRUM_NOTE),
            ),
            _card(
                "Time waveforms",
                pmui.Row(self._plot(self.lateral), self._plot(self.torsion), sizing_mode="stretch_width"),
                pn.pane.Markdown(WAVEFORM_NOTE),
            ),
            _card(
                "Time-frequency: spectrogram and synchrosqueezing",
                pmui.Row(
                    pmui.Column(
                        self._plot(self.spectrogram), pn.pane.Markdown(SPECTROGRAM_NOTE), sizing_mode="stretch_width"
                    ),
                    pmui.Column(squeezed, pn.pane.Markdown(SQUEEZE_NOTE), sizing_mode="stretch_width"),
                    sizing_mode="stretch_width",
                ),
            ),
            _card(
                "Orbit of the drive disc",
                pmui.Row(
                    self._plot(self.orbit, stretch=False), pn.pane.Markdown(ORBIT_NOTE), sizing_mode="stretch_width"
                ),
            ),
            sizing_mode="stretch_width",
        )


def create_cardan_app() -> Page:
    """A standalone page (sidebar controls, main views) for this page's own tests and demos."""
    page = CardanPage()
    return Page(title=TITLE, sidebar=[page.sidebar], main=[page], sidebar_width=330)
