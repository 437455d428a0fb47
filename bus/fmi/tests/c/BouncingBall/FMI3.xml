<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of BouncingBall, FMI 3.0 (bus/fmi/tests/c/models.c with
     -DFMI_VERSION=3 -DMODEL_BOUNCINGBALL): der(h) = v, der(v) = g; when h <= 0 and v < 0:
     h = 0, v = -e v (v = 0 below v_min); forward Euler with a fixed internal step of 1e-3 s,
     the event checked after every internal step. -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="BouncingBall"
  description="A ball bouncing on the ground (lockstep-fmi test FMU)"
  instantiationToken="{8B32CD14-56D4-4959-99E5-26EA7012CA7E}"
  generationTool="lockstep-fmi tests (hand-written)"
  variableNamingConvention="structured">
  <CoSimulation
    modelIdentifier="BouncingBall"
    canHandleVariableCommunicationStepSize="true"
    fixedInternalStepSize="0.001"
    hasEventMode="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Position" quantity="Position" unit="m"/>
    <Float64Type name="Velocity" quantity="Velocity" unit="m/s"/>
    <Float64Type name="Acceleration" quantity="Acceleration" unit="m/s2"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events"/>
    <Category name="logStatusDiscard" description="Calls that return Discard"/>
    <Category name="logStatusError" description="Calls that return Error"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Float64 name="h" valueReference="1" causality="output" variability="continuous" initial="exact" declaredType="Position" start="1" description="Height of the ball"/>
    <Float64 name="der(h)" valueReference="2" causality="local" variability="continuous" initial="calculated" declaredType="Velocity" derivative="1" description="Derivative of h"/>
    <Float64 name="v" valueReference="3" causality="output" variability="continuous" initial="exact" declaredType="Velocity" start="0" reinit="true" description="Velocity of the ball"/>
    <Float64 name="der(v)" valueReference="4" causality="local" variability="continuous" initial="calculated" declaredType="Acceleration" derivative="3" description="Derivative of v"/>
    <Float64 name="g" valueReference="5" causality="parameter" variability="fixed" initial="exact" declaredType="Acceleration" start="-9.81" description="Gravity acting on the ball"/>
    <Float64 name="e" valueReference="6" causality="parameter" variability="tunable" initial="exact" start="0.7" min="0.5" max="1" description="Coefficient of restitution"/>
    <Float64 name="v_min" valueReference="7" causality="local" variability="constant" declaredType="Velocity" start="0.1" description="Below this rebound velocity the ball lies still"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="3" dependencies=""/>
    <ContinuousStateDerivative valueReference="2"/>
    <ContinuousStateDerivative valueReference="4"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="4"/>
  </ModelStructure>
</fmiModelDescription>
