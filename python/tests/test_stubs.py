"""The type stubs (sightline/_sightline.pyi) match the compiled module: mypy's stubtest checks
every class, method, signature and default against the runtime."""
from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import pytest


def test_type_stubs_match_the_module(tmp_path):
    if importlib.util.find_spec("mypy") is None:
        reason = "mypy is not installed (pip install mypy)"
        if os.environ.get("CI") == "true":
            pytest.fail(reason)
        pytest.skip(f"skipped: {reason}")
    done = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "sightline", "--mypy-config-file", os.devnull],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Success" in done.stdout
