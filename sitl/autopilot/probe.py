"""The JSBSim model's inner loops as a pure function: surfaces from given measurements, frame by frame.

``LoopProbe`` loads the albatross with its loops (jsbsim_models/systems/albatross-inner-loops.xml),
freezes the airframe (JSBSim's integrators off) and stops the loops' own sensing
(``ap/measure`` = 0), so each ``step(bank_command, measurements)`` writes the measurements into
``ap/meas/*``, runs one JSBSim frame and returns the surfaces the loops commanded: the loops
checked on numbers a test chooses, as they run in every flight. Heavy (a JSBSim instance):
for tests and the figures, not for flights.
"""

from __future__ import annotations

from sitl.autopilot.loops import AirframeMeasurements, InnerLoopConfig, SurfaceCommands, loop_properties

#: AirframeMeasurements field -> the loops' measured property.
MEASURED = {
    "roll": "ap/meas/roll-rad", "pitch": "ap/meas/pitch-rad",
    "p": "ap/meas/p-rad_sec", "q": "ap/meas/q-rad_sec", "r": "ap/meas/r-rad_sec",
    "alpha": "ap/meas/alpha-rad", "beta": "ap/meas/beta-rad", "airspeed": "ap/meas/airspeed-mps",
    "CL": "ap/meas/CL", "load_factor": "ap/meas/load-factor",
}


class LoopProbe:
    """One frozen albatross whose loops run on given measurements at frame time ``dt``."""

    def __init__(self, config: InnerLoopConfig, dt: float) -> None:
        from jsbsim_models.root import ALBATROSS, load_fdm

        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.config, self.dt = config, dt
        fdm = load_fdm(ALBATROSS, dt)
        for name, value in loop_properties(config).items():
            fdm[name] = value
        fdm["ap/engaged"] = 0.0
        fdm["ic/h-sl-ft"] = 3000.0
        fdm["ic/vt-fps"] = 40.0
        if not fdm.run_ic():
            raise RuntimeError("JSBSim run_ic failed")
        for name in ("rate/rotational", "rate/translational", "position/rotational", "position/translational"):
            fdm[f"simulation/integrator/{name}"] = 0  # the airframe does not move
        fdm["ap/measure"] = 0.0
        fdm["ap/engaged"] = 1.0
        self.fdm = fdm

    def step(self, bank_command: float, m: AirframeMeasurements) -> SurfaceCommands:
        """One frame of the loops on these measurements: the surfaces they command (rad)."""
        fdm = self.fdm
        fdm["ap/bank-cmd-rad"] = bank_command
        for field, name in MEASURED.items():
            fdm[name] = getattr(m, field)
        fdm.run()
        return SurfaceCommands(fdm["fcs/aileron-cmd-rad"], fdm["fcs/elevator-cmd-rad"], fdm["fcs/rudder-cmd-rad"])

    @property
    def alpha_command(self) -> float:
        """The CL hold's angle-of-attack target of the latest frame (rad)."""
        return self.fdm["ap/alpha-cmd-rad"]

    @property
    def roll_rate_command(self) -> float:
        """The bank loop's roll-rate command of the latest frame (rad/s)."""
        return self.fdm["ap/roll-rate-cmd-rad_sec"]

    @property
    def schedule(self) -> float:
        """The gain schedule (V_ref / V)^2, clipped, of the latest frame."""
        return self.fdm["ap/gain-schedule"]

    def close(self) -> None:
        self.fdm = None
