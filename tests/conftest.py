"""Shared by every test folder; kept minimal (it must not import panel: tests/unit checks rotorlab alone)."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:  # the Panel app lives in ROOT/app, next to src/
    sys.path.insert(0, str(ROOT))
