<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the @...@ fields. -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="Localizer"
  instantiationToken="@INSTANTIATION_TOKEN@"
  description="Sample-and-hold localizer: a fix of the UE position every T_M with seeded Gaussian noise and dropouts (live), or fixes replayed from a table"
  generationTool="ris-predictive-control fmu_src (CMake)"
  version="@PROJECT_VERSION@">

  <CoSimulation
    modelIdentifier="Localizer"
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
    <Unit name="1"/>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <EnumerationType name="Mode" description="Where the fixes come from">
      <Item name="live" value="1" description="sampled from the input p every T_M, with noise and dropouts"/>
      <Item name="replay" value="2" description="the rows of fix_file"/>
    </EnumerationType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Configuration"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.001"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Enumeration name="mode" valueReference="1" declaredType="Mode" causality="parameter" variability="fixed" start="1" description="Where the fixes come from: 1 live, 2 replay"/>
    <Float64 name="T_M" valueReference="2" causality="parameter" variability="fixed" unit="s" min="0" start="0.1" description="Nominal localizer period: fix q is due at start time + round-half-even(q T_M / T) T"/>
    <Float64 name="T" valueReference="3" causality="parameter" variability="fixed" unit="s" min="0" start="0.001" description="Step grid the fix times lie on (the co-simulation step), at most T_M"/>
    <Float64 name="sigma_n" valueReference="4" causality="parameter" variability="fixed" unit="m" min="0" start="0" description="Standard deviation of the fixes' Gaussian noise per axis"/>
    <UInt64 name="seed" valueReference="5" causality="parameter" variability="fixed" start="0" description="Seed of the noise and dropout streams (counter-based: fix q's draws depend on seed and q only)"/>
    <Float64 name="dropout" valueReference="6" causality="parameter" variability="fixed" unit="1" min="0" max="1" start="0" description="Probability that a fix after the first is lost, at least 0 and below 1"/>
    <Float64 name="lag" valueReference="7" causality="parameter" variability="fixed" unit="s" min="0" start="0" description="Age of the input: p is the true position at time - lag (a master sets it to undo its connection delay)"/>
    <String name="fix_file" valueReference="8" causality="parameter" variability="fixed" description="Replay: table t,x,y,z (s, m) of the fixes">
      <Start value=""/>
    </String>
    <Float64 name="p" valueReference="9" causality="input" variability="continuous" unit="m" start="0 0 0" description="True UE position">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="y" valueReference="12" causality="output" variability="discrete" initial="calculated" unit="m" description="Held fix">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="y_time" valueReference="15" causality="output" variability="discrete" initial="calculated" unit="s" description="Time stamp of the held fix"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="12" dependencies="9"/>
    <Output valueReference="15" dependencies="9"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="15"/>
  </ModelStructure>

</fmiModelDescription>
