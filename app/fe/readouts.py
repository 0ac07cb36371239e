"""The FE page's readouts (Markdown lines under the views), the run-up job and its notices.

Pure functions of the results of :mod:`app.fe.compute` (tested in ``tests/app/test_fe_*.py``); the run-up job
:func:`runups` runs off the event loop (``app.limits.run_within_budget``).
"""

from __future__ import annotations

from dataclasses import astuple, dataclass
from typing import Any

import numpy as np
import panel as pn

from app.fe import compute, plots
from app.fe.analysis import RunUpAnalysis, analyse
from app.fe.compute import RunUp
from app.fe.forms import FESettings
from app.units import m_to_mm, rad_s_to_rpm
from rotorlab.analyses.campbell import CampbellResult
from rotorlab.analyses.stability import StabilityMapResult


@dataclass(frozen=True, slots=True, kw_only=True)
class RunUpViews:
    """What the run-up views draw: the run-up, the healthy rotor's (or None) and their analyses."""

    run: RunUp
    healthy: RunUp | None
    analysis: RunUpAnalysis
    healthy_analysis: RunUpAnalysis | None
    settings: FESettings
    critical: float | None

    def made_for(self, settings: FESettings, compare: bool) -> bool:
        """Whether these are the views :func:`runups` makes of ``settings`` and ``compare``."""
        return self.settings == settings and (self.healthy is not None) == _with_healthy(settings, compare)


def _with_healthy(settings: FESettings, compare: bool) -> bool:
    """Whether :func:`runups` adds the healthy rotor's run-up: compared, and there is a crack to compare."""
    return compare and settings.cracked


def _finite(run: RunUp) -> RunUp:
    tr = run.result
    if not all(np.isfinite(a).all() for a in (tr.t, tr.speed, tr.angle, tr.x, tr.y)):
        raise ValueError("the run-up produced non-finite values (NaN or inf); nothing was plotted")
    return run


@pn.cache(max_items=compute.CACHE_ITEMS)
def _healthy_analysis(key: compute.SettingsKey) -> RunUpAnalysis:
    """The analysis of the healthy rotor's run-up at the output node of ``settings_of(key)`` (cached, as the
    run-up is: a crack-depth step changes neither; 12 ms per step on this machine)."""
    return analyse(compute.runup(compute.settings_of(key), healthy=True))


def runups(settings: FESettings, compare: bool) -> RunUpViews:
    """The run-up for ``settings`` and, if ``compare`` and cracked, the healthy rotor's (cached), analysed.

    Raises ValueError when a result holds NaN or inf (the page then shows the message and keeps its views).
    """
    healthy = _finite(compute.runup(settings, healthy=True)) if _with_healthy(settings, compare) else None
    run = _finite(compute.runup(settings))
    criticals = plots.forward_criticals(compute.campbell(settings))
    return RunUpViews(
        run=run, healthy=healthy, analysis=analyse(run),
        healthy_analysis=None if healthy is None else _healthy_analysis(astuple(compute.without_crack(settings))),
        settings=settings, critical=criticals[0].speed if criticals else None,
    )  # fmt: skip


def _criticals_line(cr: CampbellResult) -> str:
    groups = []
    for h in cr.harmonics:
        found = [c for c in cr.critical_speeds if c.harmonic == h]
        if found:
            text = ", ".join(
                f"{rad_s_to_rpm(c.speed):,.0f} ({'F' if c.whirl == 1 else 'B' if c.whirl == -1 else '?'})"
                for c in found
            )
            groups.append(f"{h}X: {text}")
    return "; ".join(groups) or "none in range"


def campbell_readout(cr: CampbellResult, healthy: CampbellResult | None) -> str:
    """Markdown: the critical speeds by harmonic (F forward, B backward) [rpm], unstable ranges, and the
    shift of the first forward 1X critical speed from the healthy rotor's."""
    bands = ", ".join(f"{rad_s_to_rpm(lo):,.0f}–{rad_s_to_rpm(hi):,.0f} rpm" for lo, hi in plots.unstable_ranges(cr))
    line = f"**Critical speeds [rpm]:** {_criticals_line(cr)} · **unstable:** {bands or 'nowhere in range'}"
    if healthy is not None:
        mine, ref = plots.forward_criticals(cr), plots.forward_criticals(healthy)
        if mine and ref:
            shift = rad_s_to_rpm(mine[0].speed - ref[0].speed)
            line += (
                f" · **first forward 1X critical vs healthy:** {rad_s_to_rpm(mine[0].speed):,.1f} vs "
                f"{rad_s_to_rpm(ref[0].speed):,.1f} rpm (shift {shift:+,.1f} rpm, "
                f"{100.0 * shift / rad_s_to_rpm(ref[0].speed):+.2f} %)"
            )
    return line


def runup_readout(run: RunUp, healthy: RunUp | None) -> str:
    """Markdown: the envelope peak at the output node [mm] and its speed [rpm], vs the healthy rotor's."""
    speed, radius = plots.envelope(run)
    k = int(radius.argmax())
    where = f"node {run.result.nodes[run.node]}, z = {run.result.node_positions[run.node]:.3g} m"
    line = (
        f"**Run peak at the output node ({where}):** {m_to_mm(radius[k]):.4g} mm at {rad_s_to_rpm(speed[k]):,.0f} rpm"
    )
    if healthy is not None:
        h_speed, h_radius = plots.envelope(healthy)
        j = int(h_radius.argmax())
        change = 100.0 * (radius[k] - h_radius[j]) / h_radius[j] if h_radius[j] > 0.0 else float("nan")
        line += (
            f" · **healthy:** {m_to_mm(h_radius[j]):.4g} mm at {rad_s_to_rpm(h_speed[j]):,.0f} rpm "
            f"(peak change {change:+.1f} %)"
        )
    if not run.result.success:
        line += f" · **stopped early:** {run.result.message}"
    return line


#: Share of the first 1X critical speed within which a motor-driven rotor counts as "at" the critical [-].
CAPTURE_BAND = 0.05
#: Share of the run time spent in that band above which a rotor that never got through is "captured" [-].
CAPTURE_SHARE = 0.25


def drive_readout(views: RunUpViews) -> str:
    """Markdown: the drive and, for the motor, whether the rotor got through the first 1X critical speed."""
    s, tr = views.settings, views.run.result
    if s.drive == "ramp":
        kind = "run-down" if s.run_down else "run-up"
        return (f"**Drive:** prescribed {kind} {rad_s_to_rpm(s.start_speed):,.0f} → {rad_s_to_rpm(s.end_speed):,.0f} "
                f"rpm at {s.acceleration:g} rad/s², {tr.t[-1]:.2f} s simulated.")  # fmt: skip
    speed = np.asarray(tr.speed, dtype=float)
    line = (f"**Motor drive:** T₀ = {s.motor_torque:g} N m; speed at {tr.t[-1]:.2f} s: "
            f"{rad_s_to_rpm(speed[-1]):,.0f} rpm (top {rad_s_to_rpm(speed.max()):,.0f} rpm)")  # fmt: skip
    if views.critical is None:
        return line + "; no 1X critical speed in range."
    crit = views.critical
    near = float(np.mean(np.abs(speed - crit) < CAPTURE_BAND * crit)) * float(tr.t[-1])
    line += (
        f"; {near:.2f} s within ±{100 * CAPTURE_BAND:.0f} % of the first 1X critical ({rad_s_to_rpm(crit):,.0f} rpm)"
    )
    if speed.max() > (1.0 + CAPTURE_BAND) * crit:
        return line + " · **passed the critical speed**."
    if near > CAPTURE_SHARE * float(tr.t[-1]):
        return line + " · **captured at the critical speed (Sommerfeld effect)**: more torque or less unbalance."
    return line + " · has not reached the critical speed in the run time."


class Notice:
    """A message shown in a Markdown pane (``box``), empty while hidden: an Alert whose ``visible`` or whose
    container changed after the first render did not appear in the browser (panel-material-ui 0.16)."""

    STYLES = {
        "error": {"color": "#5f2120", "background": "#fdeded", "border-left": "4px solid #d32f2f"},
        "warning": {"color": "#663c00", "background": "#fff4e5", "border-left": "4px solid #ed6c02"},
    }

    def __init__(self, title: str, kind: str) -> None:
        self.title, self._text, self._shown = title, "", False
        style = {**self.STYLES[kind], "padding": "0 8px", "border-radius": "4px"}
        self.box = pn.pane.Markdown("", sizing_mode="stretch_width", styles=style, visible=True)
        self._style = style

    def _render(self) -> None:
        self.box.object = f"**{self.title}.** {self._text}" if self._shown else ""
        self.box.styles = self._style if self._shown else {}

    @property
    def object(self) -> str:
        """The message (Markdown)."""
        return self._text

    @object.setter
    def object(self, text: str) -> None:
        self._text = text
        self._render()

    @property
    def visible(self) -> bool:
        """Whether the message is shown."""
        return self._shown

    @visible.setter
    def visible(self, show: bool) -> None:
        self._shown = bool(show)
        self._render()


def attempt(fn: Any, *args: Any) -> Any:
    """``fn(*args)`` or the error it raised (shown by the page instead of a traceback)."""
    try:
        return fn(*args)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        return exc


def stability_job(settings: FESettings) -> tuple[StabilityMapResult, FESettings]:
    return compute.stability_map(settings), settings


def stability_readout(state: tuple[StabilityMapResult, FESettings] | None) -> str:
    """Markdown: where the map is unstable, and the least stable cell, with the cost of the map."""
    if state is None:
        return "The map is computed when the rotor has a crack (its inputs: supports, crack position and model)."
    sm, settings = state
    k = np.unravel_index(int(np.argmax(sm.growth_rate)), sm.growth_rate.shape)
    worst = (f"least stable: growth {sm.growth_rate[k]:.3g} 1/s (|μ| = {sm.spectral_radius[k]:.4f}) at "
             f"{rad_s_to_rpm(sm.speeds[k[1]]):,.0f} rpm, a/D = {sm.depth_ratios[k[0]]:.2f}")  # fmt: skip
    cells = int(sm.unstable.sum())
    row = int(np.argmin(np.abs(sm.depth_ratios - settings.crack_depth)))
    here = "unstable" if sm.unstable[row].any() else "stable"
    return (f"**Unstable cells:** {cells} of {sm.unstable.size} · {worst} · at a/D ≈ {sm.depth_ratios[row]:.2f} "
            f"(nearest the current {settings.crack_depth:.2f}) the rotor is **{here}** over the sweep.")  # fmt: skip


def support_text(settings: FESettings) -> str:
    kyy = settings.support_stiffness * settings.support_anisotropy
    return (f"Supports: kxx = {settings.support_stiffness:.3g} N/m, kyy = {kyy:.3g} N/m, "
            f"c = {settings.support_damping:.3g} N s/m.")  # fmt: skip
