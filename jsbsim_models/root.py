"""Where this project's JSBSim aircraft live: the JSBSim root directory is this folder."""

from __future__ import annotations

from pathlib import Path

#: The JSBSim root directory: holds ``aircraft/<name>/<name>.xml`` (and ``engine/``, ``systems/``).
ROOT = Path(__file__).resolve().parent

ALBATROSS = "albatross"


def aircraft_file(name: str = ALBATROSS) -> Path:
    """Path of an aircraft's XML in this folder; a clear error when it is missing."""
    path = ROOT / "aircraft" / name / f"{name}.xml"
    if not path.is_file():
        raise FileNotFoundError(f"JSBSim aircraft {name!r} not found at {path}")
    return path
