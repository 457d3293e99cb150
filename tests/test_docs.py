"""The examples in the docs run as written."""

import re
from pathlib import Path

ROOT = Path(__file__).parent.parent


def python_blocks(name):
    return re.findall(r"```python\n(.*?)```", (ROOT / "docs" / name).read_text(), flags=re.S)


def test_api_example_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    first, second, campaign = python_blocks("api.md")[:3]
    namespace = {}
    exec(first.replace('"runs/pair"', repr(str(tmp_path / "pair"))), namespace)
    assert (tmp_path / "pair" / "summary.json").exists()
    exec(second, namespace)
    printed = capsys.readouterr().out.splitlines()
    assert len(printed) >= 10
    exec(campaign, {})   # the committed BCCA store
    rows = capsys.readouterr().out.splitlines()
    assert len(rows) == 3 and all(r.startswith("{'") and (" sticking " in r or " bouncing " in r or " fragmentation " in r)
                                  for r in rows)
