"""Shared by every test folder; kept minimal (it must not import panel: tests/unit checks rotorlab alone)."""

import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:  # the Panel app lives in ROOT/app, next to src/
    sys.path.insert(0, str(ROOT))
_DASK_SCRATCH = pytest.StashKey[str]()


def pytest_configure(config: pytest.Config) -> None:
    """dask's LocalCluster (the sweep tests) keeps its lock files in <tmp>/dask-scratch-space, which outlives the
    run; this run's clusters use a folder of their own, removed at the end."""
    scratch = tempfile.mkdtemp(prefix="rotorlab-dask-")
    config.stash[_DASK_SCRATCH] = scratch
    os.environ.setdefault("DASK_TEMPORARY_DIRECTORY", scratch)


def pytest_unconfigure(config: pytest.Config) -> None:
    shutil.rmtree(config.stash.get(_DASK_SCRATCH, ""), ignore_errors=True)
