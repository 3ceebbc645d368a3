"""The runnable example of docs/engine-api.md runs as written."""

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "engine-api.md"
MARKER = "<!-- tests/dem/test_dem_doc_example.py runs the next block"


def test_engine_api_example_runs(capsys):
    text = DOC.read_text()
    block = re.search(r"```python\n(.*?)```", text[text.index(MARKER):], re.S).group(1)
    exec(compile(block, str(DOC), "exec"), {})
    out = capsys.readouterr().out
    assert "contacts per grain" in out
