/* FMI 2.0 co-simulation API: translates the calls to cosimulation.c and the model. */

#include <math.h>
#include <string.h>

#include "fmi2Functions.h"

#include "cosimulation.h"

#define MASK_GET (InitializationMode | StepMode | Terminated)

/* NULL, a freed instance or a foreign pointer: Error without a message (the logger is in the
   instance, and the FMU keeps no global state to find another one) */
#define BEGIN_FUNCTION(NAME, MASK) \
    ModelInstance *comp = (ModelInstance *)c; \
    if (!isInstance(comp)) { \
        return fmi2Error; \
    } \
    logCall(comp, "%s", NAME); \
    if (!allowedState(comp, MASK, NAME)) { \
        return fmi2Error; \
    }

#define CHECK_ARRAYS(NAME, N, A, B) \
    if ((N) > 0 && (!(A) || !(B))) { \
        logError(comp, "%s: vr[] and value[] must not be NULL.", NAME); \
        return fmi2Error; \
    }

#define NOT_SUPPORTED(NAME, WHY) \
    ModelInstance *comp = (ModelInstance *)c; \
    if (isInstance(comp)) { \
        logError(comp, "%s is not supported: %s.", NAME, WHY); \
    } \
    return fmi2Error

#define NO_ME "this FMU implements co-simulation only"

static void logAdapter(const ModelInstance *comp, Status status, const char *category,
                       const char *message) {
    fmi2CallbackLogger logger = (fmi2CallbackLogger)comp->hostLogger;
    logger(comp->environment, comp->instanceName, (fmi2Status)status, category, "%s", message);
}

static int hexDigit(char c) {
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

/* file:///dir/res, file://localhost/dir/res or file:/dir/res -> /dir/res/ (percent-decoded) */
static char *resourcePathFromUri(const ModelInstance *comp, const char *uri) {
    const char *path;
    char *result, *out;

    if (strncmp(uri, "file://localhost/", 17) == 0) {
        path = uri + 16;
    } else if (strncmp(uri, "file:///", 8) == 0) {
        path = uri + 7;
    } else if (strncmp(uri, "file:/", 6) == 0 && uri[6] != '/') {
        path = uri + 5;
    } else {
        return NULL;
    }
#ifdef _WIN32
    if (path[0] == '/' && path[1] && path[2] == ':') {
        path++;
    }
#endif
    result = allocateMemory(comp, strlen(path) + 2, 1);
    if (!result) {
        return NULL;
    }
    for (out = result; *path; path++) {
        if (path[0] == '%' && hexDigit(path[1]) >= 0 && hexDigit(path[2]) >= 0) {
            *out++ = (char)(hexDigit(path[1]) * 16 + hexDigit(path[2]));
            path += 2;
        } else {
            *out++ = *path;
        }
    }
    if (out == result || out[-1] != '/') {
        *out++ = '/';
    }
    *out = '\0';
    return result;
}

const char *fmi2GetTypesPlatform(void) {
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void) {
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    BEGIN_FUNCTION("fmi2SetDebugLogging", ANY_STATE)
    return (fmi2Status)setDebugLogging(comp, loggingOn != fmi2False, nCategories, categories);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    ModelInstance prototype;
    ModelInstance *comp;
    char *resources = NULL;

    (void)visible;
    if (!functions || !functions->logger) {
        return NULL;
    }
    memset(&prototype, 0, sizeof(prototype));
    prototype.fmiVersion = FMIVersion2;
    prototype.instanceName = (char *)(instanceName ? instanceName : "");
    prototype.environment = functions->componentEnvironment;
    prototype.hostLogger = (HostCallback *)functions->logger;
    prototype.logAdapter = logAdapter;
    prototype.hostAllocate = functions->allocateMemory;
    prototype.hostFree = functions->freeMemory;
    prototype.logCategories = loggingOn ? ALL_LOG_CATEGORIES : LogStatusError;
    logCall(&prototype, "fmi2Instantiate");
    if (!functions->allocateMemory || !functions->freeMemory) {
        prototype.hostAllocate = NULL;
        prototype.hostFree = NULL;
        logError(&prototype, "fmi2Instantiate: allocateMemory and freeMemory must not be NULL "
                 "(the FMU declares canNotUseMemoryManagementFunctions=\"false\").");
        return NULL;
    }
    if (!instanceName || !*instanceName) {
        logError(&prototype, "fmi2Instantiate: instanceName must be a non-empty string.");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        logError(&prototype, "fmi2Instantiate: fmuType must be fmi2CoSimulation; " NO_ME ".");
        return NULL;
    }
    if (fmuResourceLocation && *fmuResourceLocation) {
        resources = resourcePathFromUri(&prototype, fmuResourceLocation);
        if (!resources) {
            logWarning(&prototype, "fmi2Instantiate: cannot use the resource location \"%s\" "
                       "(not a file URI); set lut_file.", fmuResourceLocation);
        }
    }
    comp = createModelInstance(&prototype, fmuGUID, resources);
    freeMemory(&prototype, resources);
    return comp;
}

void fmi2FreeInstance(fmi2Component c) {
    ModelInstance *comp = (ModelInstance *)c;
    if (!isInstance(comp)) {    /* NULL, freed before or foreign: nothing to free */
        return;
    }
    logCall(comp, "fmi2FreeInstance");
    freeModelInstance(comp);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    BEGIN_FUNCTION("fmi2SetupExperiment", Instantiated)
    (void)toleranceDefined;
    (void)tolerance;
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime))) {
        logError(comp, "fmi2SetupExperiment: need a finite startTime <= stopTime, got %g, %g.",
                 startTime, stopTime);
        return fmi2Error;
    }
    comp->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    BEGIN_FUNCTION("fmi2EnterInitializationMode", Instantiated)
    return (fmi2Status)enterInitializationMode(comp, comp->time);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    BEGIN_FUNCTION("fmi2ExitInitializationMode", InitializationMode)
    return (fmi2Status)exitInitializationMode(comp);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    BEGIN_FUNCTION("fmi2Terminate", StepMode)
    return (fmi2Status)terminate(comp);
}

fmi2Status fmi2Reset(fmi2Component c) {
    BEGIN_FUNCTION("fmi2Reset", ANY_STATE)
    return (fmi2Status)resetModelInstance(comp);
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    BEGIN_FUNCTION("fmi2GetReal", MASK_GET)
    CHECK_ARRAYS("fmi2GetReal", nvr, vr, value)
    return (fmi2Status)getFloat64Elements(comp, vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    Status status = OK;
    BEGIN_FUNCTION("fmi2GetInteger", MASK_GET)
    CHECK_ARRAYS("fmi2GetInteger", nvr, vr, value)
    for (size_t i = 0; i < nvr && status <= Warning; i++) {
        int64_t v = 0;
        size_t index = 0;
        status = getInt64(comp, vr[i], &v, 1, &index);
        value[i] = (fmi2Integer)v;
    }
    return (fmi2Status)status;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    Status status = OK;
    BEGIN_FUNCTION("fmi2GetBoolean", MASK_GET)
    CHECK_ARRAYS("fmi2GetBoolean", nvr, vr, value)
    for (size_t i = 0; i < nvr && status <= Warning; i++) {
        bool v = false;
        size_t index = 0;
        Status s = getBoolean(comp, vr[i], &v, 1, &index);
        status = s > status ? s : status;
        value[i] = v ? fmi2True : fmi2False;
    }
    return (fmi2Status)status;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    Status status = OK;
    BEGIN_FUNCTION("fmi2GetString", MASK_GET)
    CHECK_ARRAYS("fmi2GetString", nvr, vr, value)
    for (size_t i = 0; i < nvr && status <= Warning; i++) {
        size_t index = i;
        status = getString(comp, vr[i], value, i + 1, &index);
    }
    return (fmi2Status)status;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    Status status = OK;
    BEGIN_FUNCTION("fmi2SetReal", ANY_STATE)
    CHECK_ARRAYS("fmi2SetReal", nvr, vr, value)
    for (size_t i = 0; i < nvr && status <= Warning; i++) {
        size_t index = i;
        status = setFloat64(comp, vr[i], value, i + 1, &index);
    }
    return (fmi2Status)status;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    Status status = OK;
    BEGIN_FUNCTION("fmi2SetInteger", ANY_STATE)
    CHECK_ARRAYS("fmi2SetInteger", nvr, vr, value)
    for (size_t i = 0; i < nvr && status <= Warning; i++) {
        int64_t v = value[i];
        size_t index = 0;
        status = setInt64(comp, vr[i], &v, 1, &index);
    }
    return (fmi2Status)status;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    Status status = OK;
    BEGIN_FUNCTION("fmi2SetBoolean", ANY_STATE)
    CHECK_ARRAYS("fmi2SetBoolean", nvr, vr, value)
    for (size_t i = 0; i < nvr && status <= Warning; i++) {
        bool v = value[i] != fmi2False;
        size_t index = 0;
        status = setBoolean(comp, vr[i], &v, 1, &index);
    }
    return (fmi2Status)status;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    Status status = OK;
    BEGIN_FUNCTION("fmi2SetString", ANY_STATE)
    CHECK_ARRAYS("fmi2SetString", nvr, vr, value)
    for (size_t i = 0; i < nvr && status <= Warning; i++) {
        size_t index = i;
        status = setString(comp, vr[i], value, i + 1, &index);
    }
    return (fmi2Status)status;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN_FUNCTION("fmi2GetFMUstate", ANY_STATE)
    if (!FMUstate) {
        logError(comp, "fmi2GetFMUstate: FMUstate must not be NULL.");
        return fmi2Error;
    }
    return (fmi2Status)getFMUState(comp, FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    BEGIN_FUNCTION("fmi2SetFMUstate", ANY_STATE)
    return (fmi2Status)setFMUState(comp, FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN_FUNCTION("fmi2FreeFMUstate", ANY_STATE)
    return (fmi2Status)freeFMUState(comp, FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    BEGIN_FUNCTION("fmi2SerializedFMUstateSize", ANY_STATE)
    if (!size) {
        logError(comp, "fmi2SerializedFMUstateSize: size must not be NULL.");
        return fmi2Error;
    }
    return (fmi2Status)serializedFMUStateSize(comp, FMUstate, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                 fmi2Byte serializedState[], size_t size) {
    BEGIN_FUNCTION("fmi2SerializeFMUstate", ANY_STATE)
    if (!serializedState) {
        logError(comp, "fmi2SerializeFMUstate: serializedState must not be NULL.");
        return fmi2Error;
    }
    return (fmi2Status)serializeFMUState(comp, FMUstate, (unsigned char *)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *FMUstate) {
    BEGIN_FUNCTION("fmi2DeSerializeFMUstate", ANY_STATE)
    if (!serializedState || !FMUstate) {
        logError(comp, "fmi2DeSerializeFMUstate: serializedState and FMUstate must not be NULL.");
        return fmi2Error;
    }
    return (fmi2Status)deserializeFMUState(comp, (const unsigned char *)serializedState, size,
                                           FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    NOT_SUPPORTED("fmi2GetDirectionalDerivative", "providesDirectionalDerivative is false");
}

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    NOT_SUPPORTED("fmi2EnterEventMode", NO_ME);
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo) {
    (void)eventInfo;
    NOT_SUPPORTED("fmi2NewDiscreteStates", NO_ME);
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    NOT_SUPPORTED("fmi2EnterContinuousTimeMode", NO_ME);
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c,
                                       fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    NOT_SUPPORTED("fmi2CompletedIntegratorStep", NO_ME);
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    (void)time;
    NOT_SUPPORTED("fmi2SetTime", NO_ME);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    (void)x;
    (void)nx;
    NOT_SUPPORTED("fmi2SetContinuousStates", NO_ME);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    (void)derivatives;
    (void)nx;
    NOT_SUPPORTED("fmi2GetDerivatives", NO_ME);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    (void)eventIndicators;
    (void)ni;
    NOT_SUPPORTED("fmi2GetEventIndicators", NO_ME);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    (void)x;
    (void)nx;
    NOT_SUPPORTED("fmi2GetContinuousStates", NO_ME);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[],
                                             size_t nx) {
    (void)x_nominal;
    (void)nx;
    NOT_SUPPORTED("fmi2GetNominalsOfContinuousStates", NO_ME);
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[]) {
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    NOT_SUPPORTED("fmi2SetRealInputDerivatives", "canInterpolateInputs is false");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[]) {
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    NOT_SUPPORTED("fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    BEGIN_FUNCTION("fmi2DoStep", StepMode)
    (void)noSetFMUStatePriorToCurrentPoint;
    return (fmi2Status)doStep(comp, currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    NOT_SUPPORTED("fmi2CancelStep", "fmi2DoStep never returns fmi2Pending");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s;
    (void)value;
    NOT_SUPPORTED("fmi2GetStatus", "fmi2DoStep never returns fmi2Pending");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    BEGIN_FUNCTION("fmi2GetRealStatus", StepMode | Terminated)
    if (s != fmi2LastSuccessfulTime || !value) {
        logError(comp, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is available.");
        return fmi2Discard;
    }
    *value = comp->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s;
    (void)value;
    NOT_SUPPORTED("fmi2GetIntegerStatus", "there is no integer status");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    BEGIN_FUNCTION("fmi2GetBooleanStatus", StepMode | Terminated)
    if (s != fmi2Terminated || !value) {
        logError(comp, "fmi2GetBooleanStatus: only fmi2Terminated is available.");
        return fmi2Discard;
    }
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s;
    (void)value;
    NOT_SUPPORTED("fmi2GetStringStatus", "there is no string status");
}
