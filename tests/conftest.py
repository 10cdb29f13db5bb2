"""Shared test fixtures: the repository root and a runner for the project's CLIs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def run_cli():
    """Run ``python -m MODULE ARGS`` in the repo; return the CompletedProcess."""

    def _run(module: str, *args: str, timeout: float = 120, **kwargs) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", module, *map(str, args)], cwd=ROOT,
                              capture_output=True, text=True, timeout=timeout, **kwargs)

    return _run
