#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cosimulation.h"

#define FMU_STATE_MAGIC 0x52495346u
/* An instance starts with INSTANCE_MAGIC from instantiation until it is freed; then
   FREED_INSTANCE_MAGIC is written over it. API calls check it (isInstance) so that a freed
   instance, an FMU state or some other pointer passed as the instance is refused instead of
   used. Best effort: once freed, the block belongs to the allocator, which may write its own
   bookkeeping over the magic (still refused) or hand the block out again (an instance
   instantiated at the same address is live again: a stale handle then reaches it). Reading the
   magic of a freed block is itself a use after free, which ASan and valgrind report. */
#define INSTANCE_MAGIC 0x52495349u        /* "RISI" */
#define FREED_INSTANCE_MAGIC 0x44454144u  /* "DEAD" */
#define FMU_STATE_FORMAT 3u   /* 3: the FMI version in the header, no trailing bytes */
#define LOG_BUFFER_SIZE 2048

typedef struct {
    uint32_t magic;
    ModelState state;
    double time;
    bool isDirtyValues;
    ModelData modelData;
} FMUState;

static const struct {
    LogCategory category;
    const char *name;
} logCategoryNames[] = {
    {LogEvents, "logEvents"},
    {LogStatusWarning, "logStatusWarning"},
    {LogStatusError, "logStatusError"},
    {LogCalls, "logCalls"}
};

#define N_LOG_CATEGORIES (sizeof(logCategoryNames) / sizeof(logCategoryNames[0]))

void *allocateMemory(const ModelInstance *comp, size_t nobj, size_t size) {
    if (nobj == 0 || size == 0) {
        nobj = 1;
        size = 1;
    }
    return comp->hostAllocate ? comp->hostAllocate(nobj, size) : calloc(nobj, size);
}

void freeMemory(const ModelInstance *comp, void *obj) {
    HostFree *hostFree = comp->hostFree;
    if (!obj) {
        return;
    }
    if (hostFree) {
        hostFree(obj);
    } else {
        free(obj);
    }
}

char *duplicateString(const ModelInstance *comp, const char *string) {
    size_t length = strlen(string);
    char *copy = allocateMemory(comp, length + 1, 1);
    if (copy) {
        memcpy(copy, string, length + 1);
    }
    return copy;
}

void logMessage(const ModelInstance *comp, Status status, LogCategory category,
                const char *format, ...) {
    char message[LOG_BUFFER_SIZE];
    const char *name = "logEvents";
    va_list args;

    if (!comp || !comp->logAdapter || !comp->hostLogger || !(comp->logCategories & category)) {
        return;
    }
    for (size_t i = 0; i < N_LOG_CATEGORIES; i++) {
        if (logCategoryNames[i].category == category) {
            name = logCategoryNames[i].name;
        }
    }
    va_start(args, format);
    vsnprintf(message, sizeof(message), format, args);
    va_end(args);
    comp->logAdapter(comp, status, name, message);
}

Status setDebugLogging(ModelInstance *comp, bool loggingOn, size_t nCategories,
                       const char *const categories[]) {
    unsigned int selected = 0;

    if (nCategories == 0) {
        comp->logCategories = loggingOn ? ALL_LOG_CATEGORIES : 0;
        return OK;
    }
    if (!categories) {
        logError(comp, "SetDebugLogging: categories[] must not be NULL when nCategories > 0.");
        return Error;
    }
    for (size_t i = 0; i < nCategories; i++) {
        size_t j = 0;
        while (j < N_LOG_CATEGORIES && (!categories[i]
               || strcmp(categories[i], logCategoryNames[j].name) != 0)) {
            j++;
        }
        if (j == N_LOG_CATEGORIES) {
            logError(comp, "SetDebugLogging: unknown log category \"%s\"; the categories are "
                     "logEvents, logStatusWarning, logStatusError and logCalls.",
                     categories[i] ? categories[i] : "(null)");
            return Error;
        }
        selected |= (unsigned int)logCategoryNames[j].category;
    }
    if (loggingOn) {
        comp->logCategories |= selected;
    } else {
        comp->logCategories &= ~selected;
    }
    return OK;
}

const char *stateName(ModelState state) {
    switch (state) {
        case StartAndEnd: return "Start and End";
        case Instantiated: return "Instantiated";
        case ConfigurationMode: return "Configuration Mode";
        case InitializationMode: return "Initialization Mode";
        case StepMode: return "Step Mode";
        case Terminated: return "Terminated";
    }
    return "an unknown state";
}

static void describeStates(unsigned int states, char *text, size_t size) {
    static const ModelState all[] = {
        Instantiated, ConfigurationMode, InitializationMode, StepMode, Terminated
    };
    text[0] = '\0';
    for (size_t i = 0; i < sizeof(all) / sizeof(all[0]); i++) {
        if (states & all[i]) {
            size_t used = strlen(text);
            snprintf(text + used, size - used, "%s%s", used ? ", " : "", stateName(all[i]));
        }
    }
}

bool allowedState(ModelInstance *comp, unsigned int states, const char *function) {
    char allowed[160];
    if (comp->state & states) {
        return true;
    }
    describeStates(states, allowed, sizeof(allowed));
    logError(comp, "%s must not be called in %s state (allowed in: %s).", function,
             stateName(comp->state), allowed);
    return false;
}

bool allowedToSet(ModelInstance *comp, VariableKind kind, const char *name) {
    unsigned int states;
    const char *what;
    char allowed[160];

    switch (kind) {
        case KindParameter:
            states = Instantiated | InitializationMode;
            what = "a fixed parameter";
            break;
        case KindTunableParameter:
            states = Instantiated | InitializationMode | StepMode;
            what = "a tunable parameter";
            break;
        case KindStructuralParameter:
            states = comp->fmiVersion == FMIVersion3 ? ConfigurationMode
                                                     : Instantiated | InitializationMode;
            what = "a structural parameter";
            break;
        case KindInput:
            states = InitializationMode | StepMode;
            what = "an input";
            break;
        default:
            logError(comp, "Variable %s is %s and cannot be set.", name,
                     kind == KindOutput ? "an output" : "the independent variable");
            return false;
    }
    if (comp->state & states) {
        return true;
    }
    describeStates(states, allowed, sizeof(allowed));
    logError(comp, "Variable %s is %s and cannot be set in %s state (only in: %s).", name, what,
             stateName(comp->state), allowed);
    return false;
}

ModelInstance *createModelInstance(const ModelInstance *prototype,
                                   const char *instantiationToken, const char *resourcePath) {
    ModelInstance *comp;

    if (!instantiationToken || strcmp(instantiationToken, INSTANTIATION_TOKEN) != 0) {
        logError(prototype, "Wrong GUID / instantiationToken \"%s\"; this FMU expects \"%s\".",
                 instantiationToken ? instantiationToken : "(null)", INSTANTIATION_TOKEN);
        return NULL;
    }
    comp = allocateMemory(prototype, 1, sizeof(ModelInstance));
    if (!comp) {
        logError(prototype, "Out of memory while instantiating.");
        return NULL;
    }
    memset(comp, 0, sizeof(*comp));
    *comp = *prototype;
    comp->instanceName = duplicateString(prototype, prototype->instanceName);
    comp->resourcePath = resourcePath ? duplicateString(prototype, resourcePath) : NULL;
    if (!comp->instanceName || (resourcePath && !comp->resourcePath)) {
        logError(prototype, "Out of memory while instantiating.");
        freeMemory(prototype, comp->instanceName);
        freeMemory(prototype, comp->resourcePath);
        freeMemory(prototype, comp);
        return NULL;
    }
    comp->state = Instantiated;
    comp->time = 0.0;
    comp->isDirtyValues = true;
    setStartValues(comp);
    comp->magic = INSTANCE_MAGIC;
    logEvent(comp, "Instantiated (resources: %s).", comp->resourcePath ? comp->resourcePath
                                                                        : "none given");
    return comp;
}

bool isInstance(const ModelInstance *comp) {
    return comp && comp->magic == INSTANCE_MAGIC;
}

void freeModelInstance(ModelInstance *comp) {
    ModelInstance host = *comp;
    /* first, so that a call from within the host's freeMemory is refused too; volatile, so
       that the compiler keeps this store to a block that is about to be freed */
    *(volatile uint32_t *)&comp->magic = FREED_INSTANCE_MAGIC;
    freeModelData(comp, &comp->modelData);
    freeMemory(&host, comp->instanceName);
    freeMemory(&host, comp->resourcePath);
    freeMemory(&host, comp);
}

Status resetModelInstance(ModelInstance *comp) {
    freeModelData(comp, &comp->modelData);
    setStartValues(comp);
    comp->state = Instantiated;
    comp->time = 0.0;
    comp->isDirtyValues = true;
    return OK;
}

Status evaluate(ModelInstance *comp) {
    Status status;
    if (!comp->isDirtyValues) {
        return OK;
    }
    status = calculateValues(comp);
    if (status <= Warning) {
        comp->isDirtyValues = false;
    }
    return status;
}

Status enterConfigurationMode(ModelInstance *comp) {
    comp->state = ConfigurationMode;
    return OK;
}

Status exitConfigurationMode(ModelInstance *comp) {
    comp->state = Instantiated;
    return OK;
}

Status enterInitializationMode(ModelInstance *comp, double startTime) {
    if (!isfinite(startTime)) {
        logError(comp, "The start time must be finite, got %g.", startTime);
        return Error;
    }
    comp->time = startTime;
    comp->isDirtyValues = true;
    comp->state = InitializationMode;
    return OK;
}

Status exitInitializationMode(ModelInstance *comp) {
    Status status = startRun(comp);
    if (status > Warning) {
        return status;
    }
    comp->state = StepMode;
    return status;
}

Status terminate(ModelInstance *comp) {
    comp->state = Terminated;
    return OK;
}

Status doStep(ModelInstance *comp, double currentCommunicationPoint,
              double communicationStepSize) {
    Status status;
    double tolerance;

    if (!(communicationStepSize > 0.0) || !isfinite(communicationStepSize)) {
        logError(comp, "The communication step size must be positive and finite, got %.17g s.",
                 communicationStepSize);
        return Error;
    }
    tolerance = 1e-6 * communicationStepSize + 4.0 * DBL_EPSILON * fabs(comp->time);
    if (!(fabs(currentCommunicationPoint - comp->time) <= tolerance)) {
        logError(comp, "Expected currentCommunicationPoint = %.17g s (the FMU's current time) "
                 "but got %.17g s.", comp->time, currentCommunicationPoint);
        return Error;
    }
    if (!isfinite(currentCommunicationPoint + communicationStepSize)) {
        logError(comp, "The step from %.17g s by %.17g s would end at a time that is not "
                 "finite.", currentCommunicationPoint, communicationStepSize);
        return Error;
    }
    status = evaluate(comp);
    if (status > Warning) {
        return status;
    }
    comp->time = currentCommunicationPoint + communicationStepSize;
    comp->isDirtyValues = true;
    return status;
}

static FMUState *checkedState(ModelInstance *comp, const void *state, const char *function) {
    FMUState *s = (FMUState *)state;
    if (!s || s->magic != FMU_STATE_MAGIC) {
        logError(comp, "%s: the FMU state is NULL or was not created by this FMU.", function);
        return NULL;
    }
    return s;
}

Status getFMUState(ModelInstance *comp, void **state) {
    FMUState *s = (FMUState *)*state;
    bool created = false;

    if (s) {
        if (!checkedState(comp, s, "GetFMUState")) {
            return Error;
        }
        freeModelData(comp, &s->modelData);
    } else {
        s = allocateMemory(comp, 1, sizeof(FMUState));
        if (!s) {
            logError(comp, "GetFMUState: out of memory.");
            return Error;
        }
        created = true;
    }
    s->magic = FMU_STATE_MAGIC;
    s->state = comp->state;
    s->time = comp->time;
    s->isDirtyValues = comp->isDirtyValues;
    if (copyModelData(comp, &s->modelData, &comp->modelData) != OK) {
        if (created) {
            freeMemory(comp, s);
        } else {
            s->magic = 0;
        }
        logError(comp, "GetFMUState: out of memory.");
        return Error;
    }
    *state = s;
    return OK;
}

Status setFMUState(ModelInstance *comp, const void *state) {
    const FMUState *s = checkedState(comp, state, "SetFMUState");
    ModelData copy;

    if (!s) {
        return Error;
    }
    if (copyModelData(comp, &copy, &s->modelData) != OK) {
        logError(comp, "SetFMUState: out of memory.");
        return Error;
    }
    freeModelData(comp, &comp->modelData);
    comp->modelData = copy;
    comp->state = s->state;
    comp->time = s->time;
    comp->isDirtyValues = s->isDirtyValues;
    return OK;
}

Status freeFMUState(ModelInstance *comp, void **state) {
    FMUState *s;
    if (!state || !*state) {
        return OK;
    }
    s = checkedState(comp, *state, "FreeFMUState");
    if (!s) {
        return Error;
    }
    freeModelData(comp, &s->modelData);
    s->magic = 0;
    freeMemory(comp, s);
    *state = NULL;
    return OK;
}

void writeBytes(ByteStream *stream, const void *data, size_t size) {
    if (size == 0) {
        return;
    }
    if (stream->data) {
        if (stream->failed || size > stream->size - stream->position) {
            stream->failed = true;
            return;
        }
        memcpy(stream->data + stream->position, data, size);
    }
    stream->position += size;
}

bool readBytes(ByteStream *stream, void *data, size_t size) {
    if (size == 0) {
        return !stream->failed;
    }
    if (stream->failed || size > stream->size - stream->position) {
        stream->failed = true;
        return false;
    }
    memcpy(data, stream->input + stream->position, size);
    stream->position += size;
    return true;
}

/* the header: magic, format, the FMI version of the FMU that wrote it, sizeof(ModelData) */
static void serializeState(const ModelInstance *comp, const FMUState *s, ByteStream *stream) {
    const uint32_t header[3] = {FMU_STATE_MAGIC, FMU_STATE_FORMAT, (uint32_t)comp->fmiVersion};
    const uint64_t modelDataSize = sizeof(ModelData);
    writeBytes(stream, header, sizeof(header));
    writeBytes(stream, &modelDataSize, sizeof(modelDataSize));
    writeBytes(stream, &s->state, sizeof(s->state));
    writeBytes(stream, &s->time, sizeof(s->time));
    writeBytes(stream, &s->isDirtyValues, sizeof(s->isDirtyValues));
    serializeModelData(&s->modelData, stream);
}

Status serializedFMUStateSize(ModelInstance *comp, const void *state, size_t *size) {
    const FMUState *s = checkedState(comp, state, "SerializedFMUStateSize");
    ByteStream stream = {NULL, NULL, 0, 0, false};
    if (!s) {
        return Error;
    }
    serializeState(comp, s, &stream);
    *size = stream.position;
    return OK;
}

Status serializeFMUState(ModelInstance *comp, const void *state, unsigned char buffer[],
                         size_t size) {
    const FMUState *s = checkedState(comp, state, "SerializeFMUState");
    ByteStream stream = {buffer, NULL, size, 0, false};
    if (!s) {
        return Error;
    }
    serializeState(comp, s, &stream);
    if (stream.failed) {
        logError(comp, "SerializeFMUState: the buffer of %zu bytes is too small.", size);
        return Error;
    }
    return OK;
}

static bool isModelState(ModelState state) {
    return state == Instantiated || state == ConfigurationMode || state == InitializationMode
           || state == StepMode || state == Terminated;
}

/* a bool read from bytes must hold 0 or 1 before it is used (anything else is undefined) */
bool isBoolean(const bool *value) {
    unsigned char byte;
    memcpy(&byte, value, 1);
    return byte <= 1;
}

Status deserializeFMUState(ModelInstance *comp, const unsigned char buffer[], size_t size,
                           void **state) {
    ByteStream stream = {NULL, buffer, size, 0, false};
    uint32_t header[3] = {0, 0, 0};
    uint64_t modelDataSize = 0;
    FMUState *s;
    FMUState loaded;

    memset(&loaded, 0, sizeof(loaded));
    if (!readBytes(&stream, header, sizeof(header))
        || !readBytes(&stream, &modelDataSize, sizeof(modelDataSize))
        || header[0] != FMU_STATE_MAGIC || header[1] != FMU_STATE_FORMAT
        || header[2] != (uint32_t)comp->fmiVersion || modelDataSize != sizeof(ModelData)
        || !readBytes(&stream, &loaded.state, sizeof(loaded.state))
        || !readBytes(&stream, &loaded.time, sizeof(loaded.time))
        || !readBytes(&stream, &loaded.isDirtyValues, sizeof(loaded.isDirtyValues))) {
        logError(comp, "DeserializeFMUState: not a serialized state of this FMU build (FMI %d, "
                 "format %u, %zu bytes of model data).", (int)comp->fmiVersion, FMU_STATE_FORMAT,
                 sizeof(ModelData));
        return Error;
    }
    if (!isModelState(loaded.state) || !isBoolean(&loaded.isDirtyValues) || !isfinite(loaded.time)
        || deserializeModelData(comp, &loaded.modelData, &stream) != OK) {
        logError(comp, "DeserializeFMUState: the serialized state is corrupt.");
        return Error;
    }
    if (stream.position != size) {
        freeModelData(comp, &loaded.modelData);
        logError(comp, "DeserializeFMUState: %zu bytes follow the serialized state.",
                 size - stream.position);
        return Error;
    }
    s = (FMUState *)*state;
    if (s) {
        if (!checkedState(comp, s, "DeserializeFMUState")) {
            freeModelData(comp, &loaded.modelData);
            return Error;
        }
        freeModelData(comp, &s->modelData);
    } else {
        s = allocateMemory(comp, 1, sizeof(FMUState));
        if (!s) {
            freeModelData(comp, &loaded.modelData);
            logError(comp, "DeserializeFMUState: out of memory.");
            return Error;
        }
    }
    loaded.magic = FMU_STATE_MAGIC;
    *s = loaded;
    *state = s;
    return OK;
}
