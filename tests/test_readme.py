"""The README's promises: its Python example runs, and CI runs its test command."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import hsi_pin

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_ci_runs_the_readme_test_command():
    commands = re.findall(r"^make (\w+)\s+#", README, re.M)
    assert commands[:2] == ["run", "test"]
    ci = (ROOT / ".ci" / "run").read_text()
    assert re.search(r"^make test$", ci, re.M), ".ci/run must call exactly `make test`"


@pytest.mark.slow
def test_readme_python_example_runs(tmp_path):
    code = re.findall(r"```python\n(.*?)```", README, re.S)
    assert code, "the README has a Python example"
    script = tmp_path / "example.py"
    script.write_text(code[0])
    # run from an unrelated folder: the built-in walker ships as package data; the
    # hsi_pin the tests import (installed, or a source tree on PYTHONPATH) is the one used
    env = {**os.environ, "PYTHONPATH": str(Path(hsi_pin.__file__).resolve().parents[1])}
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600, env=env)
    assert done.returncode == 0, done.stderr
    assert "converged: True" in done.stdout
    assert "peak midspan acceleration" in done.stdout
