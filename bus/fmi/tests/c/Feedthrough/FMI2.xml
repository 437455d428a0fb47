<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of Feedthrough, FMI 2.0 (bus/fmi/tests/c/models.c with
     -DFMI_VERSION=2 -DMODEL_FEEDTHROUGH): every output is its input, immediately (direct
     feedthrough); the two parameters are only stored. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Feedthrough"
  description="Outputs equal to the inputs (lockstep-fmi test FMU)"
  guid="{B19BCFAE-89A1-42B7-99D1-C648B6EC365C}"
  generationTool="lockstep-fmi tests (hand-written)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="Feedthrough"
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
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.1"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="Float64_fixed_parameter" valueReference="1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="Float64_tunable_parameter" valueReference="2" causality="parameter" variability="tunable" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="Float64_continuous_input" valueReference="3" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="Float64_continuous_output" valueReference="4" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="Integer_input" valueReference="5" causality="input" variability="discrete">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="Integer_output" valueReference="6" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="Boolean_input" valueReference="7" causality="input" variability="discrete">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="Boolean_output" valueReference="8" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="7" dependencies="6" dependenciesKind="dependent"/>
      <Unknown index="9" dependencies="8" dependenciesKind="dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="7" dependencies="6" dependenciesKind="dependent"/>
      <Unknown index="9" dependencies="8" dependenciesKind="dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
