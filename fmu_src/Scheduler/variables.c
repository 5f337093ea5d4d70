#include <string.h>

#include "cosimulation.h"
#include "float64.h"
#include "novariables.h"
#include "parameters.h"

static const ValueReference float64Arrays[] = {
    vr_slot, vr_lag, vr_p1, vr_p1 + 3, vr_p1 + 6, vr_p1 + 9, vr_p, vr_lead
};

static const char *const inputNames[SCHEDULER_MAX_UES] = {"p1", "p2", "p3", "p4"};

bool lookupFloat64(ModelInstance *comp, ValueReference vr, Float64Variable *var) {
    ModelData *d = &comp->modelData;
    if (vr >= vr_p1 && vr < vr_p1 + 3 * SCHEDULER_MAX_UES && (vr - vr_p1) % 3 == 0) {
        const unsigned ue = (vr - vr_p1) / 3;
        *var = (Float64Variable){d->inputs[ue], 3, KindInput, RangeAny, inputNames[ue]};
        return true;
    }
    switch (vr) {
#define VARIABLE FLOAT64_VARIABLE
        case vr_time: VARIABLE(&comp->time, 1, KindIndependent, RangeAny, "time");
        case vr_slot: VARIABLE(&d->slot, 1, KindParameter, RangePositive, "slot");
        case vr_lag: VARIABLE(&d->lag, 1, KindParameter, RangeNonNegative, "lag");
        case vr_p: VARIABLE(d->p, 3, KindOutput, RangeAny, "p");
        case vr_lead: VARIABLE(&d->lead, 1, KindParameter, RangeNonNegative, "lead");
#undef VARIABLE
        default: return false;
    }
}

const ValueReference *float64References(size_t *count) {
    *count = sizeof(float64Arrays) / sizeof(float64Arrays[0]);
    return float64Arrays;
}

void float64WasSet(ModelInstance *comp, const Float64Variable *var) {
    (void)var;
    comp->isDirtyValues = true;     /* slot, lag, lead: the choice only */
}

/* K is an Integer parameter (FMI 2) / Int64 (FMI 3); ue an Integer / Int64 output */
Status getInt64(ModelInstance *comp, ValueReference vr, int64_t values[], size_t nValues,
                size_t *index) {
    Status status = OK;
    if (!hasRoom(comp, nValues, *index)) {
        return Error;
    }
    if (vr != vr_K && vr != vr_ue) {
        return unknownReference(comp, "Get Integer / Int64", vr);
    }
    if (vr == vr_ue && (status = evaluate(comp)) > Warning) {
        return status;
    }
    values[(*index)++] = vr == vr_K ? comp->modelData.K : comp->modelData.ue;
    return status;
}

Status setInt64(ModelInstance *comp, ValueReference vr, const int64_t values[], size_t nValues,
                size_t *index) {
    int64_t value;
    if (!hasRoom(comp, nValues, *index)) {
        return Error;
    }
    if (vr == vr_ue) {
        return allowedToSet(comp, KindOutput, "ue") ? OK : Error;
    }
    if (vr != vr_K) {
        return unknownReference(comp, "Set Integer / Int64", vr);
    }
    value = values[(*index)++];
    if (!enumValueAllowed(comp, "K", value, 1, SCHEDULER_MAX_UES,
                          "in 1..4 (the inputs p1 .. p4)")) {
        return Error;
    }
    comp->modelData.K = value;
    parameterChanged(comp);
    return OK;
}

/* no UInt64, Boolean or String variables */
NO_VARIABLES(UInt64, uint64_t, const uint64_t, "UInt64")
NO_VARIABLES(Boolean, bool, const bool, "Boolean")
NO_VARIABLES(String, const char *, const char *const, "String")
