"""Every compiled kernel releases the GIL while it runs.

The dashboard computes its FE run-ups and Cardan simulations in threads of the server process
(app.limits.compute_pool); a kernel that held the GIL would stop the event loop, and every other session's
sliders, for the whole run (seconds for the slowest run-up).
"""

from __future__ import annotations

import importlib

import pytest
from numba.core.registry import CPUDispatcher

KERNEL_MODULES = (
    "rotorlab.analyses._expm",
    "rotorlab.analyses._small_eig",
    "rotorlab.integrate._newmark_kernel",
    "rotorlab.models._cardan_kernel",
    "rotorlab.signal._ridge_kernel",
)


@pytest.mark.parametrize("name", KERNEL_MODULES)
def test_every_kernel_is_compiled_without_the_gil(name: str) -> None:
    module = importlib.import_module(name)
    kernels = {k: v for k, v in vars(module).items() if isinstance(v, CPUDispatcher)}
    assert kernels, f"no numba kernels found in {name}"
    holding = sorted(k for k, v in kernels.items() if not v.targetoptions.get("nogil"))
    assert not holding, f"{name}: kernels compiled with the GIL held: {holding}"
