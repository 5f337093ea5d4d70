#include <string.h>

#include "cosimulation.h"
#include "float64.h"
#include "novariables.h"
#include "parameters.h"

static const ValueReference float64Arrays[] = {
    vr_T_M, vr_T, vr_sigma_n, vr_dropout, vr_lag, vr_p, vr_y, vr_y_time
};

bool lookupFloat64(ModelInstance *comp, ValueReference vr, Float64Variable *var) {
    ModelData *d = &comp->modelData;
    switch (vr) {
#define VARIABLE FLOAT64_VARIABLE
        case vr_time: VARIABLE(&comp->time, 1, KindIndependent, RangeAny, "time");
        case vr_T_M: VARIABLE(&d->T_M, 1, KindParameter, RangePositive, "T_M");
        case vr_T: VARIABLE(&d->T, 1, KindParameter, RangePositive, "T");
        case vr_sigma_n: VARIABLE(&d->sigma_n, 1, KindParameter, RangeNonNegative, "sigma_n");
        case vr_dropout: VARIABLE(&d->dropout, 1, KindParameter, RangeUnit, "dropout");
        case vr_lag: VARIABLE(&d->lag, 1, KindParameter, RangeNonNegative, "lag");
        case vr_p: VARIABLE(d->p, 3, KindInput, RangeAny, "p");
        case vr_y: VARIABLE(d->current.y, 3, KindOutput, RangeAny, "y");
        case vr_y_time: VARIABLE(&d->current.y_time, 1, KindOutput, RangeAny, "y_time");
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
}

/* mode is an Enumeration (Integer in FMI 2, Int64 in FMI 3); seed an Integer >= 0 in FMI 2
   and a UInt64 in FMI 3 */
static bool seedOfThisType(ModelInstance *comp, ValueReference vr, bool asInt64) {
    return uint64OfThisType(comp, vr == vr_seed, asInt64,
                            "seed is an Integer variable in this FMU.",
                            "seed is a UInt64 variable in this FMU.");
}

static Status setSeed(ModelInstance *comp, uint64_t seed) {
    if (!allowedToSet(comp, KindParameter, "seed")) {
        return Error;
    }
    comp->modelData.seed = seed;
    parameterChanged(comp);
    return OK;
}

Status getInt64(ModelInstance *comp, ValueReference vr, int64_t values[], size_t nValues,
                size_t *index) {
    const ModelData *d = &comp->modelData;
    if (!hasRoom(comp, nValues, *index) || !seedOfThisType(comp, vr, true)) {
        return Error;
    }
    if (vr != vr_mode && vr != vr_seed) {
        return unknownReference(comp, "Get Integer / Int64", vr);
    }
    values[(*index)++] = vr == vr_mode ? (int64_t)d->mode : (int64_t)d->seed;
    return OK;
}

Status setInt64(ModelInstance *comp, ValueReference vr, const int64_t values[], size_t nValues,
                size_t *index) {
    int64_t value;

    if (!hasRoom(comp, nValues, *index) || !seedOfThisType(comp, vr, true)) {
        return Error;
    }
    if (vr != vr_mode && vr != vr_seed) {
        return unknownReference(comp, "Set Integer / Int64", vr);
    }
    value = values[(*index)++];
    if (vr == vr_seed) {
        if (value < 0) {
            logError(comp, "seed must be >= 0, got %lld.", (long long)value);
            return Error;
        }
        return setSeed(comp, (uint64_t)value);
    }
    if (!enumValueAllowed(comp, "mode", value, LocalizerLive, LocalizerReplay,
                          "1 (live) or 2 (replay)")) {
        return Error;
    }
    comp->modelData.mode = (LocalizerMode)value;
    parameterChanged(comp);
    return OK;
}

Status getUInt64(ModelInstance *comp, ValueReference vr, uint64_t values[], size_t nValues,
                 size_t *index) {
    if (!hasRoom(comp, nValues, *index) || !seedOfThisType(comp, vr, false)) {
        return Error;
    }
    if (vr != vr_seed) {
        return unknownReference(comp, "Get UInt64", vr);
    }
    values[(*index)++] = comp->modelData.seed;
    return OK;
}

Status setUInt64(ModelInstance *comp, ValueReference vr, const uint64_t values[], size_t nValues,
                 size_t *index) {
    if (!hasRoom(comp, nValues, *index) || !seedOfThisType(comp, vr, false)) {
        return Error;
    }
    if (vr != vr_seed) {
        return unknownReference(comp, "Set UInt64", vr);
    }
    return setSeed(comp, values[(*index)++]);
}

NO_VARIABLES(Boolean, bool, const bool, "Boolean")

Status getString(ModelInstance *comp, ValueReference vr, const char *values[], size_t nValues,
                 size_t *index) {
    return getStringParameter(comp, vr, vr_fix_file, comp->modelData.fix_file, values, nValues,
                              index);
}

Status setString(ModelInstance *comp, ValueReference vr, const char *const values[],
                 size_t nValues, size_t *index) {
    return setStringParameter(comp, vr, vr_fix_file, "fix_file", &comp->modelData.fix_file,
                              values, nValues, index);
}
