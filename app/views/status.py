"""A visible message area: what could not be computed or plotted, and why (never a silent blank plot)."""

from __future__ import annotations

from typing import Any

import panel_material_ui as pmui


class StatusArea:
    """An alert listing one message per source (a view), hidden when there is none."""

    def __init__(self, title: str = "Not shown") -> None:
        self._messages: dict[str, str] = {}
        self.alert = pmui.Alert(
            "", title=title, severity="error", visible=False, sizing_mode="stretch_width", name="status"
        )

    def report(self, source: str, message: str) -> None:
        """Show ``message`` for ``source`` (replacing its previous one)."""
        self._messages[source] = message
        self._show()

    def clear(self, source: str) -> None:
        """Remove the message of ``source``, if any."""
        if self._messages.pop(source, None) is not None:
            self._show()

    @property
    def messages(self) -> dict[str, str]:
        """The current messages by source."""
        return dict(self._messages)

    def _show(self) -> None:
        self.alert.object = "\n".join(f"- **{k}:** {v}" for k, v in self._messages.items())
        self.alert.visible = bool(self._messages)

    def __panel__(self) -> Any:
        return self.alert
