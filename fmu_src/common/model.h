#ifndef MODEL_H
#define MODEL_H

/* The model instance shared by the FMI 2 and FMI 3 API layers, and the functions every model
   implements (in its model.c). Models never include the FMI headers. */

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "config.h"

typedef enum {
    FMIVersion2 = 2,
    FMIVersion3 = 3
} FMIVersion;

/* same order as fmi2Status and fmi3Status */
typedef enum {
    OK,
    Warning,
    Discard,
    Error,
    Fatal
} Status;

typedef enum {
    StartAndEnd        = 1 << 0,
    Instantiated       = 1 << 1,
    ConfigurationMode  = 1 << 2,
    InitializationMode = 1 << 3,
    StepMode           = 1 << 4,
    Terminated         = 1 << 5
} ModelState;

#define ANY_STATE (Instantiated | ConfigurationMode | InitializationMode | StepMode | Terminated)

typedef enum {
    LogEvents        = 1 << 0,
    LogStatusWarning = 1 << 1,
    LogStatusError   = 1 << 2,
    LogCalls         = 1 << 3
} LogCategory;

#define ALL_LOG_CATEGORIES (LogEvents | LogStatusWarning | LogStatusError | LogCalls)

/* who may set a variable, and when (see allowedToSet() in cosimulation.c) */
typedef enum {
    KindParameter,
    KindTunableParameter,
    KindStructuralParameter,
    KindInput,
    KindOutput,
    KindIndependent
} VariableKind;

struct ModelInstance;

typedef void HostCallback(void);
typedef void LogAdapter(const struct ModelInstance *comp, Status status, const char *category,
                        const char *message);
typedef void *HostAllocate(size_t nobj, size_t size);
typedef void HostFree(void *obj);

typedef struct ModelInstance {
    uint32_t magic;              /* INSTANCE_MAGIC while live (cosimulation.c, isInstance) */
    FMIVersion fmiVersion;
    char *instanceName;
    char *resourcePath;          /* resources folder with a trailing separator, or NULL */
    void *environment;           /* the importer's componentEnvironment / instanceEnvironment */
    HostCallback *hostLogger;    /* the importer's logger, called back through logAdapter */
    LogAdapter *logAdapter;
    HostAllocate *hostAllocate;  /* NULL: calloc / free */
    HostFree *hostFree;
    unsigned int logCategories;
    ModelState state;
    double time;
    bool isDirtyValues;
    ModelData modelData;
} ModelInstance;

/* implemented by the model */
void setStartValues(ModelInstance *comp);
Status configure(ModelInstance *comp);
Status startRun(ModelInstance *comp);
Status calculateValues(ModelInstance *comp);

Status getFloat64(ModelInstance *comp, ValueReference vr, double values[], size_t nValues,
                  size_t *index);
/* FMI 2: the elements vr[0..nvr) at once (consecutive references are copied in runs) */
Status getFloat64Elements(ModelInstance *comp, const ValueReference vr[], size_t nvr,
                          double values[]);
Status setFloat64(ModelInstance *comp, ValueReference vr, const double values[], size_t nValues,
                  size_t *index);
Status getInt64(ModelInstance *comp, ValueReference vr, int64_t values[], size_t nValues,
                size_t *index);
Status setInt64(ModelInstance *comp, ValueReference vr, const int64_t values[], size_t nValues,
                size_t *index);
Status getUInt64(ModelInstance *comp, ValueReference vr, uint64_t values[], size_t nValues,
                 size_t *index);
Status setUInt64(ModelInstance *comp, ValueReference vr, const uint64_t values[], size_t nValues,
                 size_t *index);
Status getBoolean(ModelInstance *comp, ValueReference vr, bool values[], size_t nValues,
                  size_t *index);
Status setBoolean(ModelInstance *comp, ValueReference vr, const bool values[], size_t nValues,
                  size_t *index);
Status getString(ModelInstance *comp, ValueReference vr, const char *values[], size_t nValues,
                 size_t *index);
Status setString(ModelInstance *comp, ValueReference vr, const char *const values[],
                 size_t nValues, size_t *index);

void freeModelData(ModelInstance *comp, ModelData *data);
Status copyModelData(ModelInstance *comp, ModelData *dst, const ModelData *src);

typedef struct {
    unsigned char *data;     /* NULL: only count */
    const unsigned char *input;
    size_t size;
    size_t position;
    bool failed;
} ByteStream;

bool isBoolean(const bool *value);
void writeBytes(ByteStream *stream, const void *data, size_t size);
bool readBytes(ByteStream *stream, void *data, size_t size);
void serializeModelData(const ModelData *data, ByteStream *stream);
Status deserializeModelData(ModelInstance *comp, ModelData *data, ByteStream *stream);

#endif /* MODEL_H */
