"""Shared test fixtures (the repository root, a runner for the project's CLIs, the ArduPlane
binary) and the grouping of the tests for ``make test``'s two pytest-xdist workers."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Test files whose checks lean on wall-clock timing (lockstep frames missed, lossy-link
#: bounds, stall and link-loss detection, the MAVProxy route, latency under a flood): under
#: ``make test`` (``--dist loadgroup``) they share one xdist group, so they run one after
#: another on one worker and never beside each other.
TIMING_SENSITIVE = {"test_run_paper.py", "test_link_faults.py", "test_run_processes.py",
                    "test_companion_vehicle.py", "test_companion_fuzz.py", "test_bridge_mavproxy.py"}


def pytest_collection_modifyitems(config, items):
    """Every test in an xdist group: a timing-sensitive file's in ``timing``, any other file's
    in one of its own (so a module's fixtures are set up on one worker, once)."""
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            name = item.path.name
            item.add_marker(pytest.mark.xdist_group("timing" if name in TIMING_SENSITIVE else name))


@pytest.fixture
def run_cli():
    """Run ``python -m MODULE ARGS`` in the repo; return the CompletedProcess."""

    def _run(module: str, *args: str, timeout: float = 120, **kwargs) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", module, *map(str, args)], cwd=ROOT,
                              capture_output=True, text=True, timeout=timeout, **kwargs)

    return _run


@pytest.fixture
def run_scenario(run_cli, tmp_path):
    """Fly scenario data (a shipped scenario's, edited) with ``sitl run --no-figures`` into
    tmp_path/run; return (the CompletedProcess, report.json's data, the run folder)."""
    import json

    import yaml

    def _fly(data: dict, *args: str, name: str = "scenario", timeout: float = 180) -> tuple:
        path = tmp_path / f"{name}.yaml"
        path.write_text(yaml.safe_dump(data))
        out = tmp_path / "run"
        done = run_cli("sitl", "run", path, "--out", out, "--no-figures", *args, timeout=timeout)
        return done, json.loads((out / "report.json").read_text()), out

    return _fly


@pytest.fixture
def arduplane_binary(monkeypatch):
    """ArduPlane SITL as configured: $ARDUPLANE_BINARY, else ../shared/ardupilot/arduplane next to
    the repository (the workplace's and CI's configuration); the test skips, saying why, without it."""
    import os

    from sitl.run.arduplane import BINARY_ENV

    configured = os.environ.get(BINARY_ENV)
    if not configured:
        shared = ROOT.parent / "shared" / "ardupilot" / "arduplane"
        if not shared.is_file():
            pytest.skip(f"no ArduPlane SITL binary: set ${BINARY_ENV} (looked for {shared})")
        configured = str(shared)
        monkeypatch.setenv(BINARY_ENV, configured)
    if not os.access(configured, os.X_OK):
        pytest.skip(f"${BINARY_ENV}={configured} is not an executable file")
    # absolute: the tests start it in their own working directories (a relative
    # $ARDUPLANE_BINARY, as docs/arduplane.md exports it, would not be found there)
    resolved = Path(configured).resolve()
    monkeypatch.setenv(BINARY_ENV, str(resolved))
    return resolved
