<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the @...@ fields. -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="RISController"
  instantiationToken="@INSTANTIATION_TOKEN@"
  description="Predictive RIS beamforming controller: observer (naive / OPS / OPA) or Kalman filter (CV / CA / IMM / adaptive bank), predictor, beamformer and phase-to-voltage LUT"
  generationTool="ris-predictive-control fmu_src (CMake)"
  version="@PROJECT_VERSION@">

  <CoSimulation
    modelIdentifier="RISController"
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
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m/s3"><BaseUnit m="1" s="-3"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <EnumerationType name="Mode" description="Observer-predictor mode">
      <Item name="naive" value="1" description="hold the newest fix"/>
      <Item name="ops" value="2" description="two-point velocity (OPS)"/>
      <Item name="opa" value="3" description="three-point velocity and acceleration (OPA)"/>
      <Item name="kf-cv" value="4" description="Kalman filter, constant velocity"/>
      <Item name="kf-ca" value="5" description="Kalman filter, constant acceleration"/>
      <Item name="imm" value="6" description="interacting multiple model of kf-cv and kf-ca"/>
      <Item name="adaptive" value="7" description="bank of CV and CA filters weighted by their likelihood"/>
    </EnumerationType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Configuration and every new fix"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Enumeration name="mode" valueReference="1" declaredType="Mode" causality="parameter" variability="fixed" start="3" description="Observer-predictor mode"/>
    <Float64 name="t_d_hat" valueReference="2" causality="parameter" variability="tunable" unit="s" min="0" start="0.02" description="Estimated control delay added to the look-ahead"/>
    <Float64 name="T_M" valueReference="3" causality="parameter" variability="fixed" unit="s" min="0" start="0.1" description="Nominal localizer period"/>
    <UInt64 name="M" valueReference="4" causality="structuralParameter" variability="fixed" min="1" max="4096" start="30" description="RIS rows (index m, along ris_axis_m)"/>
    <UInt64 name="N" valueReference="5" causality="structuralParameter" variability="fixed" min="1" max="4096" start="30" description="RIS columns (index n, along ris_axis_n)"/>
    <Float64 name="f" valueReference="6" causality="parameter" variability="fixed" unit="Hz" min="0" start="3500000000" description="Carrier frequency"/>
    <String name="lut_file" valueReference="7" causality="parameter" variability="fixed" description="Phase-to-voltage LUT file; empty: the shipped resources/lut.csv">
      <Start value=""/>
    </String>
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
    <Float64 name="horizon" valueReference="34" causality="parameter" variability="tunable" unit="s" min="0" start="1" description="Largest look-ahead the predictor extrapolates; beyond it the setting is held and valid = false"/>
    <Float64 name="outlier_gate" valueReference="35" causality="parameter" variability="tunable" unit="m" min="0" start="10000" description="A fix farther than this from its prediction is rejected (0: no gate)"/>
    <Float64 name="sigma_n" valueReference="40" causality="parameter" variability="fixed" unit="m" min="0" start="0" description="Localizer noise standard deviation the Kalman modes assume (R = max(sigma_n, r_floor)^2); also scales r_hat_std of every mode"/>
    <Float64 name="q_scale" valueReference="41" causality="parameter" variability="fixed" unit="1" min="0" start="1" description="Kalman modes: multiplies every process-noise density"/>
    <Float64 name="a_ref" valueReference="42" causality="parameter" variability="fixed" unit="m/s2" min="0" start="6" description="Kalman CV reference acceleration: white-noise acceleration density q_scale a_ref^2 T_M"/>
    <Float64 name="j_ref" valueReference="43" causality="parameter" variability="fixed" unit="m/s3" min="0" start="20" description="Kalman CA reference jerk: white-noise jerk density q_scale j_ref^2 T_M"/>
    <Float64 name="v_prior" valueReference="44" causality="parameter" variability="fixed" unit="m/s" min="0" start="10" description="Kalman modes: prior standard deviation of the velocity at the first fix (naive: the speed its r_hat_std assumes)"/>
    <Float64 name="a_prior" valueReference="45" causality="parameter" variability="fixed" unit="m/s2" min="0" start="3" description="Kalman CA filters: prior standard deviation of the acceleration at the first fix"/>
    <Float64 name="r_floor" valueReference="46" causality="parameter" variability="fixed" unit="m" start="0.001" description="Kalman modes: floor of the measurement-noise standard deviation"/>
    <Float64 name="imm_stay" valueReference="47" causality="parameter" variability="fixed" unit="1" start="0.95" description="imm: probability of keeping the motion model from one fix to the next, in (0, 1)"/>
    <Float64 name="forget" valueReference="48" causality="parameter" variability="fixed" unit="1" min="0" max="1" start="0.9" description="adaptive: weight of the older log-likelihoods per fix, in [0, 1]"/>
    <Float64 name="anchor" valueReference="49" causality="parameter" variability="fixed" unit="1" min="0" max="1" start="0.8" description="adaptive: prior weight of the two default filters (kf-cv, kf-ca) together, in [0, 1]"/>
    <Float64 name="anchor_cv" valueReference="50" causality="parameter" variability="fixed" unit="1" min="0" max="1" start="0.85" description="adaptive: kf-cv's share of anchor, in [0, 1]"/>
    <Float64 name="cv_ladder" valueReference="51" causality="parameter" variability="fixed" unit="m/s2" min="0" start="0.2 0.6 2 6 20" description="adaptive: reference accelerations of the bank's CV filters">
      <Dimension start="5"/>
    </Float64>
    <Float64 name="ca_ladder" valueReference="56" causality="parameter" variability="fixed" unit="m/s3" min="0" start="2 6 20 60 200" description="adaptive: reference jerks of the bank's CA filters">
      <Dimension start="5"/>
    </Float64>
    <UInt64 name="K" valueReference="60" causality="structuralParameter" variability="fixed" min="1" max="16" start="1" description="Number of UEs served in TDMA (the rows of y, y_time)"/>
    <Float64 name="slot" valueReference="61" causality="parameter" variability="tunable" unit="s" min="0" start="0.01" description="Slot length of the built-in round-robin schedule (UE k+1 in slot k mod K)"/>
    <Boolean name="switch_ahead" valueReference="62" causality="parameter" variability="tunable" start="true" description="true: the setting computed at t is for the UE scheduled at t + t_d_hat (ready when its slot starts); false: for the UE scheduled at t"/>
    <Float64 name="y" valueReference="1000" causality="input" variability="discrete" unit="m" start="0 0 0" description="Latest localizer fix of each UE, row k-1 for UE k (a UE is screened once its row or y_time was set; start values for K = 1)">
      <Dimension valueReference="60"/>
      <Dimension start="3"/>
    </Float64>
    <Float64 name="y_time" valueReference="1050" causality="input" variability="discrete" unit="s" start="0" description="Time stamps of the fixes y; a change marks a new fix (start value for K = 1)">
      <Dimension valueReference="60"/>
    </Float64>
    <Int64 name="ue" valueReference="63" causality="input" variability="discrete" start="0" description="The UE (1..K) the setting computed now is for, named by a master that schedules the UEs itself; 0: the built-in round-robin schedule decides"/>
    <Float64 name="V" valueReference="100" causality="output" variability="discrete" initial="calculated" unit="V" description="Varactor voltages, row-major: V[m, n] for the cell (m, n)">
      <Dimension valueReference="4"/>
      <Dimension valueReference="5"/>
    </Float64>
    <Float64 name="r_hat" valueReference="25" causality="output" variability="discrete" initial="calculated" unit="m" description="Predicted UE position">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="v_hat" valueReference="28" causality="output" variability="discrete" initial="calculated" unit="m/s" description="Velocity estimate">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="a_hat" valueReference="31" causality="output" variability="discrete" initial="calculated" unit="m/s2" description="Acceleration estimate">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="T_A" valueReference="9" causality="output" variability="discrete" initial="calculated" unit="s" description="Look-ahead used: min((time - t_q) + t_d_hat, horizon), t_q the time stamp of the newest accepted fix"/>
    <Float64 name="r_hat_std" valueReference="37" causality="output" variability="discrete" initial="calculated" unit="m" description="Standard deviation of the predicted position per axis: Kalman modes from the filter covariance (with the process noise over T_A); OPS / OPA sigma_n times the noise gain; naive sqrt(sigma_n^2 + (v_prior T_A)^2)">
      <Dimension start="3"/>
    </Float64>
    <Boolean name="valid" valueReference="36" causality="output" variability="discrete" initial="calculated" description="True when the outputs are the prediction from the inputs as set (false: a rejected fix, no fix yet, or the look-ahead capped at horizon)"/>
    <Int64 name="ue_served" valueReference="64" causality="output" variability="discrete" initial="calculated" description="The UE the outputs are for"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="100" dependencies="1000 1050 63"/>
    <Output valueReference="25" dependencies="1000 1050 63"/>
    <Output valueReference="28" dependencies="1000 1050 63"/>
    <Output valueReference="31" dependencies="1000 1050 63"/>
    <Output valueReference="9" dependencies="1000 1050 63"/>
    <Output valueReference="36" dependencies="1000 1050 63"/>
    <Output valueReference="37" dependencies="1000 1050 63"/>
    <Output valueReference="64" dependencies="1000 1050 63"/>
    <InitialUnknown valueReference="100"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="36"/>
    <InitialUnknown valueReference="37"/>
    <InitialUnknown valueReference="64"/>
  </ModelStructure>

</fmiModelDescription>
