<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the @...@ fields (the 900 V[m,n] variables and the source list). -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="RISChannel"
  guid="@INSTANTIATION_TOKEN@"
  description="RIS plant: control delay line and BS-RIS-UE backscatter power (coherent or paper model, ideal or varactor reflection) with the ideal benchmark"
  generationTool="ris-predictive-control fmu_src (CMake)"
  version="@PROJECT_VERSION@"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="RISChannel"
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
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="dB"/>
    <Unit name="dBm"/>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Configuration and the end of a run of rejected inputs"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 --> <ScalarVariable name="power" valueReference="3" description="Power model" causality="parameter" variability="fixed" initial="exact"><Integer min="1" max="2" start="1"/></ScalarVariable>
    <!-- 2 --> <ScalarVariable name="reflection" valueReference="8" description="Reflection model" causality="parameter" variability="fixed" initial="exact"><Integer min="1" max="2" start="1"/></ScalarVariable>
    <!-- 3 --> <ScalarVariable name="p_tx" valueReference="1" description="BS transmit power" causality="parameter" variability="fixed" initial="exact"><Real unit="W" min="0" start="50"/></ScalarVariable>
    <!-- 4 --> <ScalarVariable name="q" valueReference="2" description="BS pattern exponent: G_t = cos^q(theta_tx) / int_0^(pi/2) cos^q" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" start="100"/></ScalarVariable>
    <!-- 5 --> <ScalarVariable name="t_d" valueReference="9" description="Control delay: the setting computed at t takes effect at t + t_d" causality="parameter" variability="fixed" initial="exact"><Real unit="s" min="0" start="0.02"/></ScalarVariable>
    <!-- 6 --> <ScalarVariable name="M" valueReference="4" description="RIS rows (fixed to @FMI2_M@ in FMI 2: V[m,n] are static variables)" causality="parameter" variability="fixed" initial="exact"><Integer min="@FMI2_M@" max="@FMI2_M@" start="@FMI2_M@"/></ScalarVariable>
    <!-- 7 --> <ScalarVariable name="N" valueReference="5" description="RIS columns (fixed to @FMI2_N@ in FMI 2: V[m,n] are static variables)" causality="parameter" variability="fixed" initial="exact"><Integer min="@FMI2_N@" max="@FMI2_N@" start="@FMI2_N@"/></ScalarVariable>
    <!-- 8 --> <ScalarVariable name="f" valueReference="6" description="Carrier frequency" causality="parameter" variability="fixed" initial="exact"><Real unit="Hz" min="0" start="3500000000"/></ScalarVariable>
    <!-- 9 --> <ScalarVariable name="lut_file" valueReference="7" description="Phase-to-voltage LUT file for the ideal benchmark under varactor reflection; empty: the shipped resources/lut.csv" causality="parameter" variability="fixed" initial="exact"><String start=""/></ScalarVariable>
    <!-- 10 --> <ScalarVariable name="r_tx[1]" valueReference="10" description="BS position, x" causality="parameter" variability="fixed" initial="exact"><Real unit="m" start="100"/></ScalarVariable>
    <!-- 11 --> <ScalarVariable name="r_tx[2]" valueReference="11" description="BS position, y" causality="parameter" variability="fixed" initial="exact"><Real unit="m" start="-100"/></ScalarVariable>
    <!-- 12 --> <ScalarVariable name="r_tx[3]" valueReference="12" description="BS position, z" causality="parameter" variability="fixed" initial="exact"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 13 --> <ScalarVariable name="ris_normal[1]" valueReference="13" description="RIS broadside unit vector, x" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="1"/></ScalarVariable>
    <!-- 14 --> <ScalarVariable name="ris_normal[2]" valueReference="14" description="RIS broadside unit vector, y" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 15 --> <ScalarVariable name="ris_normal[3]" valueReference="15" description="RIS broadside unit vector, z" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 16 --> <ScalarVariable name="ris_axis_m[1]" valueReference="16" description="Unit vector along the row index m, x" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 17 --> <ScalarVariable name="ris_axis_m[2]" valueReference="17" description="Unit vector along the row index m, y" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="1"/></ScalarVariable>
    <!-- 18 --> <ScalarVariable name="ris_axis_m[3]" valueReference="18" description="Unit vector along the row index m, z" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 19 --> <ScalarVariable name="ris_axis_n[1]" valueReference="19" description="Unit vector along the column index n, x" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 20 --> <ScalarVariable name="ris_axis_n[2]" valueReference="20" description="Unit vector along the column index n, y" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 21 --> <ScalarVariable name="ris_axis_n[3]" valueReference="21" description="Unit vector along the column index n, z" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="1"/></ScalarVariable>
    <!-- 22 --> <ScalarVariable name="p[1]" valueReference="22" description="True UE position, x" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 23 --> <ScalarVariable name="p[2]" valueReference="23" description="True UE position, y" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 24 --> <ScalarVariable name="p[3]" valueReference="24" description="True UE position, z" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 25 --> <ScalarVariable name="r_hat[1]" valueReference="25" description="Position the setting V was computed for (used by ideal reflection only), x" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 26 --> <ScalarVariable name="r_hat[2]" valueReference="26" description="Position the setting V was computed for (used by ideal reflection only), y" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 27 --> <ScalarVariable name="r_hat[3]" valueReference="27" description="Position the setting V was computed for (used by ideal reflection only), z" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 28 --> <ScalarVariable name="P_r" valueReference="28" description="Received power at p for the setting in effect after the delay line" causality="output" variability="discrete" initial="calculated"><Real unit="dBm"/></ScalarVariable>
    <!-- 29 --> <ScalarVariable name="P_ideal" valueReference="29" description="Ideal benchmark: the received power at p with the beam computed for p, no delay" causality="output" variability="discrete" initial="calculated"><Real unit="dBm"/></ScalarVariable>
    <!-- 30 --> <ScalarVariable name="loss" valueReference="30" description="P_ideal - P_r" causality="output" variability="discrete" initial="calculated"><Real unit="dB"/></ScalarVariable>
    <!-- 31 --> <ScalarVariable name="valid" valueReference="31" description="True when the outputs come from the inputs as set (false: an input rejected, or no position p set yet)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 32 .. 931 -->
@V_VARIABLES@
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
