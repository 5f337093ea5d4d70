#include <string.h>

#include "cosimulation.h"
#include "float64.h"
#include "novariables.h"
#include "parameters.h"

static const ValueReference float64Arrays[] = {vr_lead, vr_p};

bool lookupFloat64(ModelInstance *comp, ValueReference vr, Float64Variable *var) {
    ModelData *d = &comp->modelData;
    switch (vr) {
#define VARIABLE FLOAT64_VARIABLE
        case vr_time: VARIABLE(&comp->time, 1, KindIndependent, RangeAny, "time");
        case vr_lead: VARIABLE(&d->lead, 1, KindParameter, RangeNonNegative, "lead");
        case vr_p: VARIABLE(d->p, 3, KindOutput, RangeAny, "p");
#undef VARIABLE
        default:
            return false;
    }
}

const ValueReference *float64References(size_t *count) {
    *count = sizeof(float64Arrays) / sizeof(float64Arrays[0]);
    return float64Arrays;
}

void float64WasSet(ModelInstance *comp, const Float64Variable *var) {
    (void)var;
    comp->isDirtyValues = true;   /* lead only shifts the look-up: the table stays loaded */
}

/* no Int64, UInt64 or Boolean variables */
NO_VARIABLES(Int64, int64_t, const int64_t, "Integer / Int64")
NO_VARIABLES(UInt64, uint64_t, const uint64_t, "UInt64")
NO_VARIABLES(Boolean, bool, const bool, "Boolean")

Status getString(ModelInstance *comp, ValueReference vr, const char *values[], size_t nValues,
                 size_t *index) {
    return getStringParameter(comp, vr, vr_trajectory_file, comp->modelData.trajectory_file,
                              values, nValues, index);
}

Status setString(ModelInstance *comp, ValueReference vr, const char *const values[],
                 size_t nValues, size_t *index) {
    ModelData *d = &comp->modelData;
    return setStringParameter(comp, vr, vr_trajectory_file, "trajectory_file",
                              &d->trajectory_file, values, nValues, index);
}
