<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the @...@ fields (the source list and the model structure). -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="UETrajectory"
  guid="@INSTANTIATION_TOKEN@"
  description="The UE's true position played from a time table t,x,y,z: rows exactly, linear between them"
  generationTool="ris-predictive-control fmu_src (CMake)"
  version="@PROJECT_VERSION@"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="UETrajectory"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false">
    <SourceFiles>
@SOURCE_FILES@
    </SourceFiles>
  </CoSimulation>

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
    <!-- 1 --> <ScalarVariable name="lead" valueReference="1" description="Look-ahead: p is the table's position at time + lead" causality="parameter" variability="fixed" initial="exact"><Real unit="s" min="0" start="0"/></ScalarVariable>
    <!-- 2 --> <ScalarVariable name="trajectory_file" valueReference="2" description="Trajectory table t,x,y,z (s, m); empty: the shipped resources/trajectory.csv (UE1, realization 0)" causality="parameter" variability="fixed" initial="exact"><String start=""/></ScalarVariable>
    <!-- 3 --> <ScalarVariable name="p[1]" valueReference="3" description="True UE position at time + lead, x" causality="output" variability="continuous" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 4 --> <ScalarVariable name="p[2]" valueReference="4" description="True UE position at time + lead, y" causality="output" variability="continuous" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 5 --> <ScalarVariable name="p[3]" valueReference="5" description="True UE position at time + lead, z" causality="output" variability="continuous" initial="calculated"><Real unit="m"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
@OUTPUT_UNKNOWNS@
    </Outputs>
    <InitialUnknowns>
@INITIAL_UNKNOWNS@
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
