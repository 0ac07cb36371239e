"""Fixtures for driving the app's forms, plots and views without a browser."""

from collections.abc import Iterator

import panel as pn
import pytest
from app.forms import DeLavalForm, RunForm


@pytest.fixture(autouse=True)
def _fresh_panel_state() -> Iterator[None]:
    """pn.cache is process-global: start every test with empty caches and no leftover sessions."""
    pn.state.clear_caches()
    yield
    pn.state.clear_caches()
    pn.state.reset()


@pytest.fixture
def rotor_form() -> DeLavalForm:
    return DeLavalForm()


@pytest.fixture
def run_form() -> RunForm:
    return RunForm()
