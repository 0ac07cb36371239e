"""rotorlab.signal imports no plotting or UI package, and loads ssqueezepy only when a transform needs it."""

import subprocess
import sys

MODULES = ["spectrum", "stft", "order_tracking", "keyphasor", "synchrosqueeze"]
FORBIDDEN = ["matplotlib", "panel", "bokeh", "holoviews", "plotly", "ssqueezepy"]


def test_signal_modules_import_lightly() -> None:
    code = (
        "import sys\n"
        + "".join(f"import rotorlab.signal.{m}\n" for m in MODULES)
        + f"print(','.join(m for m in {FORBIDDEN!r} if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
