<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of Stair, FMI 3.0 (bus/fmi/tests/c/models.c with -DFMI_VERSION=3
     -DMODEL_STAIR): counter starts at 1 and a time event increments it every 1 s (t = 1, 2,
     ... from t0 = 0); when it reaches 10 (t = 9) fmi3DoStep sets terminateSimulation = true
     (status fmi3OK), then and for every later step: the simulation ends there. -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="Stair"
  description="A counter incremented by time events; it ends the simulation at 10 (lockstep-fmi test FMU)"
  instantiationToken="{C4D1954E-3244-4A9B-AF8B-D432D848E1BD}"
  generationTool="lockstep-fmi tests (hand-written)"
  variableNamingConvention="structured">
  <CoSimulation
    modelIdentifier="Stair"
    canHandleVariableCommunicationStepSize="true"
    fixedInternalStepSize="0.001"
    hasEventMode="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events"/>
    <Category name="logStatusDiscard" description="Calls that return Discard"/>
    <Category name="logTerminate" description="The model ends the simulation (terminateSimulation)"/>
    <Category name="logStatusError" description="Calls that return Error"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.2"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Int32 name="counter" valueReference="1" causality="output" variability="discrete" initial="exact" start="1" max="10" description="Counts the seconds"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
