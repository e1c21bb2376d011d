<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="SleighController"
  instantiationToken="{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"
  description="Feedforward A sin(Omega t + phase) plus heading control on the period-mean heading (Fedonyuk and Tallapragada, Section 6, (25)-(26)) for the ChaplyginSleigh FMU; FMI 3.0"
  generationTool="hand-written C"
  version="1.0.0"
  variableNamingConvention="structured">

  <CoSimulation
    modelIdentifier="SleighController"
    canHandleVariableCommunicationStepSize="true"
    maxOutputDerivativeOrder="2"
    hasEventMode="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    providesDirectionalDerivatives="false"/>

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
    <Float64Type name="Time" quantity="Time" unit="s"/>
    <Float64Type name="Torque" quantity="Torque" unit="N.m"/>
    <Float64Type name="Angle" quantity="Angle" unit="rad"/>
    <Float64Type name="AngularVelocity" quantity="AngularVelocity" unit="rad/s"/>
    <Float64Type name="IntegralGain" unit="N.m/(rad.s)"/>
    <Float64Type name="ProportionalGain" unit="N.m/rad"/>
    <Float64Type name="DerivativeGain" unit="N.m.s/rad"/>
    <Float64Type name="Length" quantity="Length" unit="m"/>
    <Float64Type name="Velocity" quantity="Velocity" unit="m/s"/>
    <Float64Type name="SpeedGain" unit="N.s"/>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors (always logged)"/>
    <Category name="logStatusDiscard" description="A step or output refused as non-finite (always logged)"/>
    <Category name="logCalls" description="Every fmi3DoStep (the sample it commits); off unless named in fmi3SetDebugLogging, even with loggingOn"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="300" stepSize="0.05"/>

  <ModelVariables>
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous" declaredType="Time" description="Simulation time"/>
    <Float64 name="theta" valueReference="0" causality="input" variability="continuous" declaredType="Angle" start="0" description="Sleigh heading (the plant's theta)"/>
    <Float64 name="omega" valueReference="1" causality="input" variability="continuous" declaredType="AngularVelocity" start="0" description="Yaw rate dtheta/dt (the plant's omega)"/>
    <Float64 name="x" valueReference="8" causality="input" variability="continuous" declaredType="Length" start="0" description="Centre-of-mass x (the plant's x), for the speed loop"/>
    <Float64 name="y" valueReference="9" causality="input" variability="continuous" declaredType="Length" start="0" description="Centre-of-mass y (the plant's y), for the speed loop"/>
    <Float64 name="tau" valueReference="2" causality="output" variability="continuous" declaredType="Torque" description="Total torque A sin(Omega t + phase) + T_I for the plant's tau (26); output derivatives of order 1 and 2"/>
    <Float64 name="theta_mean" valueReference="3" causality="output" variability="continuous" declaredType="Angle" description="Period-mean heading (1/T) int_{t-T}^{t} theta ds, T = 2 pi / forcing_frequency"/>
    <Float64 name="heading_torque" valueReference="4" causality="output" variability="continuous" declaredType="Torque" description="Heading-law torque T_I (clipped to +-torque_limit)"/>
    <Float64 name="theta_reference" valueReference="5" causality="output" variability="discrete" declaredType="Angle" description="Heading reference theta_r"/>
    <Float64 name="feedforward_torque" valueReference="6" causality="output" variability="continuous" declaredType="Torque" description="Feedforward A sin(Omega t + phase)"/>
    <Float64 name="noise_torque" valueReference="7" causality="output" variability="discrete" declaredType="Torque" description="Torque noise torque_noise z_k (z_k the k-th standard normal draw of seed, k the communication point), held over the step"/>
    <Float64 name="amplitude" valueReference="30" causality="output" variability="discrete" declaredType="Torque" description="Feedforward amplitude A in force (forcing_amplitude, corrected once per period by the speed loop)"/>
    <Float64 name="forcing_amplitude" valueReference="10" causality="parameter" variability="fixed" declaredType="Torque" start="0" description="Feedforward amplitude A (harmonic balance or exact, computed by the harness)"/>
    <Float64 name="forcing_frequency" valueReference="11" causality="parameter" variability="fixed" declaredType="AngularVelocity" start="1" min="1e-06" description="Forcing frequency Omega, at least 1e-6 rad/s; the window is T = 2 pi / Omega"/>
    <Float64 name="forcing_phase" valueReference="12" causality="parameter" variability="fixed" declaredType="Angle" start="0" description="Feedforward phase"/>
    <Int32 name="law" valueReference="13" causality="parameter" variability="fixed" start="1" min="0" max="2" description="Heading law: 0 none, 1 integral (25)-(26), 2 saturated PD on the period means"/>
    <Float64 name="ki" valueReference="14" causality="parameter" variability="fixed" declaredType="IntegralGain" start="0.003" min="0" description="Integral gain K_I (law 1)"/>
    <Float64 name="kp" valueReference="15" causality="parameter" variability="fixed" declaredType="ProportionalGain" start="0.12" min="0" description="Proportional gain on theta_mean - theta_r (law 2)"/>
    <Float64 name="kd" valueReference="16" causality="parameter" variability="fixed" declaredType="DerivativeGain" start="0.6" min="0" description="Gain on the period-mean yaw rate (theta(t) - theta(t-T))/T (law 2)"/>
    <Float64 name="torque_limit" valueReference="17" causality="parameter" variability="fixed" declaredType="Torque" start="INF" min="5e-324" description="|T_I| saturation, &gt; 0 (INF: none)"/>
    <Float64 name="turn_time" valueReference="18" causality="parameter" variability="fixed" declaredType="Time" start="150" description="Time the reference switches to heading_after"/>
    <Float64 name="heading_before" valueReference="19" causality="parameter" variability="fixed" declaredType="Angle" start="0" description="Reference before turn_time"/>
    <Float64 name="heading_after" valueReference="20" causality="parameter" variability="fixed" declaredType="Angle" start="1.5707963267948966" description="Reference from turn_time on"/>
    <Float64 name="communication_step" valueReference="21" causality="parameter" variability="fixed" declaredType="Time" start="0.05" min="0" description="Step the output derivatives are built for (the grid of multiples of it with turn_time and turn_time + T inserted); 0: exact Taylor derivatives of the feedforward"/>
    <Float64 name="torque_noise" valueReference="22" causality="parameter" variability="fixed" declaredType="Torque" start="0" min="0" description="Standard deviation of a Gaussian torque drawn at each communication point and held over the step, added to tau"/>
    <Int32 name="seed" valueReference="23" causality="parameter" variability="fixed" start="0" min="0" max="2147483647" description="Seed of the torque noise (splitmix64 and Box-Muller, docs/scenarios.md)"/>
    <Float64 name="speed_gain" valueReference="24" causality="parameter" variability="fixed" declaredType="SpeedGain" start="0" min="0" description="Speed loop: once per period |A| += speed_gain (target_vnet - v_net of the last period)"/>
    <Float64 name="speed_start" valueReference="25" causality="parameter" variability="fixed" declaredType="Time" start="0" min="0" description="The speed loop corrects A only from this time on"/>
    <Float64 name="target_vnet" valueReference="26" causality="parameter" variability="fixed" declaredType="Velocity" start="0.2" min="5e-324" description="The net speed v_net the speed loop holds"/>
    <Int32 name="schedule_count" valueReference="27" causality="parameter" variability="fixed" start="0" min="0" max="16" description="Steps of the reference schedule (0: the turn of turn_time, heading_before, heading_after)"/>
    <Float64 name="schedule_time" valueReference="40" causality="parameter" variability="fixed" declaredType="Time" start="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15" description="Times t_i of the reference schedule's steps (strictly increasing)"><Dimension start="16"/></Float64>
    <Float64 name="schedule_heading" valueReference="41" causality="parameter" variability="fixed" declaredType="Angle" start="0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0" description="Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0"><Dimension start="16"/></Float64>
    <Float64 name="u" valueReference="31" causality="input" variability="continuous" declaredType="Velocity" start="0" description="Contact-point speed u (the plant's u), for the slopes (4)-(5) of x and y (waypoints)"/>
    <Float64 name="x_mean" valueReference="33" causality="output" variability="continuous" declaredType="Length" description="Period-mean x (1/T) int_{t-T}^{t} x ds (every law)"/>
    <Float64 name="y_mean" valueReference="34" causality="output" variability="continuous" declaredType="Length" description="Period-mean y (1/T) int_{t-T}^{t} y ds (every law)"/>
    <Int32 name="waypoints_reached" valueReference="35" causality="output" variability="discrete" description="Waypoints reached so far (0 .. waypoint_count)"/>
    <Int32 name="waypoint_count" valueReference="28" causality="parameter" variability="fixed" start="0" min="0" max="64" description="Waypoints to follow with law 2 (0: none); the targets are waypoint_x, waypoint_y"/>
    <Float64 name="acceptance_radius" valueReference="29" causality="parameter" variability="fixed" declaredType="Length" start="1" min="5e-324" description="A waypoint is reached when the period-mean position is closer than this"/>
    <Float64 name="wheel_offset" valueReference="32" causality="parameter" variability="fixed" declaredType="Length" start="1" min="0" description="The plant's b, for the slopes (4)-(5) of x and y in their period means (waypoints)"/>
    <Float64 name="waypoint_x" valueReference="42" causality="parameter" variability="fixed" declaredType="Length" start="0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0" description="x of the waypoints, in the order followed"><Dimension start="64"/></Float64>
    <Float64 name="waypoint_y" valueReference="43" causality="parameter" variability="fixed" declaredType="Length" start="0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0" description="y of the waypoints, in the order followed"><Dimension start="64"/></Float64>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="2" dependencies="0 1 8 9 31"/>
    <Output valueReference="3" dependencies="0 1"/>
    <Output valueReference="4" dependencies="0 1 8 9 31"/>
    <Output valueReference="5" dependencies="0 1 8 9 31"/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="30" dependencies="8 9"/>
    <Output valueReference="33" dependencies="0 1 8 9 31"/>
    <Output valueReference="34" dependencies="0 1 8 9 31"/>
    <Output valueReference="35" dependencies="0 1 8 9 31"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="33"/>
    <InitialUnknown valueReference="34"/>
    <InitialUnknown valueReference="35"/>
  </ModelStructure>
</fmiModelDescription>
