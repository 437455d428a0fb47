<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of VanDerPol, FMI 3.0 (bus/fmi/tests/c/models.c with
     -DFMI_VERSION=3 -DMODEL_VANDERPOL): der(x0) = x1, der(x1) = mu (1 - x0^2) x1 - x0 + u,
     forward Euler with a fixed internal step of 1e-3 s. -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="VanDerPol"
  description="Van der Pol oscillator (lockstep-fmi test FMU)"
  instantiationToken="{E726F194-EE76-4C10-A3EE-C0AB495A86CE}"
  generationTool="lockstep-fmi tests (hand-written)"
  variableNamingConvention="structured">
  <CoSimulation
    modelIdentifier="VanDerPol"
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
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Float64 name="x0" valueReference="1" causality="output" variability="continuous" initial="exact" start="2" description="The first state"/>
    <Float64 name="der(x0)" valueReference="2" causality="local" variability="continuous" initial="calculated" derivative="1"/>
    <Float64 name="x1" valueReference="3" causality="output" variability="continuous" initial="exact" start="0" description="The second state"/>
    <Float64 name="der(x1)" valueReference="4" causality="local" variability="continuous" initial="calculated" derivative="3"/>
    <Float64 name="mu" valueReference="5" causality="parameter" variability="fixed" initial="exact" start="1" description="Damping"/>
    <Float64 name="u" valueReference="6" causality="input" variability="continuous" start="0" description="Added to der(x1)"/>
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
