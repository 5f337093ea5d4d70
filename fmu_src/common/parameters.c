#include "cosimulation.h"
#include "float64.h"
#include "parameters.h"

Status getStringParameter(ModelInstance *comp, ValueReference vr, ValueReference expected,
                          const char *value, const char *values[], size_t nValues,
                          size_t *index) {
    if (!hasRoom(comp, nValues, *index)) {
        return Error;
    }
    if (vr != expected) {
        return unknownReference(comp, "Get String", vr);
    }
    values[(*index)++] = value ? value : "";
    return OK;
}

Status setStringParameter(ModelInstance *comp, ValueReference vr, ValueReference expected,
                          const char *name, char **value, const char *const values[],
                          size_t nValues, size_t *index) {
    char *copy;

    if (!hasRoom(comp, nValues, *index)) {
        return Error;
    }
    if (vr != expected) {
        return unknownReference(comp, "Set String", vr);
    }
    if (!allowedToSet(comp, KindParameter, name)) {
        return Error;
    }
    copy = duplicateString(comp, values[*index] ? values[*index] : "");
    if (!copy) {
        logError(comp, "Out of memory.");
        return Error;
    }
    (*index)++;
    freeMemory(comp, *value);
    *value = copy;
    parameterChanged(comp);
    return OK;
}

bool enumValueAllowed(ModelInstance *comp, const char *name, int64_t value, int64_t low,
                      int64_t high, const char *choices) {
    if (!allowedToSet(comp, KindParameter, name)) {
        return false;
    }
    if (value < low || value > high) {
        logError(comp, "%s must be %s, got %lld.", name, choices, (long long)value);
        return false;
    }
    return true;
}

bool uint64OfThisType(ModelInstance *comp, bool isUInt64, bool asInt64, const char *inFmi2,
                      const char *inFmi3) {
    bool fmi2 = comp->fmiVersion == FMIVersion2;
    if (isUInt64 && fmi2 != asInt64) {
        logError(comp, "%s", fmi2 ? inFmi2 : inFmi3);
        return false;
    }
    return true;
}

bool sizeValueAllowed(ModelInstance *comp, const char *name, uint64_t value, int fixed,
                      int max) {
    if (!allowedToSet(comp, KindStructuralParameter, name)) {
        return false;
    }
    if (comp->fmiVersion == FMIVersion2 && value != (uint64_t)fixed) {
        logError(comp, "%s is fixed to %d in the FMI 2 FMU (it has one variable per cell); use "
                 "the FMI 3 FMU for other sizes (got %llu).", name, fixed,
                 (unsigned long long)value);
        return false;
    }
    if (value < 1 || value > (uint64_t)max) {
        logError(comp, "%s must be in 1..%d, got %llu.", name, max, (unsigned long long)value);
        return false;
    }
    return true;
}

void parameterChanged(ModelInstance *comp) {
    comp->modelData.isConfigured = false;
    comp->isDirtyValues = true;
}

Status getBooleanOutput(ModelInstance *comp, ValueReference vr, ValueReference expected,
                        const bool *value, bool values[], size_t nValues, size_t *index) {
    Status status;

    if (!hasRoom(comp, nValues, *index)) {
        return Error;
    }
    if (vr != expected) {
        return unknownReference(comp, "Get Boolean", vr);
    }
    status = evaluate(comp);
    if (status > Warning) {
        return status;
    }
    values[(*index)++] = *value;
    return status;
}

Status setBooleanOutput(ModelInstance *comp, ValueReference vr, ValueReference expected,
                        const char *name, size_t nValues, size_t *index) {
    if (!hasRoom(comp, nValues, *index)) {
        return Error;
    }
    if (vr != expected) {
        return unknownReference(comp, "Set Boolean", vr);
    }
    return allowedToSet(comp, KindOutput, name) ? OK : Error;
}
