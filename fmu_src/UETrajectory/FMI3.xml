<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the @...@ fields. -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="UETrajectory"
  instantiationToken="@INSTANTIATION_TOKEN@"
  description="The UE's true position played from a time table t,x,y,z: rows exactly, linear between them"
  generationTool="ris-predictive-control fmu_src (CMake)"
  version="@PROJECT_VERSION@">

  <CoSimulation
    modelIdentifier="UETrajectory"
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
    <Category name="logEvents" description="Loading the table"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.001"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Float64 name="lead" valueReference="1" causality="parameter" variability="fixed" unit="s" min="0" start="0" description="Look-ahead: p is the table's position at time + lead"/>
    <String name="trajectory_file" valueReference="2" causality="parameter" variability="fixed" description="Trajectory table t,x,y,z (s, m); empty: the shipped resources/trajectory.csv (UE1, realization 0)">
      <Start value=""/>
    </String>
    <Float64 name="p" valueReference="3" causality="output" variability="continuous" initial="calculated" unit="m" description="True UE position at time + lead">
      <Dimension start="3"/>
    </Float64>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="3" dependencies=""/>
    <InitialUnknown valueReference="3" dependencies=""/>
  </ModelStructure>

</fmiModelDescription>
