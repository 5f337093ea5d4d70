#include <string.h>

#include "constants.h"
#include "cosimulation.h"
#include "float64.h"
#include "parameters.h"

static const ValueReference float64Arrays[] = {
    vr_p_tx, vr_q, vr_f, vr_t_d, vr_r_tx, vr_ris_normal, vr_ris_axis_m, vr_ris_axis_n, vr_p,
    vr_r_hat, vr_P_r, vr_P_ideal, vr_loss, vr_V
};

bool lookupFloat64(ModelInstance *comp, ValueReference vr, Float64Variable *var) {
    ModelData *d = &comp->modelData;
    switch (vr) {
#define VARIABLE FLOAT64_VARIABLE
        case vr_time: VARIABLE(&comp->time, 1, KindIndependent, RangeAny, "time");
        case vr_p_tx: VARIABLE(&d->p_tx, 1, KindParameter, RangePositive, "p_tx");
        case vr_q: VARIABLE(&d->q, 1, KindParameter, RangeNonNegative, "q");
        case vr_f: VARIABLE(&d->f, 1, KindParameter, RangeAny, "f");
        case vr_t_d: VARIABLE(&d->t_d, 1, KindParameter, RangeNonNegative, "t_d");
        case vr_r_tx: VARIABLE(d->r_tx, 3, KindParameter, RangeAny, "r_tx");
        case vr_ris_normal: VARIABLE(d->ris_normal, 3, KindParameter, RangeAny, "ris_normal");
        case vr_ris_axis_m: VARIABLE(d->ris_axis_m, 3, KindParameter, RangeAny, "ris_axis_m");
        case vr_ris_axis_n: VARIABLE(d->ris_axis_n, 3, KindParameter, RangeAny, "ris_axis_n");
        case vr_p: VARIABLE(d->p, 3, KindInput, RangeAny, "p");
        case vr_r_hat: VARIABLE(d->r_hat, 3, KindInput, RangeAny, "r_hat");
        case vr_P_r: VARIABLE(&d->P_r, 1, KindOutput, RangeAny, "P_r");
        case vr_P_ideal: VARIABLE(&d->P_ideal, 1, KindOutput, RangeAny, "P_ideal");
        case vr_loss: VARIABLE(&d->loss, 1, KindOutput, RangeAny, "loss");
        case vr_V:
            if (!inputVoltages(comp)) {
                return false;
            }
            VARIABLE(d->V, cellCount(d), KindInput, RangeAny, "V");
#undef VARIABLE
        default: return false;
    }
}

const ValueReference *float64References(size_t *count) {
    *count = sizeof(float64Arrays) / sizeof(float64Arrays[0]);
    return float64Arrays;
}

void float64WasSet(ModelInstance *comp, const Float64Variable *var) {
    if (var->kind == KindParameter) {
        comp->modelData.isConfigured = false;
    }
    if (var->data == comp->modelData.p || var->data == comp->modelData.p + 1
        || var->data == comp->modelData.p + 2) {
        comp->modelData.pSet = true;
    }
}

/* the cell array's M and N, as in the controller: Integers fixed to FMI2_M and FMI2_N in
   FMI 2, UInt64 structural parameters in FMI 3 */
static bool sizeOfThisType(ModelInstance *comp, ValueReference vr, bool asInt64) {
    return uint64OfThisType(comp, vr == vr_M || vr == vr_N, asInt64,
                            "M and N are Integer variables in this FMU.",
                            "M and N are UInt64 variables in this FMU.");
}

static Status setSize(ModelInstance *comp, ValueReference vr, uint64_t value) {
    ModelData *d = &comp->modelData;

    if (!sizeValueAllowed(comp, vr == vr_M ? "M" : "N", value, vr == vr_M ? FMI2_M : FMI2_N,
                          MAX_CELLS_PER_AXIS)) {
        return Error;
    }
    if (value != (vr == vr_M ? d->M : d->N)) {    /* the arrays are laid out for the old size */
        *(vr == vr_M ? &d->M : &d->N) = value;
        freeMemory(comp, d->buffer);
        freeMemory(comp, d->V);
        delayFree(comp, &d->delay);
        delayInit(&d->delay, cellCount(d));
        d->buffer = NULL;
        d->V = NULL;
        d->bufferLength = 0;
        attachBuffers(d);
    }
    d->isConfigured = false;
    comp->isDirtyValues = true;
    return OK;
}

/* power and reflection are Enumerations (Integer in FMI 2, Int64 in FMI 3) */
static Status setModel(ModelInstance *comp, ValueReference vr, int64_t value) {
    ModelData *d = &comp->modelData;
    const char *name = vr == vr_power ? "power" : "reflection";

    if (!enumValueAllowed(comp, name, value, 1, 2, vr == vr_power ? "1 (coherent) or 2 (paper)"
                          : "1 (ideal) or 2 (varactor)")) {
        return Error;
    }
    if (vr == vr_power) {
        d->power = (PowerModel)value;
    } else {
        d->reflection = (ReflectionModel)value;
    }
    parameterChanged(comp);
    return OK;
}

Status getInt64(ModelInstance *comp, ValueReference vr, int64_t values[], size_t nValues,
                size_t *index) {
    const ModelData *d = &comp->modelData;
    if (!hasRoom(comp, nValues, *index) || !sizeOfThisType(comp, vr, true)) {
        return Error;
    }
    if (vr == vr_power || vr == vr_reflection) {
        values[(*index)++] = vr == vr_power ? (int64_t)d->power : (int64_t)d->reflection;
    } else if (vr == vr_M || vr == vr_N) {
        values[(*index)++] = (int64_t)(vr == vr_M ? d->M : d->N);
    } else {
        return unknownReference(comp, "Get Integer / Int64", vr);
    }
    return OK;
}

Status setInt64(ModelInstance *comp, ValueReference vr, const int64_t values[], size_t nValues,
                size_t *index) {
    int64_t value;

    if (!hasRoom(comp, nValues, *index) || !sizeOfThisType(comp, vr, true)) {
        return Error;
    }
    value = values[(*index)++];
    if (vr == vr_M || vr == vr_N) {
        return setSize(comp, vr, value < 0 ? 0 : (uint64_t)value);
    }
    if (vr == vr_power || vr == vr_reflection) {
        return setModel(comp, vr, value);
    }
    return unknownReference(comp, "Set Integer / Int64", vr);
}

Status getUInt64(ModelInstance *comp, ValueReference vr, uint64_t values[], size_t nValues,
                 size_t *index) {
    if (!hasRoom(comp, nValues, *index) || !sizeOfThisType(comp, vr, false)) {
        return Error;
    }
    if (vr != vr_M && vr != vr_N) {
        return unknownReference(comp, "Get UInt64", vr);
    }
    values[(*index)++] = vr == vr_M ? comp->modelData.M : comp->modelData.N;
    return OK;
}

Status setUInt64(ModelInstance *comp, ValueReference vr, const uint64_t values[], size_t nValues,
                 size_t *index) {
    if (!hasRoom(comp, nValues, *index) || !sizeOfThisType(comp, vr, false)) {
        return Error;
    }
    if (vr != vr_M && vr != vr_N) {
        return unknownReference(comp, "Set UInt64", vr);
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
    return getBooleanOutput(comp, vr, vr_valid, &comp->modelData.valid, values, nValues, index);
}

Status setBoolean(ModelInstance *comp, ValueReference vr, const bool values[], size_t nValues,
                  size_t *index) {
    (void)values;
    return setBooleanOutput(comp, vr, vr_valid, "valid", nValues, index);
}
