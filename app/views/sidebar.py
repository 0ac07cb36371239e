"""The sidebar: widgets for the forms, each with its unit in the label and its ``doc`` as tooltip."""

from __future__ import annotations

from typing import Any

import panel as pn
import panel_material_ui as pmui
import param

from app.common import control
from app.forms import DeLavalForm, RunForm, field_names


class ControlPanel(pn.viewable.Viewer):
    """Widgets for a rotor form and a run form, feeding two copies of each.

    The *live* forms follow every slider movement and drive the cheap views (eigenvalues, forced response);
    the *settled* forms follow a slider only when it is released (``value_throttled``) and drive the
    expensive time integration. Switches update both at once.
    """

    def __init__(
        self,
        *,
        rotor: DeLavalForm | None = None,
        run: RunForm | None = None,
        **params: Any,
    ) -> None:
        super().__init__(**params)
        #: Live forms: follow every slider movement (cheap views).
        self.rotor: DeLavalForm = rotor if rotor is not None else DeLavalForm()
        self.run: RunForm = run if run is not None else RunForm()
        #: Settled forms: follow a slider when it is released (the time integration).
        self.settled_rotor = DeLavalForm(**_values(self.rotor))
        self.settled_run = RunForm(**_values(self.run))
        self.widgets: dict[str, Any] = {}
        for live, settled in ((self.rotor, self.settled_rotor), (self.run, self.settled_run)):
            for name in field_names(live):
                self.widgets[name] = control(live, name, settled)

    def settle(self) -> None:
        """Copy the live values into the settled forms (e.g. after a programmatic change)."""
        self.settled_rotor.param.update(**_values(self.rotor))
        self.settled_run.param.update(**_values(self.run))

    def follow_settled(self) -> None:
        """Copy the settled values into the live forms (after the link's values were applied to them)."""
        self.rotor.param.update(**_values(self.settled_rotor))
        self.run.param.update(**_values(self.settled_run))

    def __panel__(self) -> pn.viewable.Viewable:
        rotor = [self.widgets[n] for n in field_names(self.rotor)]
        run = [self.widgets[n] for n in field_names(self.run)]
        alert = pmui.Alert(
            object=self.run.param.error,
            severity="warning",
            visible=self.run.param.error.rx.bool(),
            sizing_mode="stretch_width",
        )
        return pmui.Column(
            pmui.Typography("Rotor (paper 000: m = 3 kg, L = 1 m, R = 10 mm)", variant="subtitle2"),
            *rotor,
            pmui.Typography("Speeds", variant="subtitle2"),
            *run,
            alert,
            sizing_mode="stretch_width",
        )


def _values(form: param.Parameterized) -> dict[str, Any]:
    return {name: getattr(form, name) for name in field_names(form)}
