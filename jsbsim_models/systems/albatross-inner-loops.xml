<?xml version="1.0"?>
<!--
  The simulated albatross's own inner loops (bank tracking with rudder coordination, CL hold,
  the CL schedule), run by JSBSim in C++ every frame, before the servo actuators of
  albatross.xml's flight_control. Generic: the second airframe (ds3m.xml) flies the same file
  with settings of its own (sitl/aircraft.py's table, written as ap/config/* like every gain).

  One bank command comes in: ap/bank-cmd-rad (NED roll, rad, right wing down +), set by the
  SITL (sitl/plants/jsbsim_glider.py) before each step. Out go the surface commands
  fcs/{aileron,elevator,rudder}-cmd-rad, in the model's sign conventions (albatross.xml).
  Every gain and limit is a property ap/config/<name>, named after the field of
  sitl.autopilot.loops.InnerLoopConfig (and its BankLoopGains, CLHoldGains) whose value the
  SITL writes at start-up; the values below are those dataclasses' defaults, for JSBSim flown
  on its own. The equations are those of docs/jsbsim.md, "The inner loops".

  Timing. JSBSim runs, each frame: Propagate (the new attitude, rates and position), then the
  systems and the flight control, then Auxiliary (alpha, beta, airspeed, qbar) and the
  aerodynamics (CL). So at the flight control of frame k+1 the attitude is frame k+1's while
  the air data and CL are still frame k's. The loops sense one instant, frame k: the
  attitude and rates through a one-frame copy (ap/prev/*, written at the end of every frame),
  the air data as they stand. That is when the SITL's Python loops sensed them (after frame k,
  before frame k+1), so the loops' timing is unchanged.

  States are properties read before they are written in the same frame (a unit delay);
  integrators hold while their surface is on its stop (no windup). ap/engaged = 0 turns the
  loops off (the surfaces then come from outside, as ArduPlane's through the JSON backend);
  ap/measure = 0 stops the sensing channel, so a test can set ap/meas/* itself and check the
  loops as a pure function of measured numbers.

  Also here, though not a loop: aero/alphadot-air-rad_sec, the backward difference of
  JSBSim's air-relative alpha over the frame (its own aero/alphadot-rad_sec is built from the
  ground-relative acceleration and misses the wind's rate); 0 while JSBSim initialises (dt 0).
-->
<system name="albatross-inner-loops">

  <!-- ===== inputs ===== -->
  <property value="0"> ap/bank-cmd-rad </property>
  <property value="1"> ap/engaged </property>
  <property value="1"> ap/measure </property>

  <!-- ===== configuration (sitl.autopilot.loops.InnerLoopConfig) ===== -->
  <property value="1.5"> ap/config/CL_target </property>
  <property value="12.0"> ap/config/reference_airspeed </property>
  <property value="0.2"> ap/config/schedule_min </property>
  <property value="4.0"> ap/config/schedule_max </property>
  <property value="0.3490658503988659"> ap/config/aileron_limit </property>
  <property value="0.3490658503988659"> ap/config/elevator_limit </property>
  <property value="0.6108652381980153"> ap/config/rudder_limit </property>
  <!-- CL schedule (sitl.plants.cl_schedule.CLSchedule): off unless enabled = 1 -->
  <property value="0"> ap/config/CL_schedule_enabled </property>
  <property value="0"> ap/config/CL_schedule_slope </property>
  <property value="0"> ap/config/CL_schedule_above_mps </property>
  <property value="1.5"> ap/config/CL_schedule_CL_min </property>
  <!-- bank loop (BankLoopGains) -->
  <property value="9.0"> ap/config/bank_to_rate </property>
  <property value="3.0"> ap/config/bank_integral </property>
  <property value="1.0"> ap/config/command_rate_feedforward </property>
  <property value="0.03"> ap/config/command_rate_filter_s </property>
  <property value="2.5"> ap/config/max_roll_rate </property>
  <property value="0.8"> ap/config/rate_to_aileron </property>
  <property value="2.0"> ap/config/rate_integral </property>
  <property value="1.5"> ap/config/sideslip_to_rudder </property>
  <property value="0.4"> ap/config/yaw_rate_to_rudder </property>
  <property value="0.3"> ap/config/roll_rate_to_rudder </property>
  <property value="0.64"> ap/config/aileron_to_rudder </property>
  <property value="1.3962634015954636"> ap/config/max_bank </property>
  <!-- CL hold (CLHoldGains) -->
  <property value="5.5"> ap/config/CL_alpha </property>
  <property value="-0.0818"> ap/config/alpha_zero_lift </property>
  <property value="0.6"> ap/config/CL_integral </property>
  <property value="0.08"> ap/config/CL_correction_limit </property>
  <property value="0.235"> ap/config/alpha_max </property>
  <property value="-0.15"> ap/config/alpha_min </property>
  <property value="3.5"> ap/config/alpha_to_elevator </property>
  <property value="3.0"> ap/config/alpha_integral </property>
  <property value="0.25"> ap/config/pitch_rate_to_elevator </property>
  <property value="0.0"> ap/config/elevator_trim </property>

  <!-- ===== what the loops sense (frame k) ===== -->
  <property value="0"> ap/meas/roll-rad </property>
  <property value="0"> ap/meas/pitch-rad </property>
  <property value="0"> ap/meas/p-rad_sec </property>
  <property value="0"> ap/meas/q-rad_sec </property>
  <property value="0"> ap/meas/r-rad_sec </property>
  <property value="0"> ap/meas/alpha-rad </property>
  <property value="0"> ap/meas/beta-rad </property>
  <property value="0"> ap/meas/airspeed-mps </property>
  <property value="0"> ap/meas/CL </property>
  <property value="0"> ap/meas/load-factor </property>
  <!-- the one state with a start value other than 0: the SITL sets the trim -->
  <property value="0"> ap/state/elevator-integral </property>

  <!-- ===== outputs ===== -->
  <property value="0"> fcs/aileron-cmd-rad </property>
  <property value="0"> fcs/elevator-cmd-rad </property>
  <property value="0"> fcs/rudder-cmd-rad </property>
  <property value="0"> aero/alphadot-air-rad_sec </property>

  <!-- Components whose function reads their own name are states: the value read is the
       previous frame's (the component has not run yet), the value written the new one. -->

  <channel name="sensing" execute="ap/measure">
    <fcs_function name="ap/sense-roll">
      <function> <property> ap/prev/roll-rad </property> </function> <output> ap/meas/roll-rad </output>
    </fcs_function>
    <fcs_function name="ap/sense-pitch">
      <function> <property> ap/prev/pitch-rad </property> </function> <output> ap/meas/pitch-rad </output>
    </fcs_function>
    <fcs_function name="ap/sense-p">
      <function> <property> ap/prev/p-rad_sec </property> </function> <output> ap/meas/p-rad_sec </output>
    </fcs_function>
    <fcs_function name="ap/sense-q">
      <function> <property> ap/prev/q-rad_sec </property> </function> <output> ap/meas/q-rad_sec </output>
    </fcs_function>
    <fcs_function name="ap/sense-r">
      <function> <property> ap/prev/r-rad_sec </property> </function> <output> ap/meas/r-rad_sec </output>
    </fcs_function>
    <fcs_function name="ap/sense-alpha">
      <function> <property> aero/alpha-rad </property> </function> <output> ap/meas/alpha-rad </output>
    </fcs_function>
    <fcs_function name="ap/sense-beta">
      <function> <property> aero/beta-rad </property> </function> <output> ap/meas/beta-rad </output>
    </fcs_function>
    <fcs_function name="ap/sense-airspeed">
      <function> <product> <property> velocities/vt-fps </property> <value> 0.3048 </value> </product> </function>
      <output> ap/meas/airspeed-mps </output>
    </fcs_function>
    <fcs_function name="ap/sense-CL">
      <function> <property> aero/function/CL </property> </function> <output> ap/meas/CL </output>
    </fcs_function>
    <!-- n = L / (m g): qbar S CL (lbf; x 4.4482216153 N) over the mass (slug; x 14.593902937 kg)
         times the paper's g, 9.8 -->
    <fcs_function name="ap/sense-load-factor">
      <function>
        <quotient>
          <product> <property> aero/function/CL </property> <property> aero/qbar-psf </property>
                    <property> metrics/Sw-sqft </property> <value> 4.4482216153 </value> </product>
          <product> <property> inertia/mass-slugs </property> <value> 14.593902937 </value> <value> 9.8 </value> </product>
        </quotient>
      </function>
      <output> ap/meas/load-factor </output>
    </fcs_function>
  </channel>

  <channel name="inner-loops" execute="ap/engaged">
    <!-- gain schedule s = clip((V_ref / max(V, 0.1))^2): surface moments grow with V^2 -->
    <fcs_function name="ap/gain-schedule">
      <function>
        <pow> <quotient> <property> ap/config/reference_airspeed </property>
                         <max> <property> ap/meas/airspeed-mps </property> <value> 0.1 </value> </max> </quotient>
              <value> 2 </value> </pow>
      </function>
      <clipto> <min> ap/config/schedule_min </min> <max> ap/config/schedule_max </max> </clipto>
    </fcs_function>
    <fcs_function name="ap/airspeed-floor-mps">  <!-- max(V, 1): the divisor of the kinematic terms -->
      <function> <max> <property> ap/meas/airspeed-mps </property> <value> 1.0 </value> </max> </function>
    </fcs_function>

    <!-- ===== bank: bank error -> roll-rate command -> aileron ===== -->
    <fcs_function name="ap/bank-cmd-clipped">
      <function> <property> ap/bank-cmd-rad </property> </function>
      <clipto> <min> -ap/config/max_bank </min> <max> ap/config/max_bank </max> </clipto>
    </fcs_function>
    <fcs_function name="ap/bank-cmd-raw-rate">  <!-- 0 on the first frame: no previous command yet -->
      <function>
        <ifthen> <gt> <property> ap/state/frames </property> <value> 0 </value> </gt>
          <quotient> <difference> <property> ap/bank-cmd-clipped </property> <property> ap/state/bank-cmd-previous </property> </difference>
                     <property> simulation/dt </property> </quotient>
          <value> 0 </value>
        </ifthen>
      </function>
    </fcs_function>
    <fcs_function name="ap/state/bank-cmd-previous">
      <function> <property> ap/bank-cmd-clipped </property> </function>
    </fcs_function>
    <fcs_function name="ap/state/command-rate">  <!-- first-order low-pass of the raw rate -->
      <function>
        <sum> <property> ap/state/command-rate </property>
          <product>
            <quotient> <property> simulation/dt </property>
                       <sum> <property> ap/config/command_rate_filter_s </property> <property> simulation/dt </property> </sum> </quotient>
            <difference> <property> ap/bank-cmd-raw-rate </property> <property> ap/state/command-rate </property> </difference>
          </product>
        </sum>
      </function>
    </fcs_function>
    <fcs_function name="ap/bank-error-rad">
      <function> <difference> <property> ap/bank-cmd-clipped </property> <property> ap/meas/roll-rad </property> </difference> </function>
    </fcs_function>
    <fcs_function name="ap/roll-rate-cmd-rad_sec">
      <function>
        <sum>
          <product> <property> ap/config/bank_to_rate </property> <property> ap/bank-error-rad </property> </product>
          <property> ap/state/bank-integral </property>
          <product> <property> ap/config/command_rate_feedforward </property> <property> ap/state/command-rate </property> </product>
        </sum>
      </function>
      <clipto> <min> -ap/config/max_roll_rate </min> <max> ap/config/max_roll_rate </max> </clipto>
    </fcs_function>
    <fcs_function name="ap/roll-rate-error-rad_sec">
      <function> <difference> <property> ap/roll-rate-cmd-rad_sec </property> <property> ap/meas/p-rad_sec </property> </difference> </function>
    </fcs_function>
    <fcs_function name="ap/aileron-unclipped-rad">
      <function>
        <sum> <property> ap/state/rate-integral </property>
              <product> <property> ap/gain-schedule </property> <property> ap/config/rate_to_aileron </property>
                        <property> ap/roll-rate-error-rad_sec </property> </product> </sum>
      </function>
    </fcs_function>
    <fcs_function name="ap/aileron-rad">
      <function> <property> ap/aileron-unclipped-rad </property> </function>
      <clipto> <min> -ap/config/aileron_limit </min> <max> ap/config/aileron_limit </max> </clipto>
      <output> fcs/aileron-cmd-rad </output>
    </fcs_function>
    <!-- the integrators run while the aileron is off its stops (no windup) -->
    <fcs_function name="ap/state/bank-integral">
      <function>
        <ifthen> <eq> <property> ap/aileron-rad </property> <property> ap/aileron-unclipped-rad </property> </eq>
          <sum> <property> ap/state/bank-integral </property>
                <product> <property> ap/config/bank_integral </property> <property> ap/bank-error-rad </property>
                          <property> simulation/dt </property> </product> </sum>
          <property> ap/state/bank-integral </property>
        </ifthen>
      </function>
      <clipto> <min> -1 </min> <max> 1 </max> </clipto>
    </fcs_function>
    <fcs_function name="ap/state/rate-integral">
      <function>
        <ifthen> <eq> <property> ap/aileron-rad </property> <property> ap/aileron-unclipped-rad </property> </eq>
          <sum> <property> ap/state/rate-integral </property>
                <product> <property> ap/gain-schedule </property> <property> ap/config/rate_integral </property>
                          <property> ap/roll-rate-error-rad_sec </property> <property> simulation/dt </property> </product> </sum>
          <property> ap/state/rate-integral </property>
        </ifthen>
      </function>
      <clipto> <min> -ap/config/aileron_limit </min> <max> ap/config/aileron_limit </max> </clipto>
    </fcs_function>

    <!-- ===== rudder: sideslip and yaw damping, feed-forward against the adverse yaw of
         Cn_p (~ V p against the rudder's ~ V^2: sqrt of the schedule) and of Cn_da (no
         schedule); CL clipped to 0..2 ===== -->
    <fcs_function name="ap/CL-for-rudder">
      <function> <property> ap/meas/CL </property> </function>
      <clipto> <min> 0 </min> <max> 2 </max> </clipto>
    </fcs_function>
    <fcs_function name="ap/rudder-rad">
      <function>
        <difference>
          <product> <property> ap/gain-schedule </property>
            <sum>
              <product> <value> -1 </value> <property> ap/config/sideslip_to_rudder </property> <property> ap/meas/beta-rad </property> </product>
              <product> <property> ap/config/yaw_rate_to_rudder </property>
                <difference> <property> ap/meas/r-rad_sec </property>
                  <quotient>  <!-- the coordinated yaw rate g sin(phi) cos(theta) / V -->
                    <product> <value> 9.8 </value> <sin> <property> ap/meas/roll-rad </property> </sin>
                              <cos> <property> ap/meas/pitch-rad </property> </cos> </product>
                    <property> ap/airspeed-floor-mps </property> </quotient>
                </difference> </product>
            </sum>
          </product>
          <product> <sqrt> <property> ap/gain-schedule </property> </sqrt> <property> ap/config/roll_rate_to_rudder </property>
                    <property> ap/CL-for-rudder </property> <property> ap/meas/p-rad_sec </property> </product>
          <product> <property> ap/config/aileron_to_rudder </property> <property> ap/CL-for-rudder </property>
                    <property> ap/aileron-rad </property> </product>
        </difference>
      </function>
      <clipto> <min> -ap/config/rudder_limit </min> <max> ap/config/rudder_limit </max> </clipto>
      <output> fcs/rudder-cmd-rad </output>
    </fcs_function>

    <!-- ===== CL hold: CL target (schedule) -> alpha target (lift curve + CL integral) -> elevator ===== -->
    <fcs_function name="ap/CL-target">  <!-- held, or unloaded above above_mps: clip(CL - slope (V - above), min(CL_min, CL), CL) -->
      <function>
        <ifthen> <property> ap/config/CL_schedule_enabled </property>
          <min> <max>
            <difference> <property> ap/config/CL_target </property>
              <product> <property> ap/config/CL_schedule_slope </property>
                        <difference> <property> ap/meas/airspeed-mps </property> <property> ap/config/CL_schedule_above_mps </property> </difference>
              </product> </difference>
            <min> <property> ap/config/CL_schedule_CL_min </property> <property> ap/config/CL_target </property> </min> </max>
            <property> ap/config/CL_target </property> </min>
          <property> ap/config/CL_target </property>
        </ifthen>
      </function>
    </fcs_function>
    <fcs_function name="ap/state/CL-correction">  <!-- the integral of the measured CL error, in rad of alpha -->
      <function>
        <sum> <property> ap/state/CL-correction </property>
              <product> <property> ap/config/CL_integral </property>
                        <difference> <property> ap/CL-target </property> <property> ap/meas/CL </property> </difference>
                        <property> simulation/dt </property> </product> </sum>
      </function>
      <clipto> <min> -ap/config/CL_correction_limit </min> <max> ap/config/CL_correction_limit </max> </clipto>
    </fcs_function>
    <fcs_function name="ap/alpha-cmd-rad">
      <function>
        <sum> <property> ap/config/alpha_zero_lift </property>
              <quotient> <property> ap/CL-target </property> <property> ap/config/CL_alpha </property> </quotient>
              <property> ap/state/CL-correction </property> </sum>
      </function>
      <clipto> <min> ap/config/alpha_min </min> <max> ap/config/alpha_max </max> </clipto>
    </fcs_function>
    <fcs_function name="ap/alpha-error-rad">
      <function> <difference> <property> ap/meas/alpha-rad </property> <property> ap/alpha-cmd-rad </property> </difference> </function>
    </fcs_function>
    <fcs_function name="ap/elevator-unclipped-rad">
      <function>
        <sum> <property> ap/state/elevator-integral </property>
          <product> <property> ap/gain-schedule </property>
            <sum>
              <product> <property> ap/config/alpha_to_elevator </property> <property> ap/alpha-error-rad </property> </product>
              <product> <property> ap/config/pitch_rate_to_elevator </property>
                <difference> <property> ap/meas/q-rad_sec </property>
                  <quotient>  <!-- the pitch rate that keeps alpha constant: g (n - cos(theta) cos(phi)) / V -->
                    <product> <value> 9.8 </value>
                      <difference> <property> ap/meas/load-factor </property>
                                   <product> <cos> <property> ap/meas/pitch-rad </property> </cos>
                                             <cos> <property> ap/meas/roll-rad </property> </cos> </product> </difference> </product>
                    <property> ap/airspeed-floor-mps </property> </quotient>
                </difference> </product>
            </sum>
          </product>
        </sum>
      </function>
    </fcs_function>
    <fcs_function name="ap/elevator-rad">
      <function> <property> ap/elevator-unclipped-rad </property> </function>
      <clipto> <min> -ap/config/elevator_limit </min> <max> ap/config/elevator_limit </max> </clipto>
      <output> fcs/elevator-cmd-rad </output>
    </fcs_function>
    <fcs_function name="ap/elevator-integral-update">
      <function>
        <ifthen> <eq> <property> ap/elevator-rad </property> <property> ap/elevator-unclipped-rad </property> </eq>
          <sum> <property> ap/state/elevator-integral </property>
                <product> <property> ap/gain-schedule </property> <property> ap/config/alpha_integral </property>
                          <property> ap/alpha-error-rad </property> <property> simulation/dt </property> </product> </sum>
          <property> ap/state/elevator-integral </property>
        </ifthen>
      </function>
      <clipto> <min> -ap/config/elevator_limit </min> <max> ap/config/elevator_limit </max> </clipto>
      <output> ap/state/elevator-integral </output>
    </fcs_function>
  </channel>

  <!-- Always on: alpha-dot for the aerodynamics (0 at dt 0, JSBSim's own on the first
       frame), the frame count, then this frame's attitude, rates and alpha kept for the next
       frame (the one-frame copy the sensing reads). -->
  <channel name="air-data">
    <fcs_function name="ap/alphadot-air">
      <function>
        <ifthen> <gt> <property> simulation/dt </property> <value> 0 </value> </gt>
          <ifthen> <gt> <property> ap/state/frames </property> <value> 0 </value> </gt>
            <quotient> <difference> <property> aero/alpha-rad </property> <property> ap/prev/alpha-rad </property> </difference>
                       <property> simulation/dt </property> </quotient>
            <property> aero/alphadot-rad_sec </property>
          </ifthen>
          <value> 0 </value>
        </ifthen>
      </function>
      <output> aero/alphadot-air-rad_sec </output>
    </fcs_function>
    <fcs_function name="ap/state/frames">  <!-- frames flown (dt > 0) -->
      <function> <sum> <property> ap/state/frames </property> <gt> <property> simulation/dt </property> <value> 0 </value> </gt> </sum> </function>
    </fcs_function>
    <fcs_function name="ap/prev/alpha-rad"> <function> <property> aero/alpha-rad </property> </function> </fcs_function>
    <fcs_function name="ap/prev/roll-rad"> <function> <property> attitude/phi-rad </property> </function> </fcs_function>
    <fcs_function name="ap/prev/pitch-rad"> <function> <property> attitude/theta-rad </property> </function> </fcs_function>
    <fcs_function name="ap/prev/p-rad_sec"> <function> <property> velocities/p-rad_sec </property> </function> </fcs_function>
    <fcs_function name="ap/prev/q-rad_sec"> <function> <property> velocities/q-rad_sec </property> </function> </fcs_function>
    <fcs_function name="ap/prev/r-rad_sec"> <function> <property> velocities/r-rad_sec </property> </function> </fcs_function>
  </channel>

</system>
