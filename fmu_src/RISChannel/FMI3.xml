<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the @...@ fields. -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="RISChannel"
  instantiationToken="@INSTANTIATION_TOKEN@"
  description="RIS plant: control delay line and BS-RIS-UE backscatter power (coherent or paper model, ideal or varactor reflection) with the ideal benchmark"
  generationTool="ris-predictive-control fmu_src (CMake)"
  version="@PROJECT_VERSION@">

  <CoSimulation
    modelIdentifier="RISChannel"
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
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="dB"/>
    <Unit name="dBm"/>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <EnumerationType name="PowerModel" description="Received-power model">
      <Item name="coherent" value="1" description="bistatic radar equation, cell fields added before squaring"/>
      <Item name="paper" value="2" description="eq. (Pr) of the paper as printed"/>
    </EnumerationType>
    <EnumerationType name="ReflectionModel" description="Cell reflection model">
      <Item name="ideal" value="1" description="|Gamma| = 1 at the exact phase for r_hat"/>
      <Item name="varactor" value="2" description="Gamma(V) of the cell model for the applied voltages"/>
    </EnumerationType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Configuration and the end of a run of rejected inputs"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Float64 name="p_tx" valueReference="1" causality="parameter" variability="fixed" unit="W" min="0" start="50" description="BS transmit power"/>
    <Float64 name="q" valueReference="2" causality="parameter" variability="fixed" unit="1" min="0" start="100" description="BS pattern exponent: G_t = cos^q(theta_tx) / int_0^(pi/2) cos^q"/>
    <Enumeration name="power" valueReference="3" declaredType="PowerModel" causality="parameter" variability="fixed" start="1" description="Power model"/>
    <UInt64 name="M" valueReference="4" causality="structuralParameter" variability="fixed" min="1" max="4096" start="30" description="RIS rows (index m, along ris_axis_m)"/>
    <UInt64 name="N" valueReference="5" causality="structuralParameter" variability="fixed" min="1" max="4096" start="30" description="RIS columns (index n, along ris_axis_n)"/>
    <Float64 name="f" valueReference="6" causality="parameter" variability="fixed" unit="Hz" min="0" start="3500000000" description="Carrier frequency"/>
    <String name="lut_file" valueReference="7" causality="parameter" variability="fixed" description="Phase-to-voltage LUT file for the ideal benchmark under varactor reflection; empty: the shipped resources/lut.csv">
      <Start value=""/>
    </String>
    <Enumeration name="reflection" valueReference="8" declaredType="ReflectionModel" causality="parameter" variability="fixed" start="1" description="Reflection model"/>
    <Float64 name="t_d" valueReference="9" causality="parameter" variability="fixed" unit="s" min="0" start="0.02" description="Control delay: the setting computed at t takes effect at t + t_d"/>
    <Float64 name="r_tx" valueReference="10" causality="parameter" variability="fixed" unit="m" start="100 -100 0" description="BS position">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="ris_normal" valueReference="13" causality="parameter" variability="fixed" unit="1" start="1 0 0" description="RIS broadside unit vector">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="ris_axis_m" valueReference="16" causality="parameter" variability="fixed" unit="1" start="0 1 0" description="Unit vector along the row index m">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="ris_axis_n" valueReference="19" causality="parameter" variability="fixed" unit="1" start="0 0 1" description="Unit vector along the column index n">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="p" valueReference="22" causality="input" variability="discrete" unit="m" start="0 0 0" description="True UE position">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="r_hat" valueReference="25" causality="input" variability="discrete" unit="m" start="0 0 0" description="Position the setting V was computed for (used by ideal reflection only)">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="V" valueReference="100" causality="input" variability="discrete" unit="V" start="0" description="Varactor voltages, row-major: V[m, n] for the cell (m, n)">
      <Dimension valueReference="4"/>
      <Dimension valueReference="5"/>
    </Float64>
    <Float64 name="P_r" valueReference="28" causality="output" variability="discrete" initial="calculated" unit="dBm" description="Received power at p for the setting in effect after the delay line"/>
    <Float64 name="P_ideal" valueReference="29" causality="output" variability="discrete" initial="calculated" unit="dBm" description="Ideal benchmark: the received power at p with the beam computed for p, no delay"/>
    <Float64 name="loss" valueReference="30" causality="output" variability="discrete" initial="calculated" unit="dB" description="P_ideal - P_r"/>
    <Boolean name="valid" valueReference="31" causality="output" variability="discrete" initial="calculated" description="True when the outputs come from the inputs as set (false: an input rejected, or no position p set yet)"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="28" dependencies="22 25 100"/>
    <Output valueReference="29" dependencies="22 25 100"/>
    <Output valueReference="30" dependencies="22 25 100"/>
    <Output valueReference="31" dependencies="22 25 100"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
  </ModelStructure>

</fmiModelDescription>
