<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of Stair, FMI 2.0 (bus/fmi/tests/c/models.c with -DFMI_VERSION=2
     -DMODEL_STAIR): counter starts at 1 and a time event increments it every 1 s (t = 1, 2,
     ... from t0 = 0); when it reaches 10 (t = 9) fmi2DoStep returns fmi2Discard, then and
     for every later step: the simulation ends there. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Stair"
  description="A counter incremented by time events; it ends the simulation at 10 (lockstep-fmi test FMU)"
  guid="{C4D1954E-3244-4A9B-AF8B-D432D848E1BD}"
  generationTool="lockstep-fmi tests (hand-written)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="Stair"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events"/>
    <Category name="logStatusDiscard" description="Calls that return Discard"/>
    <Category name="logStatusError" description="Calls that return Error"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.2"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="counter" valueReference="1" causality="output" variability="discrete" initial="exact" description="Counts the seconds">
      <Integer start="1" max="10"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
