<?xml version="1.0"?>
<!--
  ds3m: a 3 m span, 5 kg radio-controlled dynamic-soaring glider, the second airframe of the
  dynamic-soaring SITL (issue 23). Not a particular kit: the class of composite 3 m slope/DS
  sailplanes (the baseline of Sukumar and Selig 2010, "Dynamic soaring of sailplanes over open
  fields", AIAA 2010-4953, is a 3 m, aspect-ratio-20 sailplane; this one is lighter, 5 kg as
  issue 23 asks, at the wing loading of ballasted 3 m moulded gliders, about 10 kg/m^2).
  Every number is a textbook estimate for the geometry stated here (derived in docs/jsbsim.md,
  "The second airframe"); the comments give each formula.

    wing      span b = 3.0 m, root chord 0.2222 m, tip chord 0.1111 m (taper 0.5)
              -> S = 0.50 m^2, AR = 18.0, MAC = 0.1728 m, dihedral 3 deg;
              a thin low-camber RC section (8-9 %, zero-lift alpha -2.6 deg, CLmax 1.25 at
              Re 2-4e5).
    polar     CD = 0.018 + 0.0208 CL^2 (on the ACTUAL CL, like the albatross's):
              CD0 by component build-up at 15-25 m/s (Raymer's flat-plate method):
                wing profile drag 0.0100 (section cd at Re 2.5e5, CL 0.3-1.0),
                fuselage  Cf 0.0040 (turbulent, Re 1.9e6) x FF 1.1 x Swet 0.25 m^2 / S = 0.0022,
                tails     cd 0.009 x (0.055 + 0.055) m^2 / S x 1.1 = 0.0022,
                interference and the rest + 10 % -> 0.0158; 0.018 covers the rise of the
                section's profile drag with CL over the CL the glider flies (the parabolic
                fit of a laminar section's polar).
              K = 1 / (pi AR e) with e = 0.85 (a fitted sailplane polar, profile drag's
              CL^2 part included): 1 / (pi 18 0.85) = 0.0208.
              (L/D)max = 1 / (2 sqrt(CD0 K)) = 25.9 at CL 0.93.
    h. tail   0.055 m^2, AR 5, arm 0.85 m behind the CG (V_H = 0.54), elevator 35 % chord
              (tau_e = 0.55), +-20 deg.
    v. tail   0.055 m^2, arm 0.88 m (V_V = 0.032), rudder 45 % chord (tau_r = 0.6), +-35 deg.
    ailerons  40-95 % semispan, 25 % chord (tau_a = 0.5), +-20 deg.
    mass      5.0 kg: fuselage with ballast and avionics 2.6 kg (slender cylinder 1.3 m long,
              0.035 m radius, its centre 0.1 m ahead of the CG), two wings of 1.0 kg each
              (mass along the span in proportion to the chord, 0 to 1.5 m), tail group
              0.4 kg at 0.85 m.

  Sign conventions and commands: as the albatross's (aileron > 0 rolls right, elevator > 0
  trailing edge down, rudder > 0 trailing edge left; rad on fcs/{aileron,elevator,rudder}-cmd-rad).
  Not modelled on purpose (the point mass has none of them): ground effect, sideslip drag,
  compressibility, engine.
-->
<fdm_config name="ds3m" version="2.0" release="ALPHA">

  <fileheader>
    <author>es-soaring project</author>
    <filecreationdate>2027-01-20</filecreationdate>
    <version>1.0</version>
    <description>Engine-less 3 m, 5 kg radio-controlled dynamic-soaring glider.</description>
  </fileheader>

  <metrics>
    <wingarea unit="M2"> 0.50 </wingarea>           <!-- b (c_root + c_tip) / 2 = 3.0 x 0.16667 -->
    <wingspan unit="M"> 3.0 </wingspan>
    <chord unit="M"> 0.1728 </chord>                <!-- MAC = (2/3) c_root (1 + l + l^2) / (1 + l) -->
    <htailarea unit="M2"> 0.055 </htailarea>
    <htailarm unit="M"> 0.85 </htailarm>
    <vtailarea unit="M2"> 0.055 </vtailarea>
    <vtailarm unit="M"> 0.88 </vtailarm>
    <!-- Aerodynamic reference point at the CG: all moment coefficients below are about the CG. -->
    <location name="AERORP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="EYEPOINT" unit="M"> <x> -0.3 </x> <y> 0 </y> <z> 0.03 </z> </location>
    <location name="VRP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>

  <mass_balance>
    <!-- Ixx: each wing's mass along the span in proportion to the chord c(y) = c_r (1 - y / 3),
         0..1.5 m: radius of gyration^2 = int y^2 c dy / int c dy = 0.7031 / 1.125 = 0.625 m^2,
         two wings 2 x 1.0 x 0.625 = 1.250; body 2.6 x 0.035^2 / 2 = 0.0016; fin 0.4 x 0.15^2 / 3
         = 0.003. -->
    <ixx unit="KG*M2"> 1.26 </ixx>
    <!-- Iyy: body 2.6 (1.3^2 / 12 + 0.1^2) = 0.392; tail 0.4 x 0.85^2 = 0.289; wings chordwise
         2.0 x 0.17^2 / 12 = 0.005. -->
    <iyy unit="KG*M2"> 0.69 </iyy>
    <!-- Izz: wings 1.250 + body 0.392 + tail 0.289 + 0.003 (nearly Ixx + Iyy). -->
    <izz unit="KG*M2"> 1.93 </izz>
    <ixz unit="KG*M2"> 0 </ixz>
    <emptywt unit="KG"> 5.0 </emptywt>
    <location name="CG" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </mass_balance>

  <!-- One stiff skid at the CG, as the albatross's: the SITL ends the run at the sea. -->
  <ground_reactions>
    <contact type="BOGEY" name="BELLY">
      <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.5 </rolling_friction>
      <spring_coeff unit="N/M"> 1200 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 120 </damping_coeff>
      <max_steer unit="DEG"> 0 </max_steer>
      <brake_group> NONE </brake_group>
      <retractable> 0 </retractable>
    </contact>
  </ground_reactions>

  <propulsion/>

  <!-- The vehicle's inner loops: the same systems file as the albatross's (generic: every gain
       and limit is an ap/config/* property the SITL writes from sitl.aircraft's table for this
       aircraft, e.g. its lift curve for the CL hold and its aileron-rudder interconnect). -->
  <system file="albatross-inner-loops"/>

  <!-- Servo model: 20 ms first-order lag, 400 deg/s; throws clipped. -->
  <flight_control name="ds3m-fcs">
    <channel name="Pitch">
      <actuator name="fcs/elevator-actuator">
        <input> fcs/elevator-cmd-rad </input>
        <lag> 50 </lag>
        <rate_limit> 7.0 </rate_limit>
        <clipto> <min> -0.35 </min> <max> 0.35 </max> </clipto>   <!-- +-20 deg -->
        <output> fcs/elevator-pos-rad </output>
      </actuator>
    </channel>

    <channel name="Roll">
      <actuator name="fcs/aileron-actuator">
        <input> fcs/aileron-cmd-rad </input>
        <lag> 50 </lag>
        <rate_limit> 7.0 </rate_limit>
        <clipto> <min> -0.349 </min> <max> 0.349 </max> </clipto> <!-- +-20 deg -->
        <output> fcs/aileron-pos-rad </output>
      </actuator>
    </channel>

    <channel name="Yaw">
      <actuator name="fcs/rudder-actuator">
        <input> fcs/rudder-cmd-rad </input>
        <lag> 50 </lag>
        <rate_limit> 7.0 </rate_limit>
        <clipto> <min> -0.61 </min> <max> 0.61 </max> </clipto>   <!-- +-35 deg -->
        <output> fcs/rudder-pos-rad </output>
      </actuator>
    </channel>
  </flight_control>

  <aerodynamics>

    <!-- Wing-body lift curve. Linear part: CL0 = 0.25 (zero-lift alpha -2.6 deg = -0.0454 rad,
         a thin low-camber section) and CL_alpha = 5.5 /rad (Helmbold/DATCOM for AR 18:
         2 pi AR / (2 + sqrt(AR^2 + 4)) x 0.95 (section slope) = 5.37 for the wing; +0.13 for
         fuselage and tail lift). The held CL 0.95 sits at alpha = 7.3 deg; the curve rounds
         off from CL 1.08 to CLmax = 1.25 at 12 deg (a thin section at Re 2-4e5) and then stalls
         (post-stall from a typical flat-plate decay, to 0 at +-90 deg). -->
    <function name="aero/function/CL-wing-body">
      <table>
        <independentVar lookup="row"> aero/alpha-rad </independentVar>
        <tableData>
          -3.1416   0.00
          -1.5708   0.00
          -0.6000  -0.75
          -0.4000  -0.80
          -0.3000  -0.85
          -0.2400  -0.90
          -0.2000  -0.85
           0.0000   0.25
           0.1500   1.075
           0.1700   1.16
           0.1900   1.22
           0.2100   1.25
           0.2300   1.22
           0.2700   1.05
           0.3200   0.95
           0.4000   0.90
           0.5000   0.95
           0.7000   0.95
           1.0000   0.70
           1.5708   0.00
           3.1416   0.00
        </tableData>
      </table>
    </function>

    <!-- Total lift coefficient: wing-body + elevator + pitch-rate + alpha-dot terms.
         CL_de = eta_t (S_h/S) a_t tau_e = 0.9 x 0.11 x 4.12 x 0.55 = 0.224 /rad
           (a_t = 4.12 /rad: Helmbold for the tail's AR 5);
         CL_q  = 2 eta_t V_H a_t = 2 x 0.9 x 0.54 x 4.12 = 4.00 (per q c / 2V);
         CL_adot = CL_q d(eps)/d(alpha) = 4.00 x 0.19 = 0.76 (per alphadot c / 2V), with
           d(eps)/d(alpha) = 2 CL_alpha,w / (pi AR) = 2 x 5.37 / (pi 18) = 0.19. -->
    <function name="aero/function/CL">
      <sum>
        <property> aero/function/CL-wing-body </property>
        <product> <value> 0.224 </value> <property> fcs/elevator-pos-rad </property> </product>
        <product> <value> 4.00 </value> <property> aero/ci2vel </property>
                  <property> velocities/q-aero-rad_sec </property> </product>
        <product> <value> 0.76 </value> <property> aero/ci2vel </property>
                  <property> aero/alphadot-air-rad_sec </property> </product>
      </sum>
    </function>

    <axis name="LIFT">
      <function name="aero/force/lift">
        <description> L = qbar S CL </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/function/CL </property>
        </product>
      </function>
    </axis>

    <axis name="DRAG">
      <!-- The stated polar, exactly: CD = 0.018 + 0.0208 CL^2 (sitl.aircraft reads CD0 and K
           from this function: the one place they are written). -->
      <function name="aero/force/drag">
        <description> D = qbar S (0.018 + 0.0208 CL^2) </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <sum>
            <value> 0.018 </value>
            <product>
              <value> 0.0208 </value>
              <property> aero/function/CL </property>
              <property> aero/function/CL </property>
            </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="SIDE">
      <!-- CY_beta: fin -eta_v a_v S_v/S = -0.9 x 3.0 x 0.11 = -0.297 (a_v = 3.0 /rad, the fin's
           effective aspect ratio ~1.5 with end-plating), fuselage -0.04 -> -0.337 /rad.
           CY_dr = eta_v a_v (S_v/S) tau_r = 0.9 x 3.0 x 0.11 x 0.6 = 0.178 /rad. -->
      <function name="aero/force/side">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <sum>
            <product> <value> -0.337 </value> <property> aero/beta-rad </property> </product>
            <product> <value> 0.178 </value> <property> fcs/rudder-pos-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="ROLL">
      <!-- Cl_beta: 3 deg dihedral, -(CL_alpha Gamma / 6)(1 + 2 lambda)/(1 + lambda)
             = -(5.5 x 0.0524 / 6)(2 / 1.5) = -0.064 /rad (Nelson/Etkin strip estimate).
           Cl_p: strip theory -(CL_alpha / 12)(1 + 3 lambda)/(1 + lambda) = -0.764.
           Cl_r: wing strip theory CL / 4.
           Cl_da: strip theory 2 CL_alpha tau_a / (S b) x integral(c y dy) over 0.6..1.425 m
             = 2 x 5.5 x 0.5 / 1.5 x 0.1195 = 0.438 /rad; with +-20 deg the steady pb/2V limit
             is 0.438 x 0.349 / 0.764 = 0.20 (before dihedral and adverse-yaw losses). -->
      <function name="aero/moment/roll">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <sum>
            <product> <value> -0.064 </value> <property> aero/beta-rad </property> </product>
            <product> <value> -0.764 </value> <property> aero/bi2vel </property>
                      <property> velocities/p-aero-rad_sec </property> </product>
            <product> <value> 0.25 </value> <property> aero/function/CL </property>
                      <property> aero/bi2vel </property>
                      <property> velocities/r-aero-rad_sec </property> </product>
            <product> <value> 0.438 </value> <property> fcs/aileron-pos-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="PITCH">
      <!-- About the CG. Neutral point eta_t V_H (a_t / a)(1 - deps/dalpha) = 0.9 x 0.54
           x (4.12 / 5.5) x 0.81 = 0.295 MAC aft of the wing-body AC; CG 0.10 MAC ahead of it
           (RC DS gliders fly small margins): Cm_alpha = -5.5 x 0.10 = -0.55.
           Cm0 = 0.070 trims CL 0.95 (alpha 7.3 deg = 0.1273 rad) with the elevator neutral:
           0.55 x 0.1273.
           Cm_q = -2 eta_t V_H a_t (l_h / c) = -4.00 x 0.85 / 0.1728 = -19.7;
           Cm_adot = Cm_q deps/dalpha = -3.7.
           Cm_de = -eta_t V_H a_t tau_e = -0.9 x 0.54 x 4.12 x 0.55 = -1.10 /rad. -->
      <function name="aero/moment/pitch">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <sum>
            <value> 0.070 </value>
            <product> <value> -0.55 </value> <property> aero/alpha-rad </property> </product>
            <product> <value> -19.7 </value> <property> aero/ci2vel </property>
                      <property> velocities/q-aero-rad_sec </property> </product>
            <product> <value> -3.7 </value> <property> aero/ci2vel </property>
                      <property> aero/alphadot-air-rad_sec </property> </product>
            <product> <value> -1.10 </value> <property> fcs/elevator-pos-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="YAW">
      <!-- Cn_beta: fin eta_v a_v V_V = 0.9 x 3.0 x 0.032 = 0.087, fuselage -0.010 -> 0.077 /rad.
           Cn_p: wing strip theory -CL / 8.
           Cn_r: fin -2 eta_v V_V a_v (l_v / b) = -2 x 0.9 x 0.032 x 3.0 x 0.293 = -0.051, wing
             profile and induced drag about -0.012 at CL 0.95 -> -0.063.
           Cn_da: adverse aileron yaw K CL Cl_da with K = -0.1: -0.0438 CL /rad.
           Cn_dr = -CY_dr (l_v / b) = -0.178 x 0.293 = -0.052 /rad. -->
      <function name="aero/moment/yaw">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <sum>
            <product> <value> 0.077 </value> <property> aero/beta-rad </property> </product>
            <product> <value> -0.125 </value> <property> aero/function/CL </property>
                      <property> aero/bi2vel </property>
                      <property> velocities/p-aero-rad_sec </property> </product>
            <product> <value> -0.063 </value> <property> aero/bi2vel </property>
                      <property> velocities/r-aero-rad_sec </property> </product>
            <product> <value> -0.0438 </value> <property> aero/function/CL </property>
                      <property> fcs/aileron-pos-rad </property> </product>
            <product> <value> -0.052 </value> <property> fcs/rudder-pos-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

  </aerodynamics>
</fdm_config>
