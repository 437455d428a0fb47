<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of BouncingBall, FMI 2.0 (bus/fmi/tests/c/models.c with
     -DFMI_VERSION=2 -DMODEL_BOUNCINGBALL): der(h) = v, der(v) = g; when h <= 0 and v < 0:
     h = 0, v = -e v (v = 0 below v_min); forward Euler with a fixed internal step of 1e-3 s,
     the event checked after every internal step. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="BouncingBall"
  description="A ball bouncing on the ground (lockstep-fmi test FMU)"
  guid="{8B32CD14-56D4-4959-99E5-26EA7012CA7E}"
  generationTool="lockstep-fmi tests (hand-written)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="BouncingBall"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Position"><Real quantity="Position" unit="m"/></SimpleType>
    <SimpleType name="Velocity"><Real quantity="Velocity" unit="m/s"/></SimpleType>
    <SimpleType name="Acceleration"><Real quantity="Acceleration" unit="m/s2"/></SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events"/>
    <Category name="logStatusDiscard" description="Calls that return Discard"/>
    <Category name="logStatusError" description="Calls that return Error"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="h" valueReference="1" causality="output" variability="continuous" initial="exact" description="Height of the ball">
      <Real declaredType="Position" start="1"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="der(h)" valueReference="2" causality="local" variability="continuous" initial="calculated" description="Derivative of h">
      <Real declaredType="Velocity" derivative="2"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="exact" description="Velocity of the ball">
      <Real declaredType="Velocity" start="0" reinit="true"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="der(v)" valueReference="4" causality="local" variability="continuous" initial="calculated" description="Derivative of v">
      <Real declaredType="Acceleration" derivative="4"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="g" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Gravity acting on the ball">
      <Real declaredType="Acceleration" start="-9.81"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="e" valueReference="6" causality="parameter" variability="tunable" initial="exact" description="Coefficient of restitution">
      <Real start="0.7" min="0.5" max="1"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="v_min" valueReference="7" causality="local" variability="constant" initial="exact" description="Below this rebound velocity the ball lies still">
      <Real declaredType="Velocity" start="0.1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="4" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="3"/>
      <Unknown index="5"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
