"""Every lazily re-exported public name resolves to an object of that name (a rename breaks this test)."""

import importlib
import pkgutil

import pytest

import rotorlab


def _packages():
    yield "rotorlab"
    for info in pkgutil.iter_modules(rotorlab.__path__, "rotorlab."):
        if info.ispkg:
            yield info.name


@pytest.mark.parametrize("package", list(_packages()))
def test_exports_resolve(package):
    module = importlib.import_module(package)
    names = getattr(module, "__all__", [])
    for name in names:
        obj = getattr(module, name)
        assert obj is not None
        if hasattr(obj, "__name__") and callable(obj):
            assert obj.__name__ == name, f"{package}.{name} resolves to {obj.__name__}"
    assert sorted(set(names)) == sorted(names)
