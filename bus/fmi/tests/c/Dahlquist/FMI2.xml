<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of Dahlquist, FMI 2.0 (bus/fmi/tests/c/models.c with
     -DFMI_VERSION=2 -DMODEL_DAHLQUIST): der(x) = -k x, forward Euler with a fixed internal
     step of 1e-3 s. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Dahlquist"
  description="Dahlquist test equation (lockstep-fmi test FMU)"
  guid="{21BAF27C-890B-4B94-B5D5-2DEF5C0D39D3}"
  generationTool="lockstep-fmi tests (hand-written)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="Dahlquist"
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
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.1"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="x" valueReference="1" causality="output" variability="continuous" initial="exact" description="The only state">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="der(x)" valueReference="2" causality="local" variability="continuous" initial="calculated">
      <Real derivative="2"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="k" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="The decay rate">
      <Real start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="3"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
