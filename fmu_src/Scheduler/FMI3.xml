<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the @...@ fields. -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="Scheduler"
  instantiationToken="@INSTANTIATION_TOKEN@"
  description="Round-robin TDMA schedule of the BS: the true position of the UE served at t, chosen from K UEs' positions"
  generationTool="ris-predictive-control fmu_src (CMake)"
  version="@PROJECT_VERSION@">

  <CoSimulation
    modelIdentifier="Scheduler"
    needsExecutionTool="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    providesDirectionalDerivatives="false"
    providesAdjointDerivatives="false"
    providesPerElementDependencies="false"
    canHandleVariableCommunicationStepSize="true"
    maxOutputDerivativeOrder="0"
    providesIntermediateUpdate="false"
    canReturnEarlyAfterIntermediateUpdate="false"
    hasEventMode="false"
    providesEvaluateDiscreteStates="false"/>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Configuration"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.001"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Int64 name="K" valueReference="1" causality="parameter" variability="fixed" min="1" max="4" start="1" description="Number of UEs served in turn (their positions are the inputs p1 .. pK)"/>
    <Float64 name="slot" valueReference="2" causality="parameter" variability="fixed" unit="s" min="0" start="0.01" description="Slot length: UE k+1 is served in slot k mod K (slot k: floor(t / slot + 1e-9))"/>
    <Float64 name="lag" valueReference="3" causality="parameter" variability="fixed" unit="s" min="0" start="0" description="Age of the inputs: p1 .. pK are the positions at time - lag, so the UE served then is chosen (a master sets it to undo its connection delay)"/>
    <Float64 name="p1" valueReference="4" causality="input" variability="continuous" unit="m" start="0 0 0" description="True position of UE 1">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="p2" valueReference="7" causality="input" variability="continuous" unit="m" start="0 0 0" description="True position of UE 2 (ignored for K &lt; 2)">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="p3" valueReference="10" causality="input" variability="continuous" unit="m" start="0 0 0" description="True position of UE 3 (ignored for K &lt; 3)">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="p4" valueReference="13" causality="input" variability="continuous" unit="m" start="0 0 0" description="True position of UE 4 (ignored for K &lt; 4)">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="p" valueReference="16" causality="output" variability="continuous" initial="calculated" unit="m" description="True position of the served UE">
      <Dimension start="3"/>
    </Float64>
    <Int64 name="ue" valueReference="19" causality="output" variability="discrete" initial="calculated" description="The served UE, 1..K (with a lead: the one served lead later)"/>
    <Float64 name="lead" valueReference="20" causality="parameter" variability="fixed" unit="s" min="0" start="0" description="ue is the UE served at time - lag + lead (the BS names the UE a setting computed now is for); p stays the one served at time - lag"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="16" dependencies="4 7 10 13"/>
    <Output valueReference="19"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="19"/>
  </ModelStructure>

</fmiModelDescription>
