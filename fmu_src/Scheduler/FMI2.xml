<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the @...@ fields (the source list and the model structure). -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Scheduler"
  guid="@INSTANTIATION_TOKEN@"
  description="Round-robin TDMA schedule of the BS: the true position of the UE served at t, chosen from K UEs' positions"
  generationTool="ris-predictive-control fmu_src (CMake)"
  version="@PROJECT_VERSION@"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="Scheduler"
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
    <Category name="logEvents" description="Configuration"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 --> <ScalarVariable name="K" valueReference="1" description="Number of UEs served in turn (their positions are the inputs p1 .. pK)" causality="parameter" variability="fixed" initial="exact"><Integer min="1" max="4" start="1"/></ScalarVariable>
    <!-- 2 --> <ScalarVariable name="slot" valueReference="2" description="Slot length: UE k+1 is served in slot k mod K (slot k: floor(t / slot + 1e-9))" causality="parameter" variability="fixed" initial="exact"><Real unit="s" min="0" start="0.01"/></ScalarVariable>
    <!-- 3 --> <ScalarVariable name="lag" valueReference="3" description="Age of the inputs: p1 .. pK are the positions at time - lag, so the UE served then is chosen (a master sets it to undo its connection delay)" causality="parameter" variability="fixed" initial="exact"><Real unit="s" min="0" start="0"/></ScalarVariable>
    <!-- 4 --> <ScalarVariable name="p1[1]" valueReference="4" description="True position of UE 1, x" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 5 --> <ScalarVariable name="p1[2]" valueReference="5" description="True position of UE 1, y" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 6 --> <ScalarVariable name="p1[3]" valueReference="6" description="True position of UE 1, z" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 7 --> <ScalarVariable name="p2[1]" valueReference="7" description="True position of UE 2, x (ignored for K &lt; 2)" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 8 --> <ScalarVariable name="p2[2]" valueReference="8" description="True position of UE 2, y (ignored for K &lt; 2)" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 9 --> <ScalarVariable name="p2[3]" valueReference="9" description="True position of UE 2, z (ignored for K &lt; 2)" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 10 --> <ScalarVariable name="p3[1]" valueReference="10" description="True position of UE 3, x (ignored for K &lt; 3)" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 11 --> <ScalarVariable name="p3[2]" valueReference="11" description="True position of UE 3, y (ignored for K &lt; 3)" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 12 --> <ScalarVariable name="p3[3]" valueReference="12" description="True position of UE 3, z (ignored for K &lt; 3)" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 13 --> <ScalarVariable name="p4[1]" valueReference="13" description="True position of UE 4, x (ignored for K &lt; 4)" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 14 --> <ScalarVariable name="p4[2]" valueReference="14" description="True position of UE 4, y (ignored for K &lt; 4)" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 15 --> <ScalarVariable name="p4[3]" valueReference="15" description="True position of UE 4, z (ignored for K &lt; 4)" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 16 --> <ScalarVariable name="p[1]" valueReference="16" description="True position of the served UE, x" causality="output" variability="continuous" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 17 --> <ScalarVariable name="p[2]" valueReference="17" description="True position of the served UE, y" causality="output" variability="continuous" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 18 --> <ScalarVariable name="p[3]" valueReference="18" description="True position of the served UE, z" causality="output" variability="continuous" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 19 --> <ScalarVariable name="ue" valueReference="19" description="The served UE, 1..K (with a lead: the one served lead later)" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <!-- 21 --> <ScalarVariable name="lead" valueReference="20" description="ue is the UE served at time - lag + lead (the BS names the UE a setting computed now is for); p stays the one served at time - lag" causality="parameter" variability="fixed" initial="exact"><Real unit="s" min="0" start="0"/></ScalarVariable>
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
