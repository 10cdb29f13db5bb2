"""The SITL bridge: a simulated ArduPlane-like fixed-wing MAVLink vehicle around a ``Plant``.

``vehicle`` (modes, params, setpoints, counters) and ``telemetry_out`` (the unit and frame
conversions) are pure; ``link`` and ``loop`` do sockets and pacing; ``cli`` is the shell.
"""
