<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of Dahlquist, FMI 3.0 (bus/fmi/tests/c/models.c with
     -DFMI_VERSION=3 -DMODEL_DAHLQUIST): der(x) = -k x, forward Euler with a fixed internal
     step of 1e-3 s. -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="Dahlquist"
  description="Dahlquist test equation (lockstep-fmi test FMU)"
  instantiationToken="{21BAF27C-890B-4B94-B5D5-2DEF5C0D39D3}"
  generationTool="lockstep-fmi tests (hand-written)"
  variableNamingConvention="structured">
  <CoSimulation
    modelIdentifier="Dahlquist"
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
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Float64 name="x" valueReference="1" causality="output" variability="continuous" initial="exact" start="1" description="The only state"/>
    <Float64 name="der(x)" valueReference="2" causality="local" variability="continuous" initial="calculated" derivative="1"/>
    <Float64 name="k" valueReference="3" causality="parameter" variability="fixed" initial="exact" start="1" description="The decay rate"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <ContinuousStateDerivative valueReference="2"/>
    <InitialUnknown valueReference="2"/>
  </ModelStructure>
</fmiModelDescription>
