#include <math.h>
#include <string.h>

#include "cosimulation.h"
#include "float64.h"

/* FMI 2 element vr: the array holding it and the element's offset in that array. The arrays'
   value references ascend and do not overlap, so only the last base <= vr can hold vr. */
static bool findElement(ModelInstance *comp, ValueReference vr, Float64Variable *var,
                        size_t *offset) {
    size_t i;
    const ValueReference *bases = float64References(&i);
    while (i > 0 && bases[i - 1] > vr) {
        i--;
    }
    if (i == 0 || !lookupFloat64(comp, bases[i - 1], var) || vr - bases[i - 1] >= var->length) {
        return false;
    }
    *offset = vr - bases[i - 1];
    return true;
}

/* FMI 3: vr names a whole variable; FMI 2: vr names one element of an array. */
bool findFloat64(ModelInstance *comp, ValueReference vr, Float64Variable *var) {
    size_t offset;
    if (comp->fmiVersion == FMIVersion3) {
        return lookupFloat64(comp, vr, var);
    }
    if (!findElement(comp, vr, var, &offset)) {
        return false;
    }
    if (var->data) {
        var->data += offset;
    }
    var->length = 1;
    return true;
}

static bool enoughValues(ModelInstance *comp, const Float64Variable *var, size_t nValues,
                         size_t index) {
    if (index + var->length > nValues) {
        logError(comp, "Variable %s needs %zu values but only %zu are left (nValues = %zu).",
                 var->name, var->length, nValues - index, nValues);
    }
    return index + var->length <= nValues;
}

static bool inRange(ModelInstance *comp, const Float64Variable *var, ValueReference vr,
                    double value) {
    static const char *const expected[] = {"finite", "finite and >= 0", "finite and > 0",
                                           "in [0, 1]", "in (0, 1)"};
    bool ok = isfinite(value);

    if (var->range == RangeNonNegative) {
        ok = ok && value >= 0.0;
    } else if (var->range == RangePositive) {
        ok = ok && value > 0.0;
    } else if (var->range == RangeUnit) {
        ok = ok && value >= 0.0 && value <= 1.0;
    } else if (var->range == RangeOpenUnit) {
        ok = ok && value > 0.0 && value < 1.0;
    }
    if (!ok) {
        logError(comp, "Variable %s (value reference %u) must be %s, got %g.", var->name, vr,
                 expected[var->range], value);
    }
    return ok;
}

Status getFloat64(ModelInstance *comp, ValueReference vr, double values[], size_t nValues,
                  size_t *index) {
    Float64Variable var;
    Status status = OK;

    if (!findFloat64(comp, vr, &var)) {
        logError(comp, "Get Float64: unknown value reference %u.", vr);
        return Error;
    }
    if (var.kind == KindOutput) {
        status = evaluate(comp);
        if (status > Warning) {
            return status;
        }
        findFloat64(comp, vr, &var);
    }
    if (!enoughValues(comp, &var, nValues, *index)) {
        return Error;
    }
    memcpy(values + *index, var.data, var.length * sizeof(double));
    *index += var.length;
    return status;
}

/* FMI 2 getReal: value references that follow each other inside one array (V[1,1] ..
   V[30,30] as a master asks for them) are copied in one go instead of one look-up each. */
Status getFloat64Elements(ModelInstance *comp, const ValueReference vr[], size_t nvr,
                          double values[]) {
    Status status = OK;

    for (size_t i = 0, run; i < nvr; i += run) {
        Float64Variable var;
        size_t offset;
        if (!findElement(comp, vr[i], &var, &offset)) {
            logError(comp, "Get Float64: unknown value reference %u.", vr[i]);
            return Error;
        }
        if (var.kind == KindOutput) {
            Status s = evaluate(comp);
            if (s > Warning) {
                return s;
            }
            status = s > status ? s : status;
            findElement(comp, vr[i], &var, &offset);   /* evaluating may allocate the arrays */
        }
        for (run = 1; i + run < nvr && vr[i + run] - vr[i] == run && offset + run < var.length;
             run++) {
        }
        memcpy(values + i, var.data + offset, run * sizeof(double));
    }
    return status;
}

/* Parameters must be in range (else Error, nothing set); inputs take any value: each model
   screens its inputs when it evaluates its outputs (docs/reliability.md). */
Status setFloat64(ModelInstance *comp, ValueReference vr, const double values[], size_t nValues,
                  size_t *index) {
    Float64Variable var;

    if (!findFloat64(comp, vr, &var)) {
        logError(comp, "Set Float64: unknown value reference %u.", vr);
        return Error;
    }
    if (!allowedToSet(comp, var.kind, var.name) || !enoughValues(comp, &var, nValues, *index)) {
        return Error;
    }
    for (size_t i = 0; i < var.length && var.kind != KindInput; i++) {
        if (!inRange(comp, &var, vr, values[*index + i])) {
            return Error;
        }
    }
    memcpy(var.data, values + *index, var.length * sizeof(double));
    *index += var.length;
    float64WasSet(comp, &var);
    comp->isDirtyValues = true;
    return OK;
}

bool hasRoom(ModelInstance *comp, size_t nValues, size_t index) {
    if (index >= nValues) {
        logError(comp, "nValues = %zu is too small for the value references given.", nValues);
    }
    return index < nValues;
}

Status unknownReference(ModelInstance *comp, const char *function, ValueReference vr) {
    logError(comp, "%s: unknown value reference %u.", function, vr);
    return Error;
}
