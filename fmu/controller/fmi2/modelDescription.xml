<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SleighController"
  guid="{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"
  description="Feedforward A sin(Omega t + phase) plus heading control on the period-mean heading (Fedonyuk and Tallapragada, Section 6, (25)-(26)) for the ChaplyginSleigh FMU"
  generationTool="hand-written C"
  version="1.0.0"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation modelIdentifier="SleighController" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="2" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false">
    <SourceFiles>
      <File name="controller_core.c"/>
      <File name="controller_instance.c"/>
      <File name="sleigh_host.c"/>
      <File name="controller_fmi2.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/(rad.s)"><BaseUnit kg="1" m="2" s="-3" rad="-1"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="N.s"><BaseUnit kg="1" m="1" s="-1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Time"><Real quantity="Time" unit="s"/></SimpleType>
    <SimpleType name="Torque"><Real quantity="Torque" unit="N.m"/></SimpleType>
    <SimpleType name="Angle"><Real quantity="Angle" unit="rad"/></SimpleType>
    <SimpleType name="AngularVelocity"><Real quantity="AngularVelocity" unit="rad/s"/></SimpleType>
    <SimpleType name="IntegralGain"><Real unit="N.m/(rad.s)"/></SimpleType>
    <SimpleType name="ProportionalGain"><Real unit="N.m/rad"/></SimpleType>
    <SimpleType name="DerivativeGain"><Real unit="N.m.s/rad"/></SimpleType>
    <SimpleType name="Length"><Real quantity="Length" unit="m"/></SimpleType>
    <SimpleType name="Velocity"><Real quantity="Velocity" unit="m/s"/></SimpleType>
    <SimpleType name="SpeedGain"><Real unit="N.s"/></SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors (always logged)"/>
    <Category name="logStatusDiscard" description="A step or output refused as non-finite (always logged)"/>
    <Category name="logCalls" description="Every fmi2DoStep (the sample it commits); off unless named in fmi2SetDebugLogging, even with loggingOn"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="300" stepSize="0.05"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="theta" valueReference="0" causality="input" variability="continuous" description="Sleigh heading (the plant's theta)"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="omega" valueReference="1" causality="input" variability="continuous" description="Yaw rate dtheta/dt (the plant's omega)"><Real declaredType="AngularVelocity" start="0"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="tau" valueReference="2" causality="output" variability="continuous" initial="calculated" description="Total torque A sin(Omega t + phase) + T_I for the plant's tau (26); output derivatives of order 1 and 2"><Real declaredType="Torque"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="theta_mean" valueReference="3" causality="output" variability="continuous" initial="calculated" description="Period-mean heading (1/T) int_{t-T}^{t} theta ds, T = 2 pi / forcing_frequency"><Real declaredType="Angle"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="heading_torque" valueReference="4" causality="output" variability="continuous" initial="calculated" description="Heading-law torque T_I (clipped to +-torque_limit)"><Real declaredType="Torque"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="theta_reference" valueReference="5" causality="output" variability="discrete" initial="calculated" description="Heading reference theta_r (heading_before before turn_time, heading_after from it)"><Real declaredType="Angle"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="feedforward_torque" valueReference="6" causality="output" variability="continuous" initial="calculated" description="Feedforward A sin(Omega t + phase)"><Real declaredType="Torque"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="forcing_amplitude" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="Feedforward amplitude A (harmonic balance or exact, computed by the harness)"><Real declaredType="Torque" start="0"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="forcing_frequency" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="Forcing frequency Omega, at least 1e-6 rad/s; the window is T = 2 pi / Omega"><Real declaredType="AngularVelocity" start="1" min="1e-06"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="forcing_phase" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="Feedforward phase"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="law" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="Heading law: 0 none, 1 integral (25)-(26), 2 saturated PD on the period means"><Integer start="1" min="0" max="2"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="ki" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="Integral gain K_I (law 1)"><Real declaredType="IntegralGain" start="0.003" min="0"/></ScalarVariable>
    <!-- index 13 --><ScalarVariable name="kp" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="Proportional gain on theta_mean - theta_r (law 2)"><Real declaredType="ProportionalGain" start="0.12" min="0"/></ScalarVariable>
    <!-- index 14 --><ScalarVariable name="kd" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="Gain on the period-mean yaw rate (theta(t) - theta(t-T))/T (law 2)"><Real declaredType="DerivativeGain" start="0.6" min="0"/></ScalarVariable>
    <!-- index 15 --><ScalarVariable name="torque_limit" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="|T_I| saturation, &gt; 0 (INF: none)"><Real declaredType="Torque" start="INF" min="5e-324"/></ScalarVariable>
    <!-- index 16 --><ScalarVariable name="turn_time" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="Time the reference switches to heading_after"><Real declaredType="Time" start="150"/></ScalarVariable>
    <!-- index 17 --><ScalarVariable name="heading_before" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="Reference before turn_time"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 18 --><ScalarVariable name="heading_after" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="Reference from turn_time on"><Real declaredType="Angle" start="1.5707963267948966"/></ScalarVariable>
    <!-- index 19 --><ScalarVariable name="communication_step" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="Step the output derivatives are built for (the grid of multiples of it with turn_time and turn_time + T inserted); 0: exact Taylor derivatives of the feedforward"><Real declaredType="Time" start="0.05" min="0"/></ScalarVariable>
    <!-- index 20 --><ScalarVariable name="torque_noise" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of a Gaussian torque drawn at each communication point and held over the step, added to tau"><Real declaredType="Torque" start="0" min="0"/></ScalarVariable>
    <!-- index 21 --><ScalarVariable name="seed" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="Seed of the torque noise (splitmix64 and Box-Muller, docs/scenarios.md)"><Integer start="0" min="0" max="2147483647"/></ScalarVariable>
    <!-- index 22 --><ScalarVariable name="noise_torque" valueReference="7" causality="output" variability="discrete" initial="calculated" description="Torque noise torque_noise z_k (z_k the k-th standard normal draw of seed, k the communication point), held over the step"><Real declaredType="Torque"/></ScalarVariable>
    <!-- index 23 --><ScalarVariable name="speed_gain" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="Speed loop: once per period |A| += speed_gain (target_vnet - v_net of the last period)"><Real declaredType="SpeedGain" start="0" min="0"/></ScalarVariable>
    <!-- index 24 --><ScalarVariable name="speed_start" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="The speed loop corrects A only from this time on"><Real declaredType="Time" start="0" min="0"/></ScalarVariable>
    <!-- index 25 --><ScalarVariable name="target_vnet" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="The net speed v_net the speed loop holds"><Real declaredType="Velocity" start="0.2" min="5e-324"/></ScalarVariable>
    <!-- index 26 --><ScalarVariable name="x" valueReference="8" causality="input" variability="continuous" description="Centre-of-mass x (the plant's x), for the speed loop"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 27 --><ScalarVariable name="y" valueReference="9" causality="input" variability="continuous" description="Centre-of-mass y (the plant's y), for the speed loop"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 28 --><ScalarVariable name="amplitude" valueReference="30" causality="output" variability="discrete" initial="calculated" description="Feedforward amplitude A in force (forcing_amplitude, corrected once per period by the speed loop)"><Real declaredType="Torque"/></ScalarVariable>
    <!-- index 29 --><ScalarVariable name="schedule_count" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="Steps of the reference schedule (0: the turn of turn_time, heading_before, heading_after)"><Integer start="0" min="0" max="16"/></ScalarVariable>
    <!-- index 30 --><ScalarVariable name="schedule_time[1]" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="0"/></ScalarVariable>
    <!-- index 31 --><ScalarVariable name="schedule_time[2]" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="1"/></ScalarVariable>
    <!-- index 32 --><ScalarVariable name="schedule_time[3]" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="2"/></ScalarVariable>
    <!-- index 33 --><ScalarVariable name="schedule_time[4]" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="3"/></ScalarVariable>
    <!-- index 34 --><ScalarVariable name="schedule_time[5]" valueReference="104" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="4"/></ScalarVariable>
    <!-- index 35 --><ScalarVariable name="schedule_time[6]" valueReference="105" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="5"/></ScalarVariable>
    <!-- index 36 --><ScalarVariable name="schedule_time[7]" valueReference="106" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="6"/></ScalarVariable>
    <!-- index 37 --><ScalarVariable name="schedule_time[8]" valueReference="107" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="7"/></ScalarVariable>
    <!-- index 38 --><ScalarVariable name="schedule_time[9]" valueReference="108" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="8"/></ScalarVariable>
    <!-- index 39 --><ScalarVariable name="schedule_time[10]" valueReference="109" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="9"/></ScalarVariable>
    <!-- index 40 --><ScalarVariable name="schedule_time[11]" valueReference="110" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="10"/></ScalarVariable>
    <!-- index 41 --><ScalarVariable name="schedule_time[12]" valueReference="111" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="11"/></ScalarVariable>
    <!-- index 42 --><ScalarVariable name="schedule_time[13]" valueReference="112" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="12"/></ScalarVariable>
    <!-- index 43 --><ScalarVariable name="schedule_time[14]" valueReference="113" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="13"/></ScalarVariable>
    <!-- index 44 --><ScalarVariable name="schedule_time[15]" valueReference="114" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="14"/></ScalarVariable>
    <!-- index 45 --><ScalarVariable name="schedule_time[16]" valueReference="115" causality="parameter" variability="fixed" initial="exact" description="Times t_i of the reference schedule's steps (strictly increasing)"><Real declaredType="Time" start="15"/></ScalarVariable>
    <!-- index 46 --><ScalarVariable name="schedule_heading[1]" valueReference="200" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 47 --><ScalarVariable name="schedule_heading[2]" valueReference="201" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 48 --><ScalarVariable name="schedule_heading[3]" valueReference="202" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 49 --><ScalarVariable name="schedule_heading[4]" valueReference="203" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 50 --><ScalarVariable name="schedule_heading[5]" valueReference="204" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 51 --><ScalarVariable name="schedule_heading[6]" valueReference="205" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 52 --><ScalarVariable name="schedule_heading[7]" valueReference="206" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 53 --><ScalarVariable name="schedule_heading[8]" valueReference="207" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 54 --><ScalarVariable name="schedule_heading[9]" valueReference="208" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 55 --><ScalarVariable name="schedule_heading[10]" valueReference="209" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 56 --><ScalarVariable name="schedule_heading[11]" valueReference="210" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 57 --><ScalarVariable name="schedule_heading[12]" valueReference="211" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 58 --><ScalarVariable name="schedule_heading[13]" valueReference="212" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 59 --><ScalarVariable name="schedule_heading[14]" valueReference="213" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 60 --><ScalarVariable name="schedule_heading[15]" valueReference="214" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 61 --><ScalarVariable name="schedule_heading[16]" valueReference="215" causality="parameter" variability="fixed" initial="exact" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 62 --><ScalarVariable name="u" valueReference="31" causality="input" variability="continuous" description="Contact-point speed u (the plant's u), for the slopes (4)-(5) of x and y (waypoints)"><Real declaredType="Velocity" start="0"/></ScalarVariable>
    <!-- index 63 --><ScalarVariable name="x_mean" valueReference="33" causality="output" variability="continuous" initial="calculated" description="Period-mean x (1/T) int_{t-T}^{t} x ds (every law)"><Real declaredType="Length"/></ScalarVariable>
    <!-- index 64 --><ScalarVariable name="y_mean" valueReference="34" causality="output" variability="continuous" initial="calculated" description="Period-mean y (1/T) int_{t-T}^{t} y ds (every law)"><Real declaredType="Length"/></ScalarVariable>
    <!-- index 65 --><ScalarVariable name="waypoints_reached" valueReference="35" causality="output" variability="discrete" initial="calculated" description="Waypoints reached so far (0 .. waypoint_count)"><Integer/></ScalarVariable>
    <!-- index 66 --><ScalarVariable name="waypoint_count" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="Waypoints to follow with law 2 (0: none); the targets are waypoint_x, waypoint_y"><Integer start="0" min="0" max="64"/></ScalarVariable>
    <!-- index 67 --><ScalarVariable name="acceptance_radius" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="A waypoint is reached when the period-mean position is closer than this"><Real declaredType="Length" start="1" min="5e-324"/></ScalarVariable>
    <!-- index 68 --><ScalarVariable name="wheel_offset" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="The plant's b, for the slopes (4)-(5) of x and y in their period means (waypoints)"><Real declaredType="Length" start="1" min="0"/></ScalarVariable>
    <!-- index 69 --><ScalarVariable name="waypoint_x[1]" valueReference="300" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 70 --><ScalarVariable name="waypoint_x[2]" valueReference="301" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 71 --><ScalarVariable name="waypoint_x[3]" valueReference="302" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 72 --><ScalarVariable name="waypoint_x[4]" valueReference="303" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 73 --><ScalarVariable name="waypoint_x[5]" valueReference="304" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 74 --><ScalarVariable name="waypoint_x[6]" valueReference="305" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 75 --><ScalarVariable name="waypoint_x[7]" valueReference="306" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 76 --><ScalarVariable name="waypoint_x[8]" valueReference="307" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 77 --><ScalarVariable name="waypoint_x[9]" valueReference="308" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 78 --><ScalarVariable name="waypoint_x[10]" valueReference="309" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 79 --><ScalarVariable name="waypoint_x[11]" valueReference="310" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 80 --><ScalarVariable name="waypoint_x[12]" valueReference="311" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 81 --><ScalarVariable name="waypoint_x[13]" valueReference="312" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 82 --><ScalarVariable name="waypoint_x[14]" valueReference="313" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 83 --><ScalarVariable name="waypoint_x[15]" valueReference="314" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 84 --><ScalarVariable name="waypoint_x[16]" valueReference="315" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 85 --><ScalarVariable name="waypoint_x[17]" valueReference="316" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 86 --><ScalarVariable name="waypoint_x[18]" valueReference="317" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 87 --><ScalarVariable name="waypoint_x[19]" valueReference="318" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 88 --><ScalarVariable name="waypoint_x[20]" valueReference="319" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 89 --><ScalarVariable name="waypoint_x[21]" valueReference="320" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 90 --><ScalarVariable name="waypoint_x[22]" valueReference="321" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 91 --><ScalarVariable name="waypoint_x[23]" valueReference="322" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 92 --><ScalarVariable name="waypoint_x[24]" valueReference="323" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 93 --><ScalarVariable name="waypoint_x[25]" valueReference="324" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 94 --><ScalarVariable name="waypoint_x[26]" valueReference="325" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 95 --><ScalarVariable name="waypoint_x[27]" valueReference="326" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 96 --><ScalarVariable name="waypoint_x[28]" valueReference="327" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 97 --><ScalarVariable name="waypoint_x[29]" valueReference="328" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 98 --><ScalarVariable name="waypoint_x[30]" valueReference="329" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 99 --><ScalarVariable name="waypoint_x[31]" valueReference="330" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 100 --><ScalarVariable name="waypoint_x[32]" valueReference="331" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 101 --><ScalarVariable name="waypoint_x[33]" valueReference="332" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 102 --><ScalarVariable name="waypoint_x[34]" valueReference="333" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 103 --><ScalarVariable name="waypoint_x[35]" valueReference="334" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 104 --><ScalarVariable name="waypoint_x[36]" valueReference="335" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 105 --><ScalarVariable name="waypoint_x[37]" valueReference="336" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 106 --><ScalarVariable name="waypoint_x[38]" valueReference="337" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 107 --><ScalarVariable name="waypoint_x[39]" valueReference="338" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 108 --><ScalarVariable name="waypoint_x[40]" valueReference="339" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 109 --><ScalarVariable name="waypoint_x[41]" valueReference="340" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 110 --><ScalarVariable name="waypoint_x[42]" valueReference="341" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 111 --><ScalarVariable name="waypoint_x[43]" valueReference="342" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 112 --><ScalarVariable name="waypoint_x[44]" valueReference="343" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 113 --><ScalarVariable name="waypoint_x[45]" valueReference="344" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 114 --><ScalarVariable name="waypoint_x[46]" valueReference="345" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 115 --><ScalarVariable name="waypoint_x[47]" valueReference="346" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 116 --><ScalarVariable name="waypoint_x[48]" valueReference="347" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 117 --><ScalarVariable name="waypoint_x[49]" valueReference="348" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 118 --><ScalarVariable name="waypoint_x[50]" valueReference="349" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 119 --><ScalarVariable name="waypoint_x[51]" valueReference="350" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 120 --><ScalarVariable name="waypoint_x[52]" valueReference="351" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 121 --><ScalarVariable name="waypoint_x[53]" valueReference="352" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 122 --><ScalarVariable name="waypoint_x[54]" valueReference="353" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 123 --><ScalarVariable name="waypoint_x[55]" valueReference="354" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 124 --><ScalarVariable name="waypoint_x[56]" valueReference="355" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 125 --><ScalarVariable name="waypoint_x[57]" valueReference="356" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 126 --><ScalarVariable name="waypoint_x[58]" valueReference="357" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 127 --><ScalarVariable name="waypoint_x[59]" valueReference="358" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 128 --><ScalarVariable name="waypoint_x[60]" valueReference="359" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 129 --><ScalarVariable name="waypoint_x[61]" valueReference="360" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 130 --><ScalarVariable name="waypoint_x[62]" valueReference="361" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 131 --><ScalarVariable name="waypoint_x[63]" valueReference="362" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 132 --><ScalarVariable name="waypoint_x[64]" valueReference="363" causality="parameter" variability="fixed" initial="exact" description="x of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 133 --><ScalarVariable name="waypoint_y[1]" valueReference="400" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 134 --><ScalarVariable name="waypoint_y[2]" valueReference="401" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 135 --><ScalarVariable name="waypoint_y[3]" valueReference="402" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 136 --><ScalarVariable name="waypoint_y[4]" valueReference="403" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 137 --><ScalarVariable name="waypoint_y[5]" valueReference="404" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 138 --><ScalarVariable name="waypoint_y[6]" valueReference="405" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 139 --><ScalarVariable name="waypoint_y[7]" valueReference="406" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 140 --><ScalarVariable name="waypoint_y[8]" valueReference="407" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 141 --><ScalarVariable name="waypoint_y[9]" valueReference="408" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 142 --><ScalarVariable name="waypoint_y[10]" valueReference="409" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 143 --><ScalarVariable name="waypoint_y[11]" valueReference="410" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 144 --><ScalarVariable name="waypoint_y[12]" valueReference="411" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 145 --><ScalarVariable name="waypoint_y[13]" valueReference="412" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 146 --><ScalarVariable name="waypoint_y[14]" valueReference="413" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 147 --><ScalarVariable name="waypoint_y[15]" valueReference="414" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 148 --><ScalarVariable name="waypoint_y[16]" valueReference="415" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 149 --><ScalarVariable name="waypoint_y[17]" valueReference="416" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 150 --><ScalarVariable name="waypoint_y[18]" valueReference="417" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 151 --><ScalarVariable name="waypoint_y[19]" valueReference="418" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 152 --><ScalarVariable name="waypoint_y[20]" valueReference="419" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 153 --><ScalarVariable name="waypoint_y[21]" valueReference="420" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 154 --><ScalarVariable name="waypoint_y[22]" valueReference="421" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 155 --><ScalarVariable name="waypoint_y[23]" valueReference="422" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 156 --><ScalarVariable name="waypoint_y[24]" valueReference="423" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 157 --><ScalarVariable name="waypoint_y[25]" valueReference="424" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 158 --><ScalarVariable name="waypoint_y[26]" valueReference="425" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 159 --><ScalarVariable name="waypoint_y[27]" valueReference="426" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 160 --><ScalarVariable name="waypoint_y[28]" valueReference="427" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 161 --><ScalarVariable name="waypoint_y[29]" valueReference="428" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 162 --><ScalarVariable name="waypoint_y[30]" valueReference="429" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 163 --><ScalarVariable name="waypoint_y[31]" valueReference="430" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 164 --><ScalarVariable name="waypoint_y[32]" valueReference="431" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 165 --><ScalarVariable name="waypoint_y[33]" valueReference="432" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 166 --><ScalarVariable name="waypoint_y[34]" valueReference="433" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 167 --><ScalarVariable name="waypoint_y[35]" valueReference="434" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 168 --><ScalarVariable name="waypoint_y[36]" valueReference="435" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 169 --><ScalarVariable name="waypoint_y[37]" valueReference="436" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 170 --><ScalarVariable name="waypoint_y[38]" valueReference="437" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 171 --><ScalarVariable name="waypoint_y[39]" valueReference="438" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 172 --><ScalarVariable name="waypoint_y[40]" valueReference="439" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 173 --><ScalarVariable name="waypoint_y[41]" valueReference="440" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 174 --><ScalarVariable name="waypoint_y[42]" valueReference="441" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 175 --><ScalarVariable name="waypoint_y[43]" valueReference="442" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 176 --><ScalarVariable name="waypoint_y[44]" valueReference="443" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 177 --><ScalarVariable name="waypoint_y[45]" valueReference="444" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 178 --><ScalarVariable name="waypoint_y[46]" valueReference="445" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 179 --><ScalarVariable name="waypoint_y[47]" valueReference="446" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 180 --><ScalarVariable name="waypoint_y[48]" valueReference="447" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 181 --><ScalarVariable name="waypoint_y[49]" valueReference="448" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 182 --><ScalarVariable name="waypoint_y[50]" valueReference="449" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 183 --><ScalarVariable name="waypoint_y[51]" valueReference="450" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 184 --><ScalarVariable name="waypoint_y[52]" valueReference="451" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 185 --><ScalarVariable name="waypoint_y[53]" valueReference="452" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 186 --><ScalarVariable name="waypoint_y[54]" valueReference="453" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 187 --><ScalarVariable name="waypoint_y[55]" valueReference="454" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 188 --><ScalarVariable name="waypoint_y[56]" valueReference="455" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 189 --><ScalarVariable name="waypoint_y[57]" valueReference="456" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 190 --><ScalarVariable name="waypoint_y[58]" valueReference="457" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 191 --><ScalarVariable name="waypoint_y[59]" valueReference="458" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 192 --><ScalarVariable name="waypoint_y[60]" valueReference="459" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 193 --><ScalarVariable name="waypoint_y[61]" valueReference="460" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 194 --><ScalarVariable name="waypoint_y[62]" valueReference="461" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 195 --><ScalarVariable name="waypoint_y[63]" valueReference="462" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 196 --><ScalarVariable name="waypoint_y[64]" valueReference="463" causality="parameter" variability="fixed" initial="exact" description="y of the waypoints, in the order followed"><Real declaredType="Length" start="0"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2 26 27 62"/>
      <Unknown index="4" dependencies="1 2"/>
      <Unknown index="5" dependencies="1 2 26 27 62"/>
      <Unknown index="6" dependencies="1 2 26 27 62"/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="28" dependencies="26 27"/>
      <Unknown index="63" dependencies="1 2 26 27 62"/>
      <Unknown index="64" dependencies="1 2 26 27 62"/>
      <Unknown index="65" dependencies="1 2 26 27 62"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="22"/>
      <Unknown index="28"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
