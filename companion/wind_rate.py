"""Wdot, the rate of change of the wind felt along the flight, estimated from measured wind.

J1 needs Wdot = dW/dt along the trajectory. The companion has no wind model (that is
the paper's point), so it differentiates the measured wind speed W (from the WIND
message) with a band-limited differentiator s / (tau s + 1): a true derivative below
1/tau rad/s, a gain bounded by 1/tau above it, so sensor noise and the steps of a
slowly updated WIND message are not amplified without limit. The filter is the
continuous transfer function discretised by ``companion.lti`` (Tustin) at the ESC's
step; its price is a lag of about tau seconds.
"""

from __future__ import annotations

from companion.lti import DiscreteLTI


class WindRateEstimator:
    """Wdot (m/s^2) from samples of W (m/s) taken every ``dt`` seconds."""

    def __init__(self, dt: float, tau_s: float = 0.05) -> None:
        if not tau_s > 0:
            raise ValueError(f"wind-rate filter time constant must be > 0, got {tau_s}")
        self.dt = dt
        self.tau_s = tau_s
        self.filter = DiscreteLTI.from_tf([1.0, 0.0], [tau_s, 1.0], dt)
        self._started = False

    def reset(self) -> None:
        """Forget the history: the next sample starts the filter settled (Wdot = 0)."""
        self._started = False

    def step(self, wind_speed: float) -> float:
        if not self._started:
            self.filter.settle(wind_speed)  # as if W had always been this: no start-up spike
            self._started = True
        return float(self.filter.step(wind_speed)[0])
