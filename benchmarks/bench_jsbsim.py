"""JSBSim's raw stepping rate on the albatross (with the per-step wind update), and JSBSimGlider.step.

``raw_jsbsim_rate`` is the reference other benchmarks compare against: one FGFDMExec
loaded from jsbsim_models, the shear's wind set from the altitude every step (the only
work the SITL must add), surfaces held, stepped with ``run()``. Reported in simulated
seconds per wall second (the real-time factor) at the given physics step.
"""

from __future__ import annotations

import time

SIM_SECONDS = 60.0
DT = 1 / 120
# Level glide high above the sea (uniform wind there), so no run ditches mid-benchmark.
START = dict(x=0.0, y=0.0, z=300.0, V=12.0, gamma=-0.05, psi=0.0)


def _glider(dt: float):
    from sitl.plants.base import InitialState
    from sitl.plants.jsbsim_glider import JSBSimGlider
    from sitl.wind import LogisticWind

    return JSBSimGlider(LogisticWind(), InitialState(**START), dt=dt)


def raw_jsbsim_rate(seconds_sim: float = SIM_SECONDS, dt: float = DT) -> float:
    """Simulated seconds per wall second of bare FGFDMExec.run() with the wind set each step.

    Steps per wall second are this times 1 / dt.
    """
    glider = _glider(dt)
    fdm, W = glider.fdm, glider._W
    pm = fdm.get_property_manager()
    h = pm.get_node("position/h-sl-ft")
    wind_north = pm.get_node("atmosphere/wind-north-fps")
    steps = int(round(seconds_sim / dt))
    start = time.perf_counter()
    for _ in range(steps):
        wind_north.set_double_value(-W(h.get_double_value() * 0.3048) / 0.3048)
        fdm.run()
    wall = time.perf_counter() - start
    glider.close()
    return steps * dt / wall


def glider_step_rate(seconds_sim: float = SIM_SECONDS, dt: float = DT) -> float:
    """Simulated seconds per wall second of JSBSimGlider.step (wind, inner loops, state)."""
    glider = _glider(dt)
    steps = int(round(seconds_sim / dt))
    start = time.perf_counter()
    for k in range(steps):
        glider.step(0.3 if (k // 600) % 2 else -0.3)  # a turn reversal every 5 s
        glider.state()
    wall = time.perf_counter() - start
    if glider.ditched:
        raise RuntimeError(f"benchmark glider ditched at t = {glider.ditch_time:.1f} s")
    glider.close()
    return steps * dt / wall


def main() -> list[str]:
    raw = raw_jsbsim_rate()
    plant = glider_step_rate()
    return [
        f"raw JSBSim albatross + wind update, dt = 1/{round(1 / DT)} s: {raw / DT:,.0f} steps/s = "
        f"{raw:,.0f}x real time ({SIM_SECONDS:.0f} s simulated)",
        f"JSBSimGlider.step incl. inner loops and state(): {plant / DT:,.0f} steps/s = {plant:,.0f}x "
        f"real time; ratio to raw JSBSim {plant / raw:.2f}",
    ]


if __name__ == "__main__":
    for line in main():
        print(line)
