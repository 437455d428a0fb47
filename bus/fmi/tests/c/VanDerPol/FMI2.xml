<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of VanDerPol, FMI 2.0 (bus/fmi/tests/c/models.c with
     -DFMI_VERSION=2 -DMODEL_VANDERPOL): der(x0) = x1, der(x1) = mu (1 - x0^2) x1 - x0 + u,
     forward Euler with a fixed internal step of 1e-3 s. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="VanDerPol"
  description="Van der Pol oscillator (lockstep-fmi test FMU)"
  guid="{E726F194-EE76-4C10-A3EE-C0AB495A86CE}"
  generationTool="lockstep-fmi tests (hand-written)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="VanDerPol"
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
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="x0" valueReference="1" causality="output" variability="continuous" initial="exact" description="The first state">
      <Real start="2"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="der(x0)" valueReference="2" causality="local" variability="continuous" initial="calculated">
      <Real derivative="2"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="x1" valueReference="3" causality="output" variability="continuous" initial="exact" description="The second state">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="der(x1)" valueReference="4" causality="local" variability="continuous" initial="calculated">
      <Real derivative="4"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="mu" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Damping">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="u" valueReference="6" causality="input" variability="continuous" description="Added to der(x1)">
      <Real start="0"/>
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
