"""The numerics package must not pull in the web or plotting stack (the dependency arrow is app -> rotorlab)."""

import subprocess
import sys

FORBIDDEN = ("panel", "bokeh", "holoviews", "plotly", "matplotlib")


def test_importing_rotorlab_loads_no_ui_package():
    code = (
        "import sys, pkgutil, importlib, rotorlab\n"
        "for m in pkgutil.walk_packages(rotorlab.__path__, 'rotorlab.'):\n"
        "    if not m.name.split('.')[-1].startswith('_build'):\n"
        "        importlib.import_module(m.name)\n"
        f"bad = sorted({{n.split('.')[0] for n in sys.modules}} & set({FORBIDDEN!r}))\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"rotorlab imported {out.stdout.strip()}"
