"""The README's Python example runs as written, and so does python/examples/room_fire.py."""
from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys

from conftest import REPO


def readme_python_blocks() -> list[str]:
    text = (REPO / "README.md").read_text()
    section = text.split("\n## Python", 1)
    assert len(section) == 2, "README.md has no '## Python' section"
    body = section[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", body, flags=re.S)
    assert blocks, "the README's Python section has no python block"
    return blocks


def test_readme_example_runs_as_written():
    for code in readme_python_blocks():
        done = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        # It prints what it says it prints.
        assert "(160, 240) float32" in done.stdout, done.stdout


def test_room_fire_example(tmp_path):
    out = tmp_path / "lambda.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    script = REPO / "python" / "examples" / "room_fire.py"
    done = subprocess.run(
        [sys.executable, str(script), "--out", str(out)], cwd=tmp_path, capture_output=True, text=True, env=env, timeout=300
    )
    assert done.returncode == 0, done.stderr
    assert "61 frames from 0 to 300 s" in done.stdout
    assert re.search(r"A: lambda peaks at 0\.\d+ at t = \d+ s", done.stdout), done.stdout
    if importlib.util.find_spec("matplotlib") is None:
        assert "matplotlib is not installed" in done.stdout
        assert not out.exists()
    else:
        assert out.stat().st_size > 1000
