<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="ChaplyginSleigh"
  guid="{0ec39fe8-26c5-4675-a9f0-72b7e14e3145}"
  description="Dissipative Chaplygin sleigh with a balanced rotor (Fedonyuk and Tallapragada), eqs. (1)-(8)"
  generationTool="hand-written C"
  version="1.1.0"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange modelIdentifier="ChaplyginSleigh" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true" completedIntegratorStepNotNeeded="true">
    <SourceFiles>
      <File name="sleigh_model.c"/>
      <File name="sleigh_math.c"/>
      <File name="dopri54.c"/>
      <File name="sleigh_instance.c"/>
      <File name="sleigh_host.c"/>
      <File name="sleigh_plant.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation modelIdentifier="ChaplyginSleigh" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true">
    <SourceFiles>
      <File name="sleigh_model.c"/>
      <File name="sleigh_math.c"/>
      <File name="dopri54.c"/>
      <File name="sleigh_instance.c"/>
      <File name="sleigh_host.c"/>
      <File name="sleigh_plant.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </CoSimulation>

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
    <SimpleType name="Time"><Real quantity="Time" unit="s"/></SimpleType>
    <SimpleType name="Torque"><Real quantity="Torque" unit="N.m"/></SimpleType>
    <SimpleType name="Velocity"><Real quantity="Velocity" unit="m/s"/></SimpleType>
    <SimpleType name="AngularVelocity"><Real quantity="AngularVelocity" unit="rad/s"/></SimpleType>
    <SimpleType name="Angle"><Real quantity="Angle" unit="rad"/></SimpleType>
    <SimpleType name="Length"><Real quantity="Length" unit="m"/></SimpleType>
    <SimpleType name="Acceleration"><Real quantity="Acceleration" unit="m/s2"/></SimpleType>
    <SimpleType name="AngularAcceleration"><Real quantity="AngularAcceleration" unit="rad/s2"/></SimpleType>
    <SimpleType name="Energy"><Real quantity="Energy" unit="J"/></SimpleType>
    <SimpleType name="Force"><Real quantity="Force" unit="N"/></SimpleType>
    <SimpleType name="Mass"><Real quantity="Mass" unit="kg"/></SimpleType>
    <SimpleType name="MomentOfInertia"><Real quantity="MomentOfInertia" unit="kg.m2"/></SimpleType>
    <SimpleType name="DampingCoefficient"><Real quantity="DampingCoefficient" unit="N.s/m"/></SimpleType>
    <SimpleType name="Tolerance"><Real quantity="Tolerance" unit="1"/></SimpleType>
    <SimpleType name="Switch"><Real unit="1"/></SimpleType>
    <SimpleType name="Sensitivity"><Real unit="1"/></SimpleType>
    <SimpleType name="SensitivityLength"><Real unit="m"/></SimpleType>
    <SimpleType name="SensitivityPerLength"><Real unit="1/m"/></SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors (always logged)"/>
    <Category name="logStatusDiscard" description="Integrator failures that discard a step (always logged)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logCalls" description="Every fmi2DoStep"/>
    <Category name="logStatistics" description="Integrator statistics at fmi2Terminate (right-hand-side evaluations, steps)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="50" stepSize="0.1"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="tau" valueReference="0" causality="input" variability="continuous" description="Torque on the sleigh from the rotor (added to the built-in forcing)"><Real declaredType="Torque" start="0"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="u" valueReference="1" causality="output" variability="continuous" initial="exact" description="Contact-point speed along the body axis"><Real declaredType="Velocity" start="0"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="omega" valueReference="2" causality="output" variability="continuous" initial="exact" description="Yaw rate"><Real declaredType="AngularVelocity" start="0"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="theta" valueReference="3" causality="output" variability="continuous" initial="exact" description="Heading"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="x" valueReference="4" causality="output" variability="continuous" initial="exact" description="Centre-of-mass position, x"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="y" valueReference="5" causality="output" variability="continuous" initial="exact" description="Centre-of-mass position, y"><Real declaredType="Length" start="0"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="phi" valueReference="6" causality="output" variability="continuous" initial="exact" description="Rotor angle relative to the body"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="phi_dot" valueReference="7" causality="output" variability="continuous" initial="exact" description="Rotor rate relative to the body"><Real declaredType="AngularVelocity" start="0"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="der(u)" valueReference="8" causality="local" variability="continuous" initial="calculated"><Real declaredType="Acceleration" derivative="2"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="der(omega)" valueReference="9" causality="local" variability="continuous" initial="calculated"><Real declaredType="AngularAcceleration" derivative="3"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="der(theta)" valueReference="10" causality="local" variability="continuous" initial="calculated"><Real declaredType="AngularVelocity" derivative="4"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="der(x)" valueReference="11" causality="local" variability="continuous" initial="calculated"><Real declaredType="Velocity" derivative="5"/></ScalarVariable>
    <!-- index 13 --><ScalarVariable name="der(y)" valueReference="12" causality="local" variability="continuous" initial="calculated"><Real declaredType="Velocity" derivative="6"/></ScalarVariable>
    <!-- index 14 --><ScalarVariable name="der(phi)" valueReference="13" causality="local" variability="continuous" initial="calculated"><Real declaredType="AngularVelocity" derivative="7"/></ScalarVariable>
    <!-- index 15 --><ScalarVariable name="der(phi_dot)" valueReference="14" causality="local" variability="continuous" initial="calculated"><Real declaredType="AngularAcceleration" derivative="8"/></ScalarVariable>
    <!-- index 16 --><ScalarVariable name="kinetic_energy" valueReference="15" causality="output" variability="continuous" initial="calculated" description="Paper (1): 0.5 m (u^2 + b^2 omega^2) + 0.5 I omega^2 + 0.5 I_r (omega + phi_dot)^2"><Real declaredType="Energy"/></ScalarVariable>
    <!-- index 17 --><ScalarVariable name="constraint_force" valueReference="16" causality="output" variability="continuous" initial="calculated" description="Lateral knife-edge force (multiplier of (3)): m (u omega + b der(omega))"><Real declaredType="Force"/></ScalarVariable>
    <!-- index 18 --><ScalarVariable name="m" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="Sleigh mass"><Real declaredType="Mass" start="1" min="5e-324"/></ScalarVariable>
    <!-- index 19 --><ScalarVariable name="I" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="Sleigh moment of inertia about the centre of mass"><Real declaredType="MomentOfInertia" start="1" min="0"/></ScalarVariable>
    <!-- index 20 --><ScalarVariable name="I_r" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="Rotor moment of inertia"><Real declaredType="MomentOfInertia" start="0.5" min="5e-324"/></ScalarVariable>
    <!-- index 21 --><ScalarVariable name="b" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="Distance from the contact point to the centre of mass"><Real declaredType="Length" start="1" min="0"/></ScalarVariable>
    <!-- index 22 --><ScalarVariable name="c" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="Viscous damping along the body axis"><Real declaredType="DampingCoefficient" start="0.5" min="0"/></ScalarVariable>
    <!-- index 23 --><ScalarVariable name="forcing_amplitude" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="Built-in torque A sin(Omega t + phase) added to tau"><Real declaredType="Torque" start="0"/></ScalarVariable>
    <!-- index 24 --><ScalarVariable name="forcing_frequency" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="Omega of the built-in torque (0: the constant torque A sin(phase))"><Real declaredType="AngularVelocity" start="1"/></ScalarVariable>
    <!-- index 25 --><ScalarVariable name="forcing_phase" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="Phase of the built-in torque"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <!-- index 26 --><ScalarVariable name="rel_tol" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="Relative tolerance of the co-simulation integrator (Dormand-Prince 5(4))"><Real declaredType="Tolerance" start="1e-10" min="5e-324"/></ScalarVariable>
    <!-- index 27 --><ScalarVariable name="abs_tol" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="Absolute tolerance of the co-simulation integrator"><Real declaredType="Tolerance" start="1e-12" min="0"/></ScalarVariable>
    <!-- index 28 --><ScalarVariable name="sensitivities" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="1: integrate the variational equations of (u, omega) with the state (the outputs du_du0 .. domega_domega0); 0: do not (they stay the identity)"><Real declaredType="Switch" start="0" min="0" max="1"/></ScalarVariable>
    <!-- index 29 --><ScalarVariable name="du_du0" valueReference="31" causality="output" variability="continuous" initial="calculated" description="d u / d u(t_0): the sensitivity of u to its value at the end of initialisation (the variational equations of (u, omega), integrated when sensitivities = 1; else 1)"><Real declaredType="Sensitivity"/></ScalarVariable>
    <!-- index 30 --><ScalarVariable name="du_domega0" valueReference="32" causality="output" variability="continuous" initial="calculated" description="d u / d omega(t_0): the sensitivity of u to omega at the end of initialisation (integrated when sensitivities = 1; else 0)"><Real declaredType="SensitivityLength"/></ScalarVariable>
    <!-- index 31 --><ScalarVariable name="domega_du0" valueReference="33" causality="output" variability="continuous" initial="calculated" description="d omega / d u(t_0): the sensitivity of omega to u at the end of initialisation (integrated when sensitivities = 1; else 0)"><Real declaredType="SensitivityPerLength"/></ScalarVariable>
    <!-- index 32 --><ScalarVariable name="domega_domega0" valueReference="34" causality="output" variability="continuous" initial="calculated" description="d omega / d omega(t_0): the sensitivity of omega to its value at the end of initialisation (integrated when sensitivities = 1; else 1)"><Real declaredType="Sensitivity"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="2"/>
      <Unknown index="3" dependencies="3"/>
      <Unknown index="4" dependencies="4"/>
      <Unknown index="5" dependencies="5"/>
      <Unknown index="6" dependencies="6"/>
      <Unknown index="7" dependencies="7"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="16" dependencies="2 3 8"/>
      <Unknown index="17" dependencies="1 2 3"/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="9" dependencies="2 3"/>
      <Unknown index="10" dependencies="1 2 3"/>
      <Unknown index="11" dependencies="3"/>
      <Unknown index="12" dependencies="2 3 4"/>
      <Unknown index="13" dependencies="2 3 4"/>
      <Unknown index="14" dependencies="8"/>
      <Unknown index="15" dependencies="1"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="9" dependencies="2 3 18 21 22"/>
      <Unknown index="10" dependencies="1 2 3 18 19 20 21 23 24 25"/>
      <Unknown index="11" dependencies="3"/>
      <Unknown index="12" dependencies="2 3 4 21"/>
      <Unknown index="13" dependencies="2 3 4 21"/>
      <Unknown index="14" dependencies="8"/>
      <Unknown index="15" dependencies="1 20 23 24 25"/>
      <Unknown index="16" dependencies="2 3 8 18 19 20 21"/>
      <Unknown index="17" dependencies="1 2 3 18 19 20 21 23 24 25"/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
