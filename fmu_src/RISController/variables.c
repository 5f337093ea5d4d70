#include <math.h>
#include <string.h>

#include "constants.h"
#include "cosimulation.h"
#include "float64.h"
#include "parameters.h"

static const ValueReference float64Arrays[] = {
    vr_t_d_hat, vr_T_M, vr_f, vr_T_A, vr_r_tx, vr_ris_normal, vr_ris_axis_m, vr_ris_axis_n,
    vr_r_hat, vr_v_hat, vr_a_hat, vr_horizon, vr_outlier_gate, vr_r_hat_std, vr_sigma_n,
    vr_q_scale, vr_a_ref, vr_j_ref, vr_v_prior, vr_a_prior, vr_r_floor, vr_imm_stay, vr_forget,
    vr_anchor, vr_anchor_cv, vr_cv_ladder, vr_ca_ladder, vr_slot, vr_V, vr_y, vr_y_time
};

/* the UEs whose inputs FMI 3 (K) or FMI 2 (FMI2_K, a fixed set of scalars) exposes */
static size_t inputUes(const ModelInstance *comp) {
    return comp->fmiVersion == FMIVersion2 ? FMI2_K : (size_t)comp->modelData.K;
}

static double *servedVelocity(ModelData *d) {
    Estimator *e = servedEstimator(d);
    return e ? estimatorVelocity(e) : NULL;
}

static double *servedAcceleration(ModelData *d) {
    Estimator *e = servedEstimator(d);
    return e ? estimatorAcceleration(e) : NULL;
}

bool lookupFloat64(ModelInstance *comp, ValueReference vr, Float64Variable *var) {
    ModelData *d = &comp->modelData;
    switch (vr) {
#define VARIABLE FLOAT64_VARIABLE
        case vr_time: VARIABLE(&comp->time, 1, KindIndependent, RangeAny, "time");
        case vr_t_d_hat:
            VARIABLE(&d->t_d_hat, 1, KindTunableParameter, RangeNonNegative, "t_d_hat");
        case vr_T_M: VARIABLE(&d->T_M, 1, KindParameter, RangeAny, "T_M");
        case vr_f: VARIABLE(&d->f, 1, KindParameter, RangeAny, "f");
        case vr_y_time: VARIABLE(d->y_time, inputUes(comp), KindInput, RangeAny, "y_time");
        case vr_T_A: VARIABLE(&d->prediction.T_A, 1, KindOutput, RangeAny, "T_A");
        case vr_r_tx: VARIABLE(d->r_tx, 3, KindParameter, RangeAny, "r_tx");
        case vr_ris_normal: VARIABLE(d->ris_normal, 3, KindParameter, RangeAny, "ris_normal");
        case vr_ris_axis_m: VARIABLE(d->ris_axis_m, 3, KindParameter, RangeAny, "ris_axis_m");
        case vr_ris_axis_n: VARIABLE(d->ris_axis_n, 3, KindParameter, RangeAny, "ris_axis_n");
        case vr_y: VARIABLE(d->y, 3 * inputUes(comp), KindInput, RangeAny, "y");
        case vr_r_hat: VARIABLE(d->prediction.r_hat, 3, KindOutput, RangeAny, "r_hat");
        case vr_v_hat: VARIABLE(servedVelocity(d), 3, KindOutput, RangeAny, "v_hat");
        case vr_a_hat: VARIABLE(servedAcceleration(d), 3, KindOutput, RangeAny, "a_hat");
        case vr_r_hat_std:
            VARIABLE(d->prediction.r_hat_std, 3, KindOutput, RangeAny, "r_hat_std");
        case vr_horizon:
            VARIABLE(&d->horizon, 1, KindTunableParameter, RangePositive, "horizon");
        case vr_outlier_gate:
            VARIABLE(&d->outlier_gate, 1, KindTunableParameter, RangeNonNegative,
                     "outlier_gate");
        case vr_sigma_n:
            VARIABLE(&d->kalman.sigma_n, 1, KindParameter, RangeNonNegative, "sigma_n");
        case vr_q_scale:
            VARIABLE(&d->kalman.q_scale, 1, KindParameter, RangeNonNegative, "q_scale");
        case vr_a_ref: VARIABLE(&d->kalman.a_ref, 1, KindParameter, RangeNonNegative, "a_ref");
        case vr_j_ref: VARIABLE(&d->kalman.j_ref, 1, KindParameter, RangeNonNegative, "j_ref");
        case vr_v_prior:
            VARIABLE(&d->kalman.v_prior, 1, KindParameter, RangeNonNegative, "v_prior");
        case vr_a_prior:
            VARIABLE(&d->kalman.a_prior, 1, KindParameter, RangeNonNegative, "a_prior");
        case vr_r_floor:
            VARIABLE(&d->kalman.r_floor, 1, KindParameter, RangePositive, "r_floor");
        case vr_imm_stay:
            VARIABLE(&d->kalman.imm_stay, 1, KindParameter, RangeOpenUnit, "imm_stay");
        case vr_forget: VARIABLE(&d->kalman.forget, 1, KindParameter, RangeUnit, "forget");
        case vr_anchor: VARIABLE(&d->kalman.anchor, 1, KindParameter, RangeUnit, "anchor");
        case vr_anchor_cv:
            VARIABLE(&d->kalman.anchor_cv, 1, KindParameter, RangeUnit, "anchor_cv");
        case vr_cv_ladder:
            VARIABLE(d->kalman.cv_ladder, LADDER_LENGTH, KindParameter, RangeNonNegative,
                     "cv_ladder");
        case vr_ca_ladder:
            VARIABLE(d->kalman.ca_ladder, LADDER_LENGTH, KindParameter, RangeNonNegative,
                     "ca_ladder");
        case vr_slot: VARIABLE(&d->slot, 1, KindTunableParameter, RangePositive, "slot");
        case vr_V: VARIABLE(d->V, cellCount(d), KindOutput, RangeAny, "V");
#undef VARIABLE
        default: return false;
    }
}

const ValueReference *float64References(size_t *count) {
    *count = sizeof(float64Arrays) / sizeof(float64Arrays[0]);
    return float64Arrays;
}

/* the UEs whose row of y or whose y_time was set now count their inputs as set */
void float64WasSet(ModelInstance *comp, const Float64Variable *var) {
    ModelData *d = &comp->modelData;
    if (var->kind == KindParameter) {
        d->isConfigured = false;
    }
    if (var->kind == KindInput) {
        const bool isY = var->data >= d->y && var->data < d->y + 3 * MAX_UES;
        const size_t first = (size_t)(var->data - (isY ? d->y : d->y_time));
        for (size_t i = first; i < first + var->length; i++) {
            d->inputsSet[isY ? i / 3 : i] = true;
        }
    }
}

static bool isSize(ValueReference vr) {
    return vr == vr_M || vr == vr_N || vr == vr_K;
}

/* M, N and K are Integer parameters in FMI 2 and UInt64 structural ones in FMI 3 */
static bool sizeOfThisType(ModelInstance *comp, ValueReference vr, bool asInt64) {
    return uint64OfThisType(comp, isSize(vr), asInt64,
                            "M, N and K are Integer variables in this FMU.",
                            "M, N and K are UInt64 variables in this FMU.");
}

/* K: in 1..FMI2_K in FMI 2 (its inputs are 4 UEs' scalars), in 1..MAX_UES in FMI 3 */
static Status setUeCount(ModelInstance *comp, uint64_t value) {
    const int max = comp->fmiVersion == FMIVersion2 ? FMI2_K : MAX_UES;

    if (!allowedToSet(comp, KindStructuralParameter, "K")) {
        return Error;
    }
    if (value < 1 || value > (uint64_t)max) {
        logError(comp, "K must be in 1..%d%s, got %llu.", max, comp->fmiVersion == FMIVersion2
                 ? " in the FMI 2 FMU (use the FMI 3 FMU for more UEs)" : "",
                 (unsigned long long)value);
        return Error;
    }
    comp->modelData.K = value;
    parameterChanged(comp);      /* configure() allocates the tracks for K */
    return OK;
}

static uint64_t sizeValue(const ModelData *d, ValueReference vr) {
    return vr == vr_M ? d->M : vr == vr_N ? d->N : d->K;
}

static Status setSize(ModelInstance *comp, ValueReference vr, uint64_t value) {
    ModelData *d = &comp->modelData;

    if (vr == vr_K) {
        return setUeCount(comp, value);
    }
    if (!sizeValueAllowed(comp, vr == vr_M ? "M" : "N", value, vr == vr_M ? FMI2_M : FMI2_N,
                          MAX_CELLS_PER_AXIS)) {
        return Error;
    }
    *(vr == vr_M ? &d->M : &d->N) = value;
    freeMemory(comp, d->buffer);                 /* laid out for the old size */
    d->buffer = NULL;
    d->bufferLength = 0;
    attachBuffers(d);
    d->isConfigured = false;
    comp->isDirtyValues = true;
    return OK;
}

Status getInt64(ModelInstance *comp, ValueReference vr, int64_t values[], size_t nValues,
                size_t *index) {
    const ModelData *d = &comp->modelData;
    Status status = OK;

    if (!hasRoom(comp, nValues, *index) || !sizeOfThisType(comp, vr, true)) {
        return Error;
    }
    if (vr != vr_mode && vr != vr_ue && vr != vr_ue_served && !isSize(vr)) {
        logError(comp, "Get Integer / Int64: unknown value reference %u.", vr);
        return Error;
    }
    if (vr == vr_ue_served && (status = evaluate(comp)) > Warning) {
        return status;
    }
    values[(*index)++] = vr == vr_mode ? (int64_t)d->mode : vr == vr_ue ? d->ue
                         : vr == vr_ue_served ? d->ue_served : (int64_t)sizeValue(d, vr);
    return status;
}

/* ue: any value is taken; one not 0 or in 1..K is warned about when it is evaluated */
static Status setUe(ModelInstance *comp, int64_t value) {
    if (!allowedToSet(comp, KindInput, "ue")) {
        return Error;
    }
    comp->modelData.ue = value;
    comp->isDirtyValues = true;
    return OK;
}

Status setInt64(ModelInstance *comp, ValueReference vr, const int64_t values[], size_t nValues,
                size_t *index) {
    int64_t value;

    if (!hasRoom(comp, nValues, *index) || !sizeOfThisType(comp, vr, true)) {
        return Error;
    }
    value = values[(*index)++];
    if (isSize(vr)) {
        return setSize(comp, vr, value < 0 ? 0 : (uint64_t)value);
    }
    if (vr == vr_ue) {
        return setUe(comp, value);
    }
    if (vr == vr_ue_served) {
        return allowedToSet(comp, KindOutput, "ue_served") ? OK : Error;
    }
    if (vr != vr_mode) {
        logError(comp, "Set Integer / Int64: unknown value reference %u.", vr);
        return Error;
    }
    if (!enumValueAllowed(comp, "mode", value, ModeNaive, ModeAdaptive, "1 (naive), 2 (ops), "
                          "3 (opa), 4 (kf-cv), 5 (kf-ca), 6 (imm) or 7 (adaptive)")) {
        return Error;
    }
    comp->modelData.mode = (PredictionMode)value;
    parameterChanged(comp);    /* a new mode starts a new run */
    return OK;
}

Status getUInt64(ModelInstance *comp, ValueReference vr, uint64_t values[], size_t nValues,
                 size_t *index) {
    if (!hasRoom(comp, nValues, *index) || !sizeOfThisType(comp, vr, false)) {
        return Error;
    }
    if (!isSize(vr)) {
        logError(comp, "Get UInt64: unknown value reference %u.", vr);
        return Error;
    }
    values[(*index)++] = sizeValue(&comp->modelData, vr);
    return OK;
}

Status setUInt64(ModelInstance *comp, ValueReference vr, const uint64_t values[], size_t nValues,
                 size_t *index) {
    if (!hasRoom(comp, nValues, *index) || !sizeOfThisType(comp, vr, false)) {
        return Error;
    }
    if (!isSize(vr)) {
        logError(comp, "Set UInt64: unknown value reference %u.", vr);
        return Error;
    }
    return setSize(comp, vr, values[(*index)++]);
}

Status getString(ModelInstance *comp, ValueReference vr, const char *values[], size_t nValues,
                 size_t *index) {
    return getStringParameter(comp, vr, vr_lut_file, comp->modelData.lut_file, values, nValues,
                              index);
}

Status setString(ModelInstance *comp, ValueReference vr, const char *const values[],
                 size_t nValues, size_t *index) {
    return setStringParameter(comp, vr, vr_lut_file, "lut_file", &comp->modelData.lut_file,
                              values, nValues, index);
}

Status getBoolean(ModelInstance *comp, ValueReference vr, bool values[], size_t nValues,
                  size_t *index) {
    if (vr != vr_switch_ahead) {
        return getBooleanOutput(comp, vr, vr_valid, &comp->modelData.valid, values, nValues,
                                index);
    }
    if (!hasRoom(comp, nValues, *index)) {
        return Error;
    }
    values[(*index)++] = comp->modelData.switch_ahead;
    return OK;
}

/* switch_ahead is a tunable parameter: the next evaluation schedules by it */
Status setBoolean(ModelInstance *comp, ValueReference vr, const bool values[], size_t nValues,
                  size_t *index) {
    if (vr != vr_switch_ahead) {
        return setBooleanOutput(comp, vr, vr_valid, "valid", nValues, index);
    }
    if (!hasRoom(comp, nValues, *index)
        || !allowedToSet(comp, KindTunableParameter, "switch_ahead")) {
        return Error;
    }
    comp->modelData.switch_ahead = values[(*index)++];
    comp->isDirtyValues = true;
    return OK;
}
