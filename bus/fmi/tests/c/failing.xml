<?xml version="1.0" encoding="UTF-8"?>
<!-- The modelDescription.xml of failing.c (see there). -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Failing"
  description="A co-simulation FMU whose fmi2DoStep fails (or crashes) on request"
  guid="{8d3c2f49-failing-fmu-lockstep-fmi}">
  <CoSimulation modelIdentifier="Failing" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="fail_at" valueReference="1" causality="parameter" variability="fixed" initial="exact">
      <Real start="1e300"/>
    </ScalarVariable>
    <ScalarVariable name="fail_status" valueReference="2" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3" min="2" max="4"/>
    </ScalarVariable>
    <ScalarVariable name="crash" valueReference="3" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="4" causality="output" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
