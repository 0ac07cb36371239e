"""Shared by every test folder; kept minimal (it must not import panel: tests/unit checks rotorlab alone)."""

import importlib.util
import os
import shutil
import sys
import tempfile
from pathlib import Path
from types import ModuleType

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


@pytest.fixture(scope="session")
def bench_load() -> ModuleType:
    """``benchmarks/bench_load.py`` as a module: its Bokeh-protocol client (``Session``), ``Server`` and helpers,
    which the server and page tests use as the load benchmark does (benchmarks/ is not a package)."""
    spec = importlib.util.spec_from_file_location("bench_load", ROOT / "benchmarks" / "bench_load.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_load"] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module
