# Defaults of `python -m sitl bridge`. A file given with --config is merged over this one
# (only the keys it names change); every key is validated (companion.schema), a wrong one
# ends the bridge with exit code 2 naming it.

vehicle:
  sysid: 1              # MAVLink system id (SYSID_THISMAV), DESIGN.md: 1
  compid: 1             # MAVLink component id (MAV_COMP_ID_AUTOPILOT1)
  initial_mode: FBWA    # MANUAL, STABILIZE, FBWA or GUIDED (ArduPlane custom modes)

# Home: at sea level (z = 0 is the sea surface), at the paper frame's origin (x = y = 0).
# Bird Island, South Georgia: a wandering-albatross colony in the Southern Ocean.
home:
  lat_deg: -54.0
  lon_deg: -38.05

# The paper's x0 = [x, y, z, V, gamma, psi]; default: case 1 of the paper.
initial:
  x: -16.0      # m, East
  y: 15.0       # m, North
  z: 10.0       # m, height above the sea
  V: 14.0       # m/s, airspeed
  gamma: -0.7   # rad, air-relative flight path angle
  psi: -0.1     # rad, air-relative heading from East, counter-clockwise

# Wind from North to South (wind_north = -W(z)); the paper's table "Wind model parameters".
wind:
  logistic:
    W0: 7.8            # m/s
    delta: 0.6666667   # m, shear layer thickness
    zm: 5.0            # m, shear layer height
  log:
    V_ref: 15.0        # m/s at z_ref
    z_ref: 10.0        # m
    z0: 0.03           # m, roughness length
    z_floor: 0.1       # m, the profile is held constant below this height

plant:
  # The aircraft both plants fly (sitl/aircraft.py): albatross (the paper's) or ds3m (a 3 m, 5 kg
  # RC dynamic-soaring glider). JSBSim flies its XML; the point mass its mass, wing area and polar,
  # read from that XML; both its vehicle's held CL and CL schedule, from sitl/aircraft.py's table.
  aircraft: albatross
  CL: null                     # lift coefficient the vehicle's pitch loop holds (null: the aircraft's, albatross 1.5)
  # Unload the wing above an airspeed: CL = clip(CL - slope (V - above_mps), CL_min, CL)
  # (sitl/autopilot/cl_schedule.py). Off: CL is held whatever the speed, as in the paper.
  # null: the aircraft's (albatross: slope 0.1473 CL per m/s above 18.7475 m/s, CL_min 0.4268).
  CL_schedule:
    enabled: false
    slope: null                # CL per m/s
    above_mps: null            # m/s
    CL_min: null
  point_mass:
    physics_rate_hz: 200       # RK4 steps per second (an integer multiple of telemetry.tick_rate_hz)
    bank_time_constant_s: 0.1  # first-order lag of the roll loop
  jsbsim:
    physics_rate_hz: 150       # JSBSim steps per second (an integer multiple of telemetry.tick_rate_hz)

telemetry:
  tick_rate_hz: 50       # the telemetry clock: one frame per tick, the highest stream rate
  heartbeat_rate_hz: 1.0
  # ArduPilot stream groups, Hz (the SR0_* parameters; REQUEST_DATA_STREAM changes them):
  stream_rates_hz:
    EXT_STAT: 2          # SYS_STATUS, NAV_CONTROLLER_OUTPUT
    POSITION: 10         # GLOBAL_POSITION_INT, LOCAL_POSITION_NED
    EXTRA1: 10           # ATTITUDE
    EXTRA2: 10           # VFR_HUD
    EXTRA3: 2            # WIND, SYSTEM_TIME

lockstep:
  timeout_s: 1.0         # wall-clock wait for a setpoint before the frame counts as missed
  # Before a client's first HEARTBEAT the t = 0 frame is re-sent this often (s; 0: every
  # timeout_s), so a listener that bound its port just after the first frame hears the
  # next one at once instead of a timeout later. The physics does not move meanwhile.
  resend_before_heartbeat_s: 0.02
  # Poll for the setpoint without blocking for up to this long (s) before sleeping in
  # select: a busy wait, faster when the client answers within it and has its own core;
  # 0 (default): select only, no busy loop.
  spin_s: 0.0
  # How old a setpoint may be and still release frame k: the bridge steps past t_k once a
  # setpoint stamped >= t_k - latency_s has come. 0: the setpoint for t_k itself. A link
  # with a delay needs its round trip here, or every frame times out (sitl run sets it
  # from a scenario's link_faults).
  latency_s: 0.0

realtime:
  wait_for_heartbeat: true   # hold t = 0 until a client's HEARTBEAT arrives (lockstep always does)

report_interval_s: 10.0  # wall-clock period of the progress/counter log line

# Reboot the vehicle in flight (fault injection): at each plant time in `at_s` the
# autopilot goes silent for `silent_s` (the glider flies on wings level, input is ignored),
# then comes back as a fresh vehicle in `mode` (null: vehicle.initial_mode) with its
# parameters and stream rates as configured and time_boot_ms counting from the reboot.
reboot:
  at_s: []
  silent_s: 1.0
  mode: null

# ArduPlane parameters served over PARAM_* (values at start; PARAM_SET changes them).
params:
  ROLL_LIMIT_DEG: 80.0   # deg; ArduPlane's default is 45, dynamic soaring banks harder
  GUIDED_TIMEOUT: 3.0    # s without SET_ATTITUDE_TARGET before GUIDED flies wings level

setpoint:
  quaternion_norm_tolerance: 0.01   # | |q| - 1 | above this: the setpoint is dropped

# ---- Real air and real sensors (docs/bridge.md, "Air and sensors"). All off by default: the
# bridge then flies the paper's steady wind from the North with perfect sensors, as before.

# Continuous turbulence: MIL-F-8785C / MIL-HDBK-1797 Dryden, low-altitude model (scale
# lengths and intensities from the height and W20, the wind at 20 ft). Point mass:
# sitl/turbulence.py; JSBSim: JSBSim's own model with the same intensity and seed.
turbulence:
  intensity: none              # none, light (W20 15 kt), moderate (30 kt), severe (45 kt), W20 in m/s, or
                               # marine: scaled to the mean wind over the sea (sitl/marine_turbulence.py)
  seed: 0                      # the noise's seed (point mass: numpy; JSBSim: atmosphere/randomseed)
  reference_height_m: 10.0     # point mass: the forming filters are made once for this height...
  reference_airspeed_mps: 15.0 # ...and this airspeed; JSBSim uses the actual height and airspeed
  jsbsim_model: tustin         # JSBSim's turb-type: tustin (4, the Dryden filters) or milspec (3, first-order v, w)
  friction_velocity_mps: null  # marine only: u* in m/s; null: from the mean wind (the log profile's own, or
                               # the logistic's 10 m wind with Large and Pond's drag coefficient)

# Discrete 1-cosine gusts (sitl/gusts.py), a list of
#   {amplitude_mps, length_m, shape: pulse|step, from_deg, up_deg,
#    at_time_s: T  |  at_x_m: X, at_y_m: Y, radius_m: R}
gusts: []

# A mean wind that changes: the direction it comes from at t = 0 (deg from North, clockwise),
# and events {at_s, over_s (0: a step), W0 | V_ref | zm | from_deg: the value to reach}.
wind_schedule:
  from_deg: 0.0
  events: []

# Sensor errors at the MAVLink edge (sitl/bridge/sensors.py). preset: none (perfect sensors)
# or realistic; any value given below overrides the preset's (null: the preset's).
sensors:
  preset: none
  seed: 0
  airspeed: {noise_pa: null, bias_pa: null}          # differential pressure: realistic 2 Pa, 2 Pa
  altitude: {noise_m: null, bias_m: null}            # barometric height: realistic 0.2 m, 0.5 m
  attitude: {noise_deg: null, bias_deg: null,        # roll and pitch: realistic 0.5 deg, 0.2 deg
             yaw_noise_deg: null, yaw_bias_deg: null} # yaw: realistic 1 deg, 1 deg
  latency: {attitude_s: null, position_s: null}      # realistic 0.02 s, 0.1 s (whole telemetry ticks)
  wind: {lag_s: null, noise_mps: null}               # the WIND estimate: realistic lag 5 s, wander 0.3 m/s

# ---- ArduPilot's JSON physics backend (`python -m sitl bridge --json`, sitl/bridge/json_loop.py;
# docs/arduplane.md). ArduPlane started with `--model JSON:127.0.0.1` flies the JSBSim albatross
# through its servo outputs; the bridge's own bank and CL loops are off.
json:
  port: 9002             # UDP port the physics listens on; `--instance N` adds 10 N (ArduPilot's -I N)
  # The physics step, 1 / rate_hz (null: the frame rate of ArduPilot's first packet, its
  # SIM_RATE_HZ). ArduPilot's clock follows the answers' timestamps, so this is the pair's rate.
  rate_hz: 400
  # Before the release the glider is carried along its initial line at constant height and
  # velocity, wings level (a tow): ArduPlane's GPS, EKF and arming settle on a steady state.
  # Released after tow_s seconds of physics time, or on SIGUSR1, whichever comes first
  # (null: only on SIGUSR1).
  tow_s: 30.0
  idle_timeout_s: 30.0   # no servo packet for this long (wall time, after the first): the flight ends
  # ArduPlane's outputs (SERVOn_FUNCTION 1 aileron, 2 elevator, 4 rudder; 3 throttle is ignored:
  # no motor) -> this model's surfaces: PWM 1000..1500..2000 is -1..0..1 of max_deg. reversed: the
  # model's sign is the opposite of ArduPlane's (its elevator > 0 is trailing edge down, nose down;
  # its rudder > 0 yaws the nose left).
  surfaces:
    aileron: {channel: 1, max_deg: 20.0, reversed: false}
    elevator: {channel: 2, max_deg: 20.0, reversed: true}
    rudder: {channel: 4, max_deg: 35.0, reversed: true}
  # White noise on the answers' accelerometer and gyro, per physics step (standard deviations);
  # 0: none. ArduPilot's own SIM_ACC*_RND / SIM_GYR*_RND do nothing on a glider (no throttle).
  imu_noise: {accel_mps2: 0.0, gyro_dps: 0.0, seed: 1}
