"""Paper 001 figure presets of the FE page: ``assets/presets/paper001_fig*.toml``, each a title, a caption saying
what the figure shows and a ``[form]`` table of FE form values (display units), applied in one click."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from app.fe.forms import PRESET_DIR

#: File names of the FE figure presets in assets/presets.
PATTERN = "paper001_fig*.toml"


@dataclass(frozen=True, slots=True, kw_only=True)
class FigurePreset:
    """One figure preset.

    Attributes
    ----------
    title : str
        Menu label (the figure).
    caption : str
        What the figure shows and what to vary (Markdown).
    form : dict
        FE form field -> value (display units, as the sidebar shows them).
    """

    title: str
    caption: str
    form: dict[str, Any]


@lru_cache(maxsize=1)
def _load() -> tuple[tuple[str, FigurePreset], ...]:
    items = []
    for path in sorted(PRESET_DIR.glob(PATTERN)):
        with path.open("rb") as fh:
            data = tomllib.load(fh)
        items.append((path.stem, FigurePreset(title=str(data["title"]), caption=str(data["caption"]),
                                              form=dict(data["form"]))))  # fmt: skip
    return tuple(items)


def figure_presets() -> dict[str, FigurePreset]:
    """The figure presets by file stem, in file-name order."""
    return dict(_load())
