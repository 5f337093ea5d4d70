/* FMI 3.0 co-simulation API: translates the calls to cosimulation.c and the model.
   No function prefix is defined here, so a from-source build exports the plain fmi3 names
   unless the importer defines FMI3_FUNCTION_PREFIX itself. */

#include <string.h>

#include "fmi3Functions.h"

#include "cosimulation.h"

/* NULL, a freed instance or a foreign pointer: Error without a message (the logger is in the
   instance, and the FMU keeps no global state to find another one) */
#define BEGIN_FUNCTION(NAME, MASK) \
    ModelInstance *comp = (ModelInstance *)instance; \
    if (!isInstance(comp)) { \
        return fmi3Error; \
    } \
    logCall(comp, "%s", NAME); \
    if (!allowedState(comp, MASK, NAME)) { \
        return fmi3Error; \
    }

#define CHECK_ARRAYS(NAME) \
    if (nValueReferences > 0 && (!valueReferences || (nValues > 0 && !values))) { \
        logError(comp, "%s: valueReferences[] and values[] must not be NULL.", NAME); \
        return fmi3Error; \
    }

#define NOT_SUPPORTED(NAME, WHY) \
    ModelInstance *comp = (ModelInstance *)instance; \
    if (isInstance(comp)) { \
        logError(comp, "%s is not supported: %s.", NAME, WHY); \
    } \
    return fmi3Error

#define NO_EVENTS "this FMU implements co-simulation without event mode or clocks"
#define NO_ME "this FMU implements co-simulation only"

#define CHECK_COUNT(NAME, INDEX) \
    if (status <= Warning && (INDEX) != nValues) { \
        logError(comp, "%s: expected nValues = %zu but got %zu.", NAME, (INDEX), nValues); \
        status = Error; \
    }

#define ACCESS_VARIABLES(NAME, FUNCTION, VALUES) \
    Status status = OK; \
    size_t index = 0; \
    CHECK_ARRAYS(NAME) \
    for (size_t i = 0; i < nValueReferences && status <= Warning; i++) { \
        Status s = FUNCTION(comp, valueReferences[i], VALUES, nValues, &index); \
        status = s > status ? s : status; \
    } \
    CHECK_COUNT(NAME, index) \
    return (fmi3Status)status

#define GET_STATES (Instantiated | ConfigurationMode | InitializationMode | StepMode | Terminated)

/* getters and setters of the types this FMU has no variables of */
#define NO_VARIABLES(FUNCTION, NAME, TYPE, QUALIFIER) \
    fmi3Status FUNCTION(fmi3Instance instance, const fmi3ValueReference valueReferences[], \
                        size_t nValueReferences, QUALIFIER TYPE values[], size_t nValues) { \
        BEGIN_FUNCTION(NAME, ANY_STATE) \
        (void)valueReferences; \
        (void)values; \
        (void)nValues; \
        if (nValueReferences > 0) { \
            logError(comp, "%s: this FMU has no variables of this type.", NAME); \
            return fmi3Error; \
        } \
        return fmi3OK; \
    }

static void logAdapter(const ModelInstance *comp, Status status, const char *category,
                       const char *message) {
    fmi3LogMessageCallback callback = (fmi3LogMessageCallback)comp->hostLogger;
    callback(comp->environment, (fmi3Status)status, category, message);
}

static void initPrototype(ModelInstance *prototype, fmi3String instanceName,
                          fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                          fmi3LogMessageCallback logCallback) {
    memset(prototype, 0, sizeof(*prototype));
    prototype->fmiVersion = FMIVersion3;
    prototype->instanceName = (char *)(instanceName ? instanceName : "");
    prototype->environment = instanceEnvironment;
    prototype->hostLogger = (HostCallback *)logCallback;
    prototype->logAdapter = logAdapter;
    prototype->logCategories = loggingOn ? ALL_LOG_CATEGORIES : 0;
}

const char *fmi3GetVersion(void) {
    return fmi3Version;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    BEGIN_FUNCTION("fmi3SetDebugLogging", ANY_STATE)
    return (fmi3Status)setDebugLogging(comp, loggingOn, nCategories, categories);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                          fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logCallback) {
    ModelInstance prototype;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    initPrototype(&prototype, instanceName, loggingOn, instanceEnvironment, logCallback);
    logError(&prototype, "fmi3InstantiateModelExchange: " NO_ME ".");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName,
                                         fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logCallback,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    ModelInstance prototype;
    ModelInstance *comp;
    char *resources = NULL;

    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    initPrototype(&prototype, instanceName, loggingOn, instanceEnvironment, logCallback);
    logCall(&prototype, "fmi3InstantiateCoSimulation");
    if (!instanceName || !*instanceName) {
        logError(&prototype, "fmi3InstantiateCoSimulation: instanceName must be a non-empty "
                 "string.");
        return NULL;
    }
    if (eventModeUsed) {
        logError(&prototype, "fmi3InstantiateCoSimulation: eventModeUsed must be false (the "
                 "FMU declares hasEventMode=\"false\").");
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        logError(&prototype, "fmi3InstantiateCoSimulation: this FMU provides no intermediate "
                 "variables.");
        return NULL;
    }
    if (resourcePath && *resourcePath) {
        size_t length = strlen(resourcePath);
        char last = resourcePath[length - 1];
        resources = allocateMemory(&prototype, length + 2, 1);
        if (resources) {
            memcpy(resources, resourcePath, length + 1);
            if (last != '/' && last != '\\') {
                resources[length] = '/';
                resources[length + 1] = '\0';
            }
        }
    }
    comp = createModelInstance(&prototype, instantiationToken, resources);
    freeMemory(&prototype, resources);
    return comp;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName,
                                               fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logCallback,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    ModelInstance prototype;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    initPrototype(&prototype, instanceName, loggingOn, instanceEnvironment, logCallback);
    logError(&prototype, "fmi3InstantiateScheduledExecution: " NO_ME ".");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    ModelInstance *comp = (ModelInstance *)instance;
    if (!isInstance(comp)) {    /* NULL, freed before or foreign: nothing to free */
        return;
    }
    logCall(comp, "fmi3FreeInstance");
    freeModelInstance(comp);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    BEGIN_FUNCTION("fmi3EnterInitializationMode", Instantiated)
    (void)toleranceDefined;
    (void)tolerance;
    if (stopTimeDefined && !(stopTime >= startTime)) {
        logError(comp, "fmi3EnterInitializationMode: stopTime %g is before startTime %g.",
                 stopTime, startTime);
        return fmi3Error;
    }
    return (fmi3Status)enterInitializationMode(comp, startTime);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    BEGIN_FUNCTION("fmi3ExitInitializationMode", InitializationMode)
    return (fmi3Status)exitInitializationMode(comp);
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    NOT_SUPPORTED("fmi3EnterEventMode", NO_EVENTS);
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    BEGIN_FUNCTION("fmi3Terminate", StepMode)
    return (fmi3Status)terminate(comp);
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    BEGIN_FUNCTION("fmi3Reset", ANY_STATE)
    return (fmi3Status)resetModelInstance(comp);
}

NO_VARIABLES(fmi3GetFloat32, "fmi3GetFloat32", fmi3Float32, )
NO_VARIABLES(fmi3GetInt8, "fmi3GetInt8", fmi3Int8, )
NO_VARIABLES(fmi3GetUInt8, "fmi3GetUInt8", fmi3UInt8, )
NO_VARIABLES(fmi3GetInt16, "fmi3GetInt16", fmi3Int16, )
NO_VARIABLES(fmi3GetUInt16, "fmi3GetUInt16", fmi3UInt16, )
NO_VARIABLES(fmi3GetInt32, "fmi3GetInt32", fmi3Int32, )
NO_VARIABLES(fmi3GetUInt32, "fmi3GetUInt32", fmi3UInt32, )
NO_VARIABLES(fmi3SetFloat32, "fmi3SetFloat32", fmi3Float32, const)
NO_VARIABLES(fmi3SetInt8, "fmi3SetInt8", fmi3Int8, const)
NO_VARIABLES(fmi3SetUInt8, "fmi3SetUInt8", fmi3UInt8, const)
NO_VARIABLES(fmi3SetInt16, "fmi3SetInt16", fmi3Int16, const)
NO_VARIABLES(fmi3SetUInt16, "fmi3SetUInt16", fmi3UInt16, const)
NO_VARIABLES(fmi3SetInt32, "fmi3SetInt32", fmi3Int32, const)
NO_VARIABLES(fmi3SetUInt32, "fmi3SetUInt32", fmi3UInt32, const)

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3GetFloat64", GET_STATES)
    ACCESS_VARIABLES("fmi3GetFloat64", getFloat64, values);
}

fmi3Status fmi3GetInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int64 values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3GetInt64", GET_STATES)
    ACCESS_VARIABLES("fmi3GetInt64", getInt64, values);
}

fmi3Status fmi3GetUInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, fmi3UInt64 values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3GetUInt64", GET_STATES)
    ACCESS_VARIABLES("fmi3GetUInt64", getUInt64, values);
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, fmi3String values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3GetString", GET_STATES)
    ACCESS_VARIABLES("fmi3GetString", getString, values);
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Boolean values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3GetBoolean", GET_STATES)
    ACCESS_VARIABLES("fmi3GetBoolean", getBoolean, values);
}

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues) {
    BEGIN_FUNCTION("fmi3GetBinary", ANY_STATE)
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    if (nValueReferences > 0) {
        logError(comp, "fmi3GetBinary: this FMU has no Binary variables.");
        return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    NOT_SUPPORTED("fmi3GetClock", NO_EVENTS);
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3SetFloat64", ANY_STATE)
    ACCESS_VARIABLES("fmi3SetFloat64", setFloat64, values);
}

fmi3Status fmi3SetInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int64 values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3SetInt64", ANY_STATE)
    ACCESS_VARIABLES("fmi3SetInt64", setInt64, values);
}

fmi3Status fmi3SetUInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const fmi3UInt64 values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3SetUInt64", ANY_STATE)
    ACCESS_VARIABLES("fmi3SetUInt64", setUInt64, values);
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const fmi3String values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3SetString", ANY_STATE)
    ACCESS_VARIABLES("fmi3SetString", setString, values);
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Boolean values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3SetBoolean", ANY_STATE)
    ACCESS_VARIABLES("fmi3SetBoolean", setBoolean, values);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    BEGIN_FUNCTION("fmi3SetBinary", ANY_STATE)
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    if (nValueReferences > 0) {
        logError(comp, "fmi3SetBinary: this FMU has no Binary variables.");
        return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    NOT_SUPPORTED("fmi3SetClock", NO_EVENTS);
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference;
    (void)nDependencies;
    NOT_SUPPORTED("fmi3GetNumberOfVariableDependencies", "providesPerElementDependencies is "
                  "false; see ModelStructure");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    NOT_SUPPORTED("fmi3GetVariableDependencies", "providesPerElementDependencies is false; "
                  "see ModelStructure");
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN_FUNCTION("fmi3GetFMUState", ANY_STATE)
    if (!FMUState) {
        logError(comp, "fmi3GetFMUState: FMUState must not be NULL.");
        return fmi3Error;
    }
    return (fmi3Status)getFMUState(comp, FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    BEGIN_FUNCTION("fmi3SetFMUState", ANY_STATE)
    return (fmi3Status)setFMUState(comp, FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN_FUNCTION("fmi3FreeFMUState", ANY_STATE)
    return (fmi3Status)freeFMUState(comp, FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size) {
    BEGIN_FUNCTION("fmi3SerializedFMUStateSize", ANY_STATE)
    if (!size) {
        logError(comp, "fmi3SerializedFMUStateSize: size must not be NULL.");
        return fmi3Error;
    }
    return (fmi3Status)serializedFMUStateSize(comp, FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size) {
    BEGIN_FUNCTION("fmi3SerializeFMUState", ANY_STATE)
    if (!serializedState) {
        logError(comp, "fmi3SerializeFMUState: serializedState must not be NULL.");
        return fmi3Error;
    }
    return (fmi3Status)serializeFMUState(comp, FMUState, serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState) {
    BEGIN_FUNCTION("fmi3DeserializeFMUState", ANY_STATE)
    if (!serializedState || !FMUState) {
        logError(comp, "fmi3DeserializeFMUState: serializedState and FMUState must not be "
                 "NULL.");
        return fmi3Error;
    }
    return (fmi3Status)deserializeFMUState(comp, serializedState, size, FMUState);
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance,
                                        const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns,
                                        const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    NOT_SUPPORTED("fmi3GetDirectionalDerivative", "providesDirectionalDerivatives is false");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    NOT_SUPPORTED("fmi3GetAdjointDerivative", "providesAdjointDerivatives is false");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    BEGIN_FUNCTION("fmi3EnterConfigurationMode", Instantiated)
    return (fmi3Status)enterConfigurationMode(comp);
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    BEGIN_FUNCTION("fmi3ExitConfigurationMode", ConfigurationMode)
    return (fmi3Status)exitConfigurationMode(comp);
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    (void)qualifiers;
    NOT_SUPPORTED("fmi3GetIntervalDecimal", NO_EVENTS);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    NOT_SUPPORTED("fmi3GetIntervalFraction", NO_EVENTS);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance,
                               const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    NOT_SUPPORTED("fmi3GetShiftDecimal", NO_EVENTS);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance,
                                const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    NOT_SUPPORTED("fmi3GetShiftFraction", NO_EVENTS);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    NOT_SUPPORTED("fmi3SetIntervalDecimal", NO_EVENTS);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    NOT_SUPPORTED("fmi3SetIntervalFraction", NO_EVENTS);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance,
                               const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    NOT_SUPPORTED("fmi3SetShiftDecimal", NO_EVENTS);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance,
                                const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    NOT_SUPPORTED("fmi3SetShiftFraction", NO_EVENTS);
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    NOT_SUPPORTED("fmi3EvaluateDiscreteStates", NO_EVENTS);
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance,
                                    fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate;
    (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined;
    (void)nextEventTime;
    NOT_SUPPORTED("fmi3UpdateDiscreteStates", NO_EVENTS);
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    NOT_SUPPORTED("fmi3EnterContinuousTimeMode", NO_ME);
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    NOT_SUPPORTED("fmi3CompletedIntegratorStep", NO_ME);
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    (void)time;
    NOT_SUPPORTED("fmi3SetTime", NO_ME);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    (void)continuousStates;
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3SetContinuousStates", NO_ME);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    (void)derivatives;
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetContinuousStateDerivatives", NO_ME);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators) {
    (void)eventIndicators;
    (void)nEventIndicators;
    NOT_SUPPORTED("fmi3GetEventIndicators", NO_ME);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    (void)continuousStates;
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetContinuousStates", NO_ME);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
    (void)nominals;
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetNominalsOfContinuousStates", NO_ME);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    (void)nEventIndicators;
    NOT_SUPPORTED("fmi3GetNumberOfEventIndicators", NO_ME);
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetNumberOfContinuousStates", NO_ME);
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    NOT_SUPPORTED("fmi3EnterStepMode", NO_EVENTS " (Step Mode follows Initialization Mode "
                  "directly)");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    NOT_SUPPORTED("fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    Status status;
    BEGIN_FUNCTION("fmi3DoStep", StepMode)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!eventHandlingNeeded || !terminateSimulation || !earlyReturn || !lastSuccessfulTime) {
        logError(comp, "fmi3DoStep: the output arguments must not be NULL.");
        return fmi3Error;
    }
    status = doStep(comp, currentCommunicationPoint, communicationStepSize);
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = comp->time;
    return (fmi3Status)status;
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference;
    (void)activationTime;
    NOT_SUPPORTED("fmi3ActivateModelPartition", NO_ME);
}
