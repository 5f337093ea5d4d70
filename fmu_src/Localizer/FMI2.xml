<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the @...@ fields (the source list and the model structure). -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Localizer"
  guid="@INSTANTIATION_TOKEN@"
  description="Sample-and-hold localizer: a fix of the UE position every T_M with seeded Gaussian noise and dropouts (live), or fixes replayed from a table"
  generationTool="ris-predictive-control fmu_src (CMake)"
  version="@PROJECT_VERSION@"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="Localizer"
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
    <Unit name="1"/>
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
    <!-- 1 --> <ScalarVariable name="mode" valueReference="1" description="Where the fixes come from: 1 live, 2 replay" causality="parameter" variability="fixed" initial="exact"><Integer min="1" max="2" start="1"/></ScalarVariable>
    <!-- 2 --> <ScalarVariable name="T_M" valueReference="2" description="Nominal localizer period: fix q is due at start time + round-half-even(q T_M / T) T" causality="parameter" variability="fixed" initial="exact"><Real unit="s" min="0" start="0.1"/></ScalarVariable>
    <!-- 3 --> <ScalarVariable name="T" valueReference="3" description="Step grid the fix times lie on (the co-simulation step), at most T_M" causality="parameter" variability="fixed" initial="exact"><Real unit="s" min="0" start="0.001"/></ScalarVariable>
    <!-- 4 --> <ScalarVariable name="sigma_n" valueReference="4" description="Standard deviation of the fixes' Gaussian noise per axis" causality="parameter" variability="fixed" initial="exact"><Real unit="m" min="0" start="0"/></ScalarVariable>
    <!-- 5 --> <ScalarVariable name="seed" valueReference="5" description="Seed of the noise and dropout streams (counter-based: fix q's draws depend on seed and q only)" causality="parameter" variability="fixed" initial="exact"><Integer min="0" start="0"/></ScalarVariable>
    <!-- 6 --> <ScalarVariable name="dropout" valueReference="6" description="Probability that a fix after the first is lost, at least 0 and below 1" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" max="1" start="0"/></ScalarVariable>
    <!-- 7 --> <ScalarVariable name="lag" valueReference="7" description="Age of the input: p is the true position at time - lag (a master sets it to undo its connection delay)" causality="parameter" variability="fixed" initial="exact"><Real unit="s" min="0" start="0"/></ScalarVariable>
    <!-- 8 --> <ScalarVariable name="fix_file" valueReference="8" description="Replay: table t,x,y,z (s, m) of the fixes" causality="parameter" variability="fixed" initial="exact"><String start=""/></ScalarVariable>
    <!-- 9 --> <ScalarVariable name="p[1]" valueReference="9" description="True UE position, x" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 10 --> <ScalarVariable name="p[2]" valueReference="10" description="True UE position, y" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 11 --> <ScalarVariable name="p[3]" valueReference="11" description="True UE position, z" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 12 --> <ScalarVariable name="y[1]" valueReference="12" description="Held fix, x" causality="output" variability="discrete" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 13 --> <ScalarVariable name="y[2]" valueReference="13" description="Held fix, y" causality="output" variability="discrete" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 14 --> <ScalarVariable name="y[3]" valueReference="14" description="Held fix, z" causality="output" variability="discrete" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 15 --> <ScalarVariable name="y_time" valueReference="15" description="Time stamp of the held fix" causality="output" variability="discrete" initial="calculated"><Real unit="s"/></ScalarVariable>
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
