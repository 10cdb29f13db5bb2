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


def load_fdm(aircraft: str = ALBATROSS, dt: float = 1.0 / 150.0):
    """A quiet ``jsbsim.FGFDMExec`` on this root with ``aircraft`` loaded and its step ``dt`` set."""
    import jsbsim  # the world's dependency (the [sitl] extra), imported where a model is built

    jsbsim.FGJSBBase().debug_lvl = 0
    fdm = jsbsim.FGFDMExec(str(ROOT))
    fdm.set_debug_level(0)
    fdm.set_aircraft_path("aircraft")
    fdm.set_engine_path("engine")
    fdm.set_systems_path("systems")
    if not fdm.load_model(aircraft):
        raise RuntimeError(f"JSBSim could not load aircraft {aircraft!r} from {ROOT}")
    fdm.set_dt(dt)
    return fdm
