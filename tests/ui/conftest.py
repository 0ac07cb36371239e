"""Browser-test fixtures: Debian's chromium through pytest-playwright, and the app served in-process.

The server is started exactly as ``panel serve app/main.py`` would start it (``pn.serve`` on the script
path), on a free port, and the fixture waits until its ``/liveness`` endpoint answers. No browser is
downloaded: pytest-playwright's launch arguments are pointed at /usr/bin/chromium.
"""

import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from _serving import serve

ROOT = Path(__file__).resolve().parents[2]
APP = ROOT / "app" / "main.py"
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 1400, "height": 1000}


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args: dict[str, Any]) -> dict[str, Any]:
    """pytest-playwright's own fixture, pointed at Debian's chromium (no `playwright install` here)."""
    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: `apt-get install chromium` (make test does it)")
    return {**browser_type_launch_args, "executable_path": CHROMIUM, "args": CHROMIUM_ARGS}


@pytest.fixture(scope="session")
def browser_context_args(browser_context_args: dict[str, Any]) -> dict[str, Any]:
    return {**browser_context_args, "viewport": VIEWPORT}


@pytest.fixture(autouse=True)
def no_console_errors(request: pytest.FixtureRequest) -> Iterator[None]:
    """Every browser test on pytest-playwright's ``page`` fails if that page logs an error to its console or
    raises one (issue #8: a console-error check on every test); ``@pytest.mark.console_errors_expected`` for a
    test that logs one on purpose. Tests that open pages of their own check those themselves."""
    if "page" not in request.fixturenames or request.node.get_closest_marker("console_errors_expected"):
        yield
        return
    page = request.getfixturevalue("page")
    errors: list[str] = []
    page.on("console", lambda message: errors.append(f"console: {message.text}") if message.type == "error" else None)
    page.on("pageerror", lambda error: errors.append(f"page error: {error}"))
    yield
    assert not errors, f"the page reported errors: {errors[:3]}"


@pytest.fixture(scope="module")
def served_app() -> Iterator[str]:
    """URL of app/main.py served in this process (threaded), stopped after the module's tests."""
    with serve({"main": str(APP)}, "main", "app") as url:
        yield url
