<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the @...@ fields (the 900 V[m,n] variables and the source list). -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="RISController"
  guid="@INSTANTIATION_TOKEN@"
  description="Predictive RIS beamforming controller: observer (naive / OPS / OPA) or Kalman filter (CV / CA / IMM / adaptive bank), predictor, beamformer and phase-to-voltage LUT"
  generationTool="ris-predictive-control fmu_src (CMake)"
  version="@PROJECT_VERSION@"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="RISController"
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
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m/s3"><BaseUnit m="1" s="-3"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Configuration and every new fix"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 --> <ScalarVariable name="mode" valueReference="1" description="Observer-predictor mode: 1 naive (hold the newest fix), 2 ops (two-point velocity), 3 opa (three-point velocity and acceleration), 4 kf-cv, 5 kf-ca (Kalman filters, constant velocity / acceleration), 6 imm (interacting multiple model of kf-cv and kf-ca), 7 adaptive (bank of CV and CA filters weighted by their likelihood)" causality="parameter" variability="fixed" initial="exact"><Integer min="1" max="7" start="3"/></ScalarVariable>
    <!-- 2 --> <ScalarVariable name="t_d_hat" valueReference="2" description="Estimated control delay added to the look-ahead" causality="parameter" variability="tunable" initial="exact"><Real unit="s" min="0" start="0.02"/></ScalarVariable>
    <!-- 3 --> <ScalarVariable name="T_M" valueReference="3" description="Nominal localizer period" causality="parameter" variability="fixed" initial="exact"><Real unit="s" min="0" start="0.1"/></ScalarVariable>
    <!-- 4 --> <ScalarVariable name="M" valueReference="4" description="RIS rows (fixed to @FMI2_M@ in FMI 2: V[m,n] are static variables)" causality="parameter" variability="fixed" initial="exact"><Integer min="@FMI2_M@" max="@FMI2_M@" start="@FMI2_M@"/></ScalarVariable>
    <!-- 5 --> <ScalarVariable name="N" valueReference="5" description="RIS columns (fixed to @FMI2_N@ in FMI 2: V[m,n] are static variables)" causality="parameter" variability="fixed" initial="exact"><Integer min="@FMI2_N@" max="@FMI2_N@" start="@FMI2_N@"/></ScalarVariable>
    <!-- 6 --> <ScalarVariable name="f" valueReference="6" description="Carrier frequency" causality="parameter" variability="fixed" initial="exact"><Real unit="Hz" min="0" start="3500000000"/></ScalarVariable>
    <!-- 7 --> <ScalarVariable name="lut_file" valueReference="7" description="Phase-to-voltage LUT file; empty: the shipped resources/lut.csv" causality="parameter" variability="fixed" initial="exact"><String start=""/></ScalarVariable>
    <!-- 8 --> <ScalarVariable name="r_tx[1]" valueReference="10" description="BS position, x" causality="parameter" variability="fixed" initial="exact"><Real unit="m" start="100"/></ScalarVariable>
    <!-- 9 --> <ScalarVariable name="r_tx[2]" valueReference="11" description="BS position, y" causality="parameter" variability="fixed" initial="exact"><Real unit="m" start="-100"/></ScalarVariable>
    <!-- 10 --> <ScalarVariable name="r_tx[3]" valueReference="12" description="BS position, z" causality="parameter" variability="fixed" initial="exact"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 11 --> <ScalarVariable name="ris_normal[1]" valueReference="13" description="RIS broadside unit vector, x" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="1"/></ScalarVariable>
    <!-- 12 --> <ScalarVariable name="ris_normal[2]" valueReference="14" description="RIS broadside unit vector, y" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 13 --> <ScalarVariable name="ris_normal[3]" valueReference="15" description="RIS broadside unit vector, z" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 14 --> <ScalarVariable name="ris_axis_m[1]" valueReference="16" description="Unit vector along the row index m, x" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 15 --> <ScalarVariable name="ris_axis_m[2]" valueReference="17" description="Unit vector along the row index m, y" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="1"/></ScalarVariable>
    <!-- 16 --> <ScalarVariable name="ris_axis_m[3]" valueReference="18" description="Unit vector along the row index m, z" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 17 --> <ScalarVariable name="ris_axis_n[1]" valueReference="19" description="Unit vector along the column index n, x" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 18 --> <ScalarVariable name="ris_axis_n[2]" valueReference="20" description="Unit vector along the column index n, y" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0"/></ScalarVariable>
    <!-- 19 --> <ScalarVariable name="ris_axis_n[3]" valueReference="21" description="Unit vector along the column index n, z" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="1"/></ScalarVariable>
    <!-- 20 --> <ScalarVariable name="horizon" valueReference="34" description="Largest look-ahead the predictor extrapolates; beyond it the setting is held and valid = false" causality="parameter" variability="tunable" initial="exact"><Real unit="s" min="0" start="1"/></ScalarVariable>
    <!-- 21 --> <ScalarVariable name="outlier_gate" valueReference="35" description="A fix farther than this from its prediction is rejected (0: no gate)" causality="parameter" variability="tunable" initial="exact"><Real unit="m" min="0" start="10000"/></ScalarVariable>
    <!-- 22 --> <ScalarVariable name="y[1,1]" valueReference="1000" description="Latest localizer fix of UE 1, x" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 23 --> <ScalarVariable name="y[1,2]" valueReference="1001" description="Latest localizer fix of UE 1, y" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 24 --> <ScalarVariable name="y[1,3]" valueReference="1002" description="Latest localizer fix of UE 1, z" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 25 --> <ScalarVariable name="y[2,1]" valueReference="1003" description="Latest localizer fix of UE 2, x" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 26 --> <ScalarVariable name="y[2,2]" valueReference="1004" description="Latest localizer fix of UE 2, y" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 27 --> <ScalarVariable name="y[2,3]" valueReference="1005" description="Latest localizer fix of UE 2, z" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 28 --> <ScalarVariable name="y[3,1]" valueReference="1006" description="Latest localizer fix of UE 3, x" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 29 --> <ScalarVariable name="y[3,2]" valueReference="1007" description="Latest localizer fix of UE 3, y" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 30 --> <ScalarVariable name="y[3,3]" valueReference="1008" description="Latest localizer fix of UE 3, z" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 31 --> <ScalarVariable name="y[4,1]" valueReference="1009" description="Latest localizer fix of UE 4, x" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 32 --> <ScalarVariable name="y[4,2]" valueReference="1010" description="Latest localizer fix of UE 4, y" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 33 --> <ScalarVariable name="y[4,3]" valueReference="1011" description="Latest localizer fix of UE 4, z" causality="input" variability="discrete"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 34 --> <ScalarVariable name="y_time[1]" valueReference="1050" description="Time stamp of the fix y[1,:] of UE 1; a change marks a new fix (UE 1 is screened once its y or y_time was set)" causality="input" variability="discrete"><Real unit="s" start="0"/></ScalarVariable>
    <!-- 35 --> <ScalarVariable name="y_time[2]" valueReference="1051" description="Time stamp of the fix y[2,:] of UE 2; a change marks a new fix (UE 2 is screened once its y or y_time was set)" causality="input" variability="discrete"><Real unit="s" start="0"/></ScalarVariable>
    <!-- 36 --> <ScalarVariable name="y_time[3]" valueReference="1052" description="Time stamp of the fix y[3,:] of UE 3; a change marks a new fix (UE 3 is screened once its y or y_time was set)" causality="input" variability="discrete"><Real unit="s" start="0"/></ScalarVariable>
    <!-- 37 --> <ScalarVariable name="y_time[4]" valueReference="1053" description="Time stamp of the fix y[4,:] of UE 4; a change marks a new fix (UE 4 is screened once its y or y_time was set)" causality="input" variability="discrete"><Real unit="s" start="0"/></ScalarVariable>
    <!-- 38 --> <ScalarVariable name="r_hat[1]" valueReference="25" description="Predicted UE position, x" causality="output" variability="discrete" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 39 --> <ScalarVariable name="r_hat[2]" valueReference="26" description="Predicted UE position, y" causality="output" variability="discrete" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 40 --> <ScalarVariable name="r_hat[3]" valueReference="27" description="Predicted UE position, z" causality="output" variability="discrete" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 41 --> <ScalarVariable name="v_hat[1]" valueReference="28" description="Velocity estimate, x" causality="output" variability="discrete" initial="calculated"><Real unit="m/s"/></ScalarVariable>
    <!-- 42 --> <ScalarVariable name="v_hat[2]" valueReference="29" description="Velocity estimate, y" causality="output" variability="discrete" initial="calculated"><Real unit="m/s"/></ScalarVariable>
    <!-- 43 --> <ScalarVariable name="v_hat[3]" valueReference="30" description="Velocity estimate, z" causality="output" variability="discrete" initial="calculated"><Real unit="m/s"/></ScalarVariable>
    <!-- 44 --> <ScalarVariable name="a_hat[1]" valueReference="31" description="Acceleration estimate, x" causality="output" variability="discrete" initial="calculated"><Real unit="m/s2"/></ScalarVariable>
    <!-- 45 --> <ScalarVariable name="a_hat[2]" valueReference="32" description="Acceleration estimate, y" causality="output" variability="discrete" initial="calculated"><Real unit="m/s2"/></ScalarVariable>
    <!-- 46 --> <ScalarVariable name="a_hat[3]" valueReference="33" description="Acceleration estimate, z" causality="output" variability="discrete" initial="calculated"><Real unit="m/s2"/></ScalarVariable>
    <!-- 47 --> <ScalarVariable name="T_A" valueReference="9" description="Look-ahead used: min((t - t_q) + t_d_hat, horizon), t_q the time stamp of the newest accepted fix" causality="output" variability="discrete" initial="calculated"><Real unit="s"/></ScalarVariable>
    <!-- 48 --> <ScalarVariable name="valid" valueReference="36" description="True when the outputs are the prediction from the inputs as set (false: a rejected fix, no fix yet, or the look-ahead capped at horizon)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 49 --> <ScalarVariable name="r_hat_std[1]" valueReference="37" description="Standard deviation of the predicted position, x" causality="output" variability="discrete" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 50 --> <ScalarVariable name="r_hat_std[2]" valueReference="38" description="Standard deviation of the predicted position, y" causality="output" variability="discrete" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 51 --> <ScalarVariable name="r_hat_std[3]" valueReference="39" description="Standard deviation of the predicted position, z" causality="output" variability="discrete" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 52 --> <ScalarVariable name="sigma_n" valueReference="40" description="Localizer noise standard deviation the Kalman modes assume (R = max(sigma_n, r_floor)^2); also scales r_hat_std of every mode" causality="parameter" variability="fixed" initial="exact"><Real unit="m" min="0" start="0"/></ScalarVariable>
    <!-- 53 --> <ScalarVariable name="q_scale" valueReference="41" description="Kalman modes: multiplies every process-noise density" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" start="1"/></ScalarVariable>
    <!-- 54 --> <ScalarVariable name="a_ref" valueReference="42" description="Kalman CV reference acceleration: white-noise acceleration density q_scale a_ref^2 T_M" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s2" min="0" start="6"/></ScalarVariable>
    <!-- 55 --> <ScalarVariable name="j_ref" valueReference="43" description="Kalman CA reference jerk: white-noise jerk density q_scale j_ref^2 T_M" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s3" min="0" start="20"/></ScalarVariable>
    <!-- 56 --> <ScalarVariable name="v_prior" valueReference="44" description="Kalman modes: prior standard deviation of the velocity at the first fix (naive: the speed its r_hat_std assumes)" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s" min="0" start="10"/></ScalarVariable>
    <!-- 57 --> <ScalarVariable name="a_prior" valueReference="45" description="Kalman CA filters: prior standard deviation of the acceleration at the first fix" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s2" min="0" start="3"/></ScalarVariable>
    <!-- 58 --> <ScalarVariable name="r_floor" valueReference="46" description="Kalman modes: floor of the measurement-noise standard deviation" causality="parameter" variability="fixed" initial="exact"><Real unit="m" start="0.001"/></ScalarVariable>
    <!-- 59 --> <ScalarVariable name="imm_stay" valueReference="47" description="imm: probability of keeping the motion model from one fix to the next, in (0, 1)" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="0.95"/></ScalarVariable>
    <!-- 60 --> <ScalarVariable name="forget" valueReference="48" description="adaptive: weight of the older log-likelihoods per fix, in [0, 1]" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" max="1" start="0.9"/></ScalarVariable>
    <!-- 61 --> <ScalarVariable name="anchor" valueReference="49" description="adaptive: prior weight of the two default filters (kf-cv, kf-ca) together, in [0, 1]" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" max="1" start="0.8"/></ScalarVariable>
    <!-- 62 --> <ScalarVariable name="anchor_cv" valueReference="50" description="adaptive: kf-cv's share of anchor, in [0, 1]" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" max="1" start="0.85"/></ScalarVariable>
    <!-- 63 --> <ScalarVariable name="cv_ladder[1]" valueReference="51" description="adaptive: reference accelerations of the bank's CV filters, filter 1" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s2" min="0" start="0.2"/></ScalarVariable>
    <!-- 64 --> <ScalarVariable name="cv_ladder[2]" valueReference="52" description="adaptive: reference accelerations of the bank's CV filters, filter 2" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s2" min="0" start="0.6"/></ScalarVariable>
    <!-- 65 --> <ScalarVariable name="cv_ladder[3]" valueReference="53" description="adaptive: reference accelerations of the bank's CV filters, filter 3" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s2" min="0" start="2"/></ScalarVariable>
    <!-- 66 --> <ScalarVariable name="cv_ladder[4]" valueReference="54" description="adaptive: reference accelerations of the bank's CV filters, filter 4" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s2" min="0" start="6"/></ScalarVariable>
    <!-- 67 --> <ScalarVariable name="cv_ladder[5]" valueReference="55" description="adaptive: reference accelerations of the bank's CV filters, filter 5" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s2" min="0" start="20"/></ScalarVariable>
    <!-- 68 --> <ScalarVariable name="ca_ladder[1]" valueReference="56" description="adaptive: reference jerks of the bank's CA filters, filter 1" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s3" min="0" start="2"/></ScalarVariable>
    <!-- 69 --> <ScalarVariable name="ca_ladder[2]" valueReference="57" description="adaptive: reference jerks of the bank's CA filters, filter 2" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s3" min="0" start="6"/></ScalarVariable>
    <!-- 70 --> <ScalarVariable name="ca_ladder[3]" valueReference="58" description="adaptive: reference jerks of the bank's CA filters, filter 3" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s3" min="0" start="20"/></ScalarVariable>
    <!-- 71 --> <ScalarVariable name="ca_ladder[4]" valueReference="59" description="adaptive: reference jerks of the bank's CA filters, filter 4" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s3" min="0" start="60"/></ScalarVariable>
    <!-- 72 --> <ScalarVariable name="ca_ladder[5]" valueReference="60" description="adaptive: reference jerks of the bank's CA filters, filter 5" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s3" min="0" start="200"/></ScalarVariable>
    <!-- 73 --> <ScalarVariable name="K" valueReference="60" description="Number of UEs served in TDMA (FMI 2: at most @FMI2_K@, the UEs whose inputs y[k,i], y_time[k] it has; K may be smaller)" causality="parameter" variability="fixed" initial="exact"><Integer min="1" max="@FMI2_K@" start="1"/></ScalarVariable>
    <!-- 74 --> <ScalarVariable name="slot" valueReference="61" description="Slot length of the built-in round-robin schedule (UE k+1 in slot k mod K)" causality="parameter" variability="tunable" initial="exact"><Real unit="s" min="0" start="0.01"/></ScalarVariable>
    <!-- 75 --> <ScalarVariable name="switch_ahead" valueReference="62" description="true: the setting computed at t is for the UE scheduled at t + t_d_hat (ready when its slot starts); false: for the UE scheduled at t" causality="parameter" variability="tunable" initial="exact"><Boolean start="true"/></ScalarVariable>
    <!-- 76 --> <ScalarVariable name="ue" valueReference="63" description="The UE (1..K) the setting computed now is for, named by a master that schedules the UEs itself; 0: the built-in round-robin schedule decides" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <!-- 77 --> <ScalarVariable name="ue_served" valueReference="64" description="The UE the outputs are for" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <!-- 78 .. 977 -->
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
