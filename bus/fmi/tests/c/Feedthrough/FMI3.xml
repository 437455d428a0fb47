<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of Feedthrough, FMI 3.0 (bus/fmi/tests/c/models.c with
     -DFMI_VERSION=3 -DMODEL_FEEDTHROUGH): every output is its input, immediately (direct
     feedthrough); the two parameters, Float32_continuous_input and String_input are only
     stored (the last two are of types lockstep-fmi does not support, for its tests). -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="Feedthrough"
  description="Outputs equal to the inputs (lockstep-fmi test FMU)"
  instantiationToken="{B19BCFAE-89A1-42B7-99D1-C648B6EC365C}"
  generationTool="lockstep-fmi tests (hand-written)"
  variableNamingConvention="structured">
  <CoSimulation
    modelIdentifier="Feedthrough"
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
    <Category name="logStatusError" description="Calls that return Error"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Float64 name="Float64_fixed_parameter" valueReference="1" causality="parameter" variability="fixed" initial="exact" start="0"/>
    <Float64 name="Float64_tunable_parameter" valueReference="2" causality="parameter" variability="tunable" initial="exact" start="0"/>
    <Float64 name="Float64_continuous_input" valueReference="3" causality="input" variability="continuous" start="0"/>
    <Float64 name="Float64_continuous_output" valueReference="4" causality="output" variability="continuous" initial="calculated"/>
    <Int32 name="Int32_input" valueReference="5" causality="input" variability="discrete" start="0"/>
    <Int32 name="Int32_output" valueReference="6" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="Boolean_input" valueReference="7" causality="input" variability="discrete" start="false"/>
    <Boolean name="Boolean_output" valueReference="8" causality="output" variability="discrete" initial="calculated"/>
    <Int64 name="Int64_input" valueReference="9" causality="input" variability="discrete" start="0"/>
    <Int64 name="Int64_output" valueReference="10" causality="output" variability="discrete" initial="calculated"/>
    <!-- no variability attribute: the default for a UInt64 is discrete -->
    <UInt64 name="UInt64_input" valueReference="11" causality="input" start="0"/>
    <UInt64 name="UInt64_output" valueReference="12" causality="output" variability="discrete" initial="calculated"/>
    <Float32 name="Float32_continuous_input" valueReference="13" causality="input" variability="continuous" start="0"/>
    <String name="String_input" valueReference="14" causality="input" variability="discrete">
      <Start value=""/>
    </String>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4" dependencies="3" dependenciesKind="dependent"/>
    <Output valueReference="6" dependencies="5" dependenciesKind="dependent"/>
    <Output valueReference="8" dependencies="7" dependenciesKind="dependent"/>
    <Output valueReference="10" dependencies="9" dependenciesKind="dependent"/>
    <Output valueReference="12" dependencies="11" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="4" dependencies="3" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="6" dependencies="5" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="8" dependencies="7" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="10" dependencies="9" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="12" dependencies="11" dependenciesKind="dependent"/>
  </ModelStructure>
</fmiModelDescription>
