"""The Campbell-type eigenvalue diagram (paper 000, Figure 4) and the stability map over speed x crack depth.

The diagram follows the *live* forms: it is recomputed off the event loop (one eigen-analysis, ~8 ms, in the
live process: ``app.updates.offloaded``) and patched into its Bokeh sources. The map (one eigen-analysis per
depth, ~0.1 s, depending only on the damping and the speed range) follows the settled forms and is computed in
a worker process, the newest request winning, while the current-depth line on it follows the live crack depth.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import numpy as np
import panel as pn
import panel_material_ui as pmui

from app import compute, plots
from app.forms import DeLavalForm, RunForm, RunSettings
from app.units import rad_s_to_rpm
from app.updates import (
    Deferrable,
    Lane,
    batched,
    busy_capable,
    coalesced,
    compute_in_worker,
    deferred_while_hidden,
    made,
    offloaded,
    set_busy,
)
from app.views.status import StatusArea
from rotorlab.analyses.delaval import DeLavalEigenResult
from rotorlab.models.delaval import DeLavalRotor

EXPLANATION = r"""
**What to look for.** The natural frequencies λ = λ₀ + Ω seen from the stationary frame, λ₀ the roots of
det(λ₀²M + λ₀(C + ΩG) + K − Ω²M) = 0 (paper 000, eqs. 3.2-3.7, rotating frame), against the spin speed Ω, in
the Tondl-Dimentberg form of Figure 4. Where a branch crosses λ = Ω (diamonds) the rotor runs at a forward
critical speed; λ = −Ω marks backward whirl. Shaded: an eigenvalue has Re λ > 0, the free vibration grows.
**What the crack changes.** The open crack makes the shaft weaker normal to its edge (ξ) than along it (η):
the healthy shaft's single critical speed (dashed grey, ω = √(48EI/mL³)) splits in two and between them the
rotor is unstable (second kind); the crack's coupling of bending with extension gives the longitudinal
eigenvalue (near 43 600 rpm) a narrow band of its own. Damping narrows or removes the bands. Legend entries
hide their curve when clicked; the toolbar's save button exports the plot as PNG.
"""
MAP_EXPLANATION = r"""
**What to look for.** The largest real part of the eigenvalues, max Re λ [1/s], for every spin speed and crack
depth (one eigen-analysis per depth): red where the free vibration grows, blue where it decays (about −ζω).
The unstable region opens between the two bending critical speeds and widens with the depth, as the gap
between the stiffnesses k_ξ and k_η grows; damping closes it for shallow cracks. The bands are narrow (tens of
rpm), so each depth's band is also drawn as a bar with its edges found by bisection. The dotted line is the
current crack depth (the Campbell diagram above is that row).
"""


def campbell_readout(eig: DeLavalEigenResult, healthy: DeLavalEigenResult | None = None) -> str:
    """One Markdown line: critical speeds, unstable bands, longitudinal eigenvalue and the shift vs healthy [rpm]."""
    critical = ", ".join(f"{rad_s_to_rpm(float(c)):,.0f} rpm" for c in eig.critical_speeds)
    bands = ", ".join(f"{rad_s_to_rpm(float(lo)):,.0f}–{rad_s_to_rpm(float(hi)):,.0f} rpm" for lo, hi in eig.bands)
    line = (
        f"**Forward critical speeds:** {critical or 'none in range'} · "
        f"**unstable:** {bands or 'nowhere in range'} · "
        f"**longitudinal eigenvalue at rest:** {rad_s_to_rpm(eig.longitudinal_frequency):,.0f} rpm"
    )
    if healthy is not None and eig.critical_speeds and healthy.critical_speeds:
        mine, ref = rad_s_to_rpm(float(eig.critical_speeds[0])), rad_s_to_rpm(float(healthy.critical_speeds[0]))
        line += (
            f" · **vs healthy:** first critical {mine:,.0f} vs {ref:,.0f} rpm "
            f"(shift {mine - ref:+,.0f} rpm, {100.0 * (mine - ref) / ref:+.1f} %)"
        )
    return line


#: The eigenvalues of a rotor and of its healthy reference (None when not compared).
EigenPair = tuple[DeLavalEigenResult, DeLavalEigenResult | None]


def eigen_pair(rotor: DeLavalRotor, run: RunSettings) -> EigenPair:
    """The eigenvalues of ``rotor`` and, when ``run.compare`` and cracked, of the healthy rotor (cached)."""
    healthy = compute.eigen(compute.healthy(rotor), run) if run.compare and rotor.crack_depth > 0.0 else None
    return compute.eigen(rotor, run), healthy


class CampbellView(pn.viewable.Viewer, Deferrable):
    """Eigenvalues vs speed for the rotor and sweep of two forms; cheap, so it follows every slider step."""

    def __init__(self, *, rotor: DeLavalForm, run: RunForm, status: StatusArea | None = None, **params: Any) -> None:
        super().__init__(**params)
        self.rotor, self.run = rotor, run
        self.status = status or StatusArea()
        eig, healthy = self.results()
        self.sources = plots.sources(plots.campbell_data(eig, healthy))
        self.figure = plots.campbell_figure(self.sources)
        plots.set_campbell_ranges(self.figure, eig)
        self.text = pn.pane.Markdown(campbell_readout(eig, healthy), sizing_mode="stretch_width")
        rotor.param.watch(self.update, "rotor")
        run.param.watch(self.update, "settings")

    def results(self) -> EigenPair:
        """The eigenvalue results for the forms' current values (cracked, healthy or None)."""
        return self._prepare()()

    def _prepare(self) -> Callable[[], EigenPair]:
        """The eigen-analyses of the forms' current values, to compute off the event loop."""
        return functools.partial(eigen_pair, self.rotor.to_params(), self.run.current_settings())

    def _show(self, outcome: EigenPair | Exception) -> None:
        """Patch the plot data (a message instead if the computation failed or a result is not finite)."""
        if isinstance(outcome, Exception):  # a model the numerics refuse: say so, keep the last plot
            self.status.report("Campbell diagram", f"not computed: {outcome}")
            return
        eig, healthy = outcome
        if not plots.finite(eig.rotating, eig.growth_rates):
            self.status.report("Campbell diagram", "the eigenvalues are not finite; the last valid plot is kept")
            return
        self.status.clear("Campbell diagram")
        plots.update(self.sources, plots.campbell_data(eig, healthy))
        plots.set_campbell_ranges(self.figure, eig)
        self.text.object = campbell_readout(eig, healthy)

    #: Recompute and patch (here, at once; in a session, :func:`app.updates.coalesced` computes it off the loop).
    _refresh = offloaded(_prepare, _show)
    update = deferred_while_hidden(coalesced(batched(_refresh)))

    def __panel__(self) -> pn.viewable.Viewable:
        return pmui.Column(
            pn.pane.Bokeh(self.figure, sizing_mode="stretch_width", name="campbell"),
            self.text,
            pn.pane.Markdown(EXPLANATION, sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )


class StabilityView(pn.viewable.Viewer, Deferrable):
    """The stability map over speed x crack depth: computed off the event loop, newest request wins.

    The line of the current crack depth follows the live forms (``rotor``, ``run``: every slider step); the map
    itself depends on the damping and the speed range only and follows the settled forms (``settled_rotor``,
    ``settled_run``: on release, as the other expensive views), which default to the live ones. A damping drag
    then asks for one map, not one per step (each is ~25 ms of a worker process's time).
    """

    def __init__(
        self,
        *,
        rotor: DeLavalForm,
        run: RunForm,
        settled_rotor: DeLavalForm | None = None,
        settled_run: RunForm | None = None,
        status: StatusArea | None = None,
        **params: Any,
    ) -> None:
        super().__init__(**params)
        self.rotor, self.run = rotor, run
        self.map_rotor, self.map_run = settled_rotor or rotor, settled_run or run
        self.status = status or StatusArea()
        self._generation = 0
        self._lane = Lane()  # one map computing at a time, the newest request next
        self._key: tuple[float, float, float] | None = None
        sweep = self.map_run.current_settings()
        speeds = np.linspace(sweep.speed_min, sweep.speed_max, compute.MAP_SPEEDS)
        growth = np.zeros((compute.MAP_DEPTHS.size, speeds.size))
        #: The newest map: the figure is made from it when first needed (app.updates.made).
        self._latest = plots.StabilityMap(speeds=speeds, depths=compute.MAP_DEPTHS, growth=growth)
        self.box = busy_capable(pn.Column(sizing_mode="stretch_width"))
        rotor.param.watch(self.update, "rotor")
        run.param.watch(self.update, "settings")
        # the map's job starts when the settled forms change, not in the session's next round with the line: a
        # release comes while the round of its last live step computes, and waited for it and its showing
        self.map_rotor.param.watch(self.request_map, "rotor")
        self.map_run.param.watch(self.request_map, "settings")
        self.update()

    @functools.cached_property
    def _plots(self) -> tuple[dict[str, Any], Any]:
        sources = plots.sources(plots.stability_data(self._latest, self.rotor.crack_depth))
        figure = plots.stability_figure(sources)
        speed = rad_s_to_rpm(np.asarray(self._latest.speeds))
        figure.x_range.update(start=float(speed[0]), end=float(speed[-1]))
        return sources, figure

    @property
    def sources(self) -> dict[str, Any]:
        """The map's data sources (growth image, unstable bands, current depth's line)."""
        return self._plots[0]

    @property
    def figure(self) -> Any:
        """The stability map figure."""
        return self._plots[1]

    def _map_key(self) -> tuple[float, float, float]:
        run = self.map_run.current_settings()
        return (self.map_rotor.damping_ratio, run.speed_min, run.speed_max)

    def _refresh(self, *_: Any) -> None:
        """Move the current-depth line; request a new map if the settled damping or speed range changed."""
        if made(self, "_plots"):  # else it is made with the depth of that moment
            # an unchanged line sends nothing: a damping step sent it again, which repainted the whole map
            line = {"stability_speed": self.sources["depth"].data["stability_speed"],
                    "stability_depth": np.array([self.rotor.crack_depth] * 2)}  # fmt: skip
            plots.update(self.sources, {"depth": line})
        self._request_map()

    def _request_map(self, *_: Any) -> None:
        """Ask a worker process for the map if the settled damping or speed range changed since the last request."""
        if self._map_key() == self._key:
            return
        self._key = self._map_key()
        self._generation += 1
        generation, rotor, run = self._generation, self.map_rotor.to_params(), self.map_run.current_settings()
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:  # no server session (tests): compute here
            self._show(compute.stability_map(rotor, run))
            return
        set_busy(self.box, True)
        compute_in_worker(doc, compute.stability_map, (rotor, run), self._show, lambda: generation == self._generation,
                          self._lane)  # fmt: skip

    update = deferred_while_hidden(coalesced(batched(_refresh)))
    #: At once (not coalesced): a worker process computes the map while the session's live round computes the
    #: cheap views, and :func:`app.updates.compute_in_worker` shows it after them. With the map asked for in
    #: the round after the release's, a damping step's map was in the page 90 ms after the Campbell diagram.
    request_map = deferred_while_hidden(_request_map)

    @batched
    def _show(self, smap: plots.StabilityMap | Exception) -> None:
        if isinstance(smap, Exception):  # over budget or failed: the last map stays, the reason is shown
            self._key = None  # the next change asks again
            self.status.report("Stability map", f"not computed: {smap}")
            set_busy(self.box, False)
            return
        self.status.clear("Stability map")
        self._latest = smap
        if made(self, "_plots"):
            plots.update(self.sources, plots.stability_data(smap, self.rotor.crack_depth))
            speed = rad_s_to_rpm(np.asarray(smap.speeds))
            self.figure.x_range.update(start=float(speed[0]), end=float(speed[-1]))
        set_busy(self.box, False)

    def __panel__(self) -> pn.viewable.Viewable:
        self.box[:] = [pn.pane.Bokeh(self.figure, sizing_mode="stretch_width", name="stability")]
        return pmui.Column(self.box, pn.pane.Markdown(MAP_EXPLANATION, sizing_mode="stretch_width"),
                           sizing_mode="stretch_width")  # fmt: skip
