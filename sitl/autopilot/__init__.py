"""The simulated vehicle's own inner loops (bank tracking, CL hold) and their measured performance.

``loops`` holds the pure controllers a plant owns and steps; ``performance`` flies them
on the JSBSim glider and measures step, sinusoid, CL-hold and roll-rate figures.
"""

from sitl.autopilot.loops import (
    AirframeMeasurements,
    BankController,
    BankLoopGains,
    CLHoldController,
    CLHoldGains,
    InnerLoopConfig,
    InnerLoops,
    SurfaceCommands,
)

__all__ = [
    "AirframeMeasurements", "BankController", "BankLoopGains", "CLHoldController", "CLHoldGains",
    "InnerLoopConfig", "InnerLoops", "SurfaceCommands",
]
