<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="ChaplyginSleigh"
  instantiationToken="{0ec39fe8-26c5-4675-a9f0-72b7e14e3145}"
  description="Dissipative Chaplygin sleigh with a balanced rotor (Fedonyuk and Tallapragada), eqs. (1)-(8); FMI 3.0"
  generationTool="hand-written C"
  version="1.1.0"
  variableNamingConvention="structured">

  <ModelExchange
    modelIdentifier="ChaplyginSleigh"
    needsCompletedIntegratorStep="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    providesDirectionalDerivatives="true"
    providesAdjointDerivatives="true"/>

  <CoSimulation
    modelIdentifier="ChaplyginSleigh"
    canHandleVariableCommunicationStepSize="true"
    maxOutputDerivativeOrder="1"
    hasEventMode="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    providesDirectionalDerivatives="true"
    providesAdjointDerivatives="true"/>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="1/m"><BaseUnit m="-1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <Float64Type name="Time" quantity="Time" unit="s"/>
    <Float64Type name="Torque" quantity="Torque" unit="N.m"/>
    <Float64Type name="Velocity" quantity="Velocity" unit="m/s"/>
    <Float64Type name="AngularVelocity" quantity="AngularVelocity" unit="rad/s"/>
    <Float64Type name="Angle" quantity="Angle" unit="rad"/>
    <Float64Type name="Length" quantity="Length" unit="m"/>
    <Float64Type name="Acceleration" quantity="Acceleration" unit="m/s2"/>
    <Float64Type name="AngularAcceleration" quantity="AngularAcceleration" unit="rad/s2"/>
    <Float64Type name="Energy" quantity="Energy" unit="J"/>
    <Float64Type name="Force" quantity="Force" unit="N"/>
    <Float64Type name="Mass" quantity="Mass" unit="kg"/>
    <Float64Type name="MomentOfInertia" quantity="MomentOfInertia" unit="kg.m2"/>
    <Float64Type name="DampingCoefficient" quantity="DampingCoefficient" unit="N.s/m"/>
    <Float64Type name="Tolerance" quantity="Tolerance" unit="1"/>
    <Float64Type name="Switch" unit="1"/>
    <Float64Type name="Sensitivity" unit="1"/>
    <Float64Type name="SensitivityLength" unit="m"/>
    <Float64Type name="SensitivityPerLength" unit="1/m"/>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors (always logged)"/>
    <Category name="logStatusDiscard" description="Integrator failures that discard a step (always logged)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logCalls" description="Every fmi3DoStep"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="50" stepSize="0.1"/>

  <ModelVariables>
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous" declaredType="Time" description="Simulation time"/>
    <Float64 name="tau" valueReference="0" causality="input" variability="continuous" description="Torque on the sleigh from the rotor (added to the built-in forcing)" declaredType="Torque" start="0"/>
    <Float64 name="u" valueReference="1" causality="output" variability="continuous" initial="exact" description="Contact-point speed along the body axis" declaredType="Velocity" start="0"/>
    <Float64 name="omega" valueReference="2" causality="output" variability="continuous" initial="exact" description="Yaw rate" declaredType="AngularVelocity" start="0"/>
    <Float64 name="theta" valueReference="3" causality="output" variability="continuous" initial="exact" description="Heading" declaredType="Angle" start="0"/>
    <Float64 name="x" valueReference="4" causality="output" variability="continuous" initial="exact" description="Centre-of-mass position, x" declaredType="Length" start="0"/>
    <Float64 name="y" valueReference="5" causality="output" variability="continuous" initial="exact" description="Centre-of-mass position, y" declaredType="Length" start="0"/>
    <Float64 name="phi" valueReference="6" causality="output" variability="continuous" initial="exact" description="Rotor angle relative to the body" declaredType="Angle" start="0"/>
    <Float64 name="phi_dot" valueReference="7" causality="output" variability="continuous" initial="exact" description="Rotor rate relative to the body" declaredType="AngularVelocity" start="0"/>
    <Float64 name="der(u)" valueReference="8" causality="local" variability="continuous" initial="calculated" declaredType="Acceleration" derivative="1"/>
    <Float64 name="der(omega)" valueReference="9" causality="local" variability="continuous" initial="calculated" declaredType="AngularAcceleration" derivative="2"/>
    <Float64 name="der(theta)" valueReference="10" causality="local" variability="continuous" initial="calculated" declaredType="AngularVelocity" derivative="3"/>
    <Float64 name="der(x)" valueReference="11" causality="local" variability="continuous" initial="calculated" declaredType="Velocity" derivative="4"/>
    <Float64 name="der(y)" valueReference="12" causality="local" variability="continuous" initial="calculated" declaredType="Velocity" derivative="5"/>
    <Float64 name="der(phi)" valueReference="13" causality="local" variability="continuous" initial="calculated" declaredType="AngularVelocity" derivative="6"/>
    <Float64 name="der(phi_dot)" valueReference="14" causality="local" variability="continuous" initial="calculated" declaredType="AngularAcceleration" derivative="7"/>
    <Float64 name="kinetic_energy" valueReference="15" causality="output" variability="continuous" initial="calculated" description="Paper (1): 0.5 m (u^2 + b^2 omega^2) + 0.5 I omega^2 + 0.5 I_r (omega + phi_dot)^2" declaredType="Energy"/>
    <Float64 name="constraint_force" valueReference="16" causality="output" variability="continuous" initial="calculated" description="Lateral knife-edge force (multiplier of (3)): m (u omega + b der(omega))" declaredType="Force"/>
    <Float64 name="m" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="Sleigh mass" declaredType="Mass" start="1" min="5e-324"/>
    <Float64 name="I" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="Sleigh moment of inertia about the centre of mass" declaredType="MomentOfInertia" start="1" min="0"/>
    <Float64 name="I_r" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="Rotor moment of inertia" declaredType="MomentOfInertia" start="0.5" min="5e-324"/>
    <Float64 name="b" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="Distance from the contact point to the centre of mass" declaredType="Length" start="1" min="0"/>
    <Float64 name="c" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="Viscous damping along the body axis" declaredType="DampingCoefficient" start="0.5" min="0"/>
    <Float64 name="forcing_amplitude" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="Built-in torque A sin(Omega t + phase) added to tau" declaredType="Torque" start="0"/>
    <Float64 name="forcing_frequency" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="Omega of the built-in torque (0: the constant torque A sin(phase))" declaredType="AngularVelocity" start="1"/>
    <Float64 name="forcing_phase" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="Phase of the built-in torque" declaredType="Angle" start="0"/>
    <Float64 name="rel_tol" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="Relative tolerance of the co-simulation integrator (Dormand-Prince 5(4))" declaredType="Tolerance" start="1e-10" min="5e-324"/>
    <Float64 name="abs_tol" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="Absolute tolerance of the co-simulation integrator" declaredType="Tolerance" start="1e-12" min="0"/>
    <Float64 name="sensitivities" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="1: integrate the variational equations of (u, omega) with the state (the outputs du_du0 .. domega_domega0); 0: do not (they stay the identity)" declaredType="Switch" start="0" min="0" max="1"/>
    <Float64 name="du_du0" valueReference="31" causality="output" variability="continuous" initial="calculated" description="d u / d u(t_0): the sensitivity of u to its value at the end of initialisation (the variational equations of (u, omega), integrated when sensitivities = 1; else 1)" declaredType="Sensitivity"/>
    <Float64 name="du_domega0" valueReference="32" causality="output" variability="continuous" initial="calculated" description="d u / d omega(t_0): the sensitivity of u to omega at the end of initialisation (integrated when sensitivities = 1; else 0)" declaredType="SensitivityLength"/>
    <Float64 name="domega_du0" valueReference="33" causality="output" variability="continuous" initial="calculated" description="d omega / d u(t_0): the sensitivity of omega to u at the end of initialisation (integrated when sensitivities = 1; else 0)" declaredType="SensitivityPerLength"/>
    <Float64 name="domega_domega0" valueReference="34" causality="output" variability="continuous" initial="calculated" description="d omega / d omega(t_0): the sensitivity of omega to its value at the end of initialisation (integrated when sensitivities = 1; else 1)" declaredType="Sensitivity"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="1" dependencies="1"/>
    <Output valueReference="2" dependencies="2"/>
    <Output valueReference="3" dependencies="3"/>
    <Output valueReference="4" dependencies="4"/>
    <Output valueReference="5" dependencies="5"/>
    <Output valueReference="6" dependencies="6"/>
    <Output valueReference="7" dependencies="7"/>
    <Output valueReference="15" dependencies="1 2 7"/>
    <Output valueReference="16" dependencies="0 1 2"/>
    <Output valueReference="31" dependencies=""/>
    <Output valueReference="32" dependencies=""/>
    <Output valueReference="33" dependencies=""/>
    <Output valueReference="34" dependencies=""/>
    <ContinuousStateDerivative valueReference="8" dependencies="1 2"/>
    <ContinuousStateDerivative valueReference="9" dependencies="0 1 2"/>
    <ContinuousStateDerivative valueReference="10" dependencies="2"/>
    <ContinuousStateDerivative valueReference="11" dependencies="1 2 3"/>
    <ContinuousStateDerivative valueReference="12" dependencies="1 2 3"/>
    <ContinuousStateDerivative valueReference="13" dependencies="7"/>
    <ContinuousStateDerivative valueReference="14" dependencies="0"/>
    <InitialUnknown valueReference="8" dependencies="1 2 20 23 24"/>
    <InitialUnknown valueReference="9" dependencies="0 1 2 20 21 22 23 25 26 27"/>
    <InitialUnknown valueReference="10" dependencies="2"/>
    <InitialUnknown valueReference="11" dependencies="1 2 3 23"/>
    <InitialUnknown valueReference="12" dependencies="1 2 3 23"/>
    <InitialUnknown valueReference="13" dependencies="7"/>
    <InitialUnknown valueReference="14" dependencies="0 22 25 26 27"/>
    <InitialUnknown valueReference="15" dependencies="1 2 7 20 21 22 23"/>
    <InitialUnknown valueReference="16" dependencies="0 1 2 20 21 22 23 25 26 27"/>
    <InitialUnknown valueReference="31" dependencies=""/>
    <InitialUnknown valueReference="32" dependencies=""/>
    <InitialUnknown valueReference="33" dependencies=""/>
    <InitialUnknown valueReference="34" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
