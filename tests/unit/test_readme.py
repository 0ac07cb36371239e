"""The README's Python example runs as written (documentation that drifts from the API is a defect)."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_readme_python_example_runs(monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    assert blocks, "README.md has no Python example"
    monkeypatch.chdir(ROOT)  # the example names files relative to the repository root
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102 - our own documentation
    assert namespace["eig"].bands and namespace["runup"].success and namespace["response"].success
