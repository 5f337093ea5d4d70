#include <math.h>
#include <string.h>

#include "cosimulation.h"
#include "model.h"
#include "table.h"

/* The model data's memory (the table and the file name): deep copies and (de)serialization
   for the FMU state functions. */

void freeModelData(ModelInstance *comp, ModelData *data) {
    freeMemory(comp, data->rows);
    freeMemory(comp, data->trajectory_file);
    data->rows = NULL;
    data->rowCount = 0;
    data->trajectory_file = NULL;
    data->isConfigured = false;
}

Status copyModelData(ModelInstance *comp, ModelData *dst, const ModelData *src) {
    *dst = *src;
    dst->rows = NULL;
    dst->trajectory_file = NULL;
    if (src->rows) {
        dst->rows = allocateMemory(comp, src->rowCount * TABLE_COLUMNS, sizeof(double));
        if (!dst->rows) {
            freeModelData(comp, dst);
            return Error;
        }
        memcpy(dst->rows, src->rows, src->rowCount * TABLE_COLUMNS * sizeof(double));
    }
    if (src->trajectory_file
        && !(dst->trajectory_file = duplicateString(comp, src->trajectory_file))) {
        freeModelData(comp, dst);
        return Error;
    }
    return OK;
}

void serializeModelData(const ModelData *data, ByteStream *stream) {
    uint64_t length = data->trajectory_file ? strlen(data->trajectory_file) : 0;
    writeBytes(stream, data, sizeof(*data));
    writeBytes(stream, data->rows, data->rowCount * TABLE_COLUMNS * sizeof(double));
    writeBytes(stream, &length, sizeof(length));
    writeBytes(stream, data->trajectory_file, (size_t)length);
}

/* what setters and configure() allow; anything else is a corrupt state */
static bool plausible(const ModelData *d) {
    return isBoolean(&d->isConfigured) && isBoolean(&d->warnedBefore)
           && isBoolean(&d->warnedAfter) && isfinite(d->lead) && d->lead >= 0.0
           && isfinite(d->p[0]) && isfinite(d->p[1]) && isfinite(d->p[2])
           && d->rowCount <= TABLE_MAX_ROWS && (d->rowCount > 0 || !d->isConfigured);
}

Status deserializeModelData(ModelInstance *comp, ModelData *data, ByteStream *stream) {
    uint64_t length;
    size_t values;

    if (!readBytes(stream, data, sizeof(*data))) {
        return Error;
    }
    data->rows = NULL;
    data->trajectory_file = NULL;
    values = data->rowCount * TABLE_COLUMNS;
    if (!plausible(data) || values > (stream->size - stream->position) / sizeof(double)) {
        data->rowCount = 0;
        return Error;
    }
    if (data->rowCount) {
        data->rows = allocateMemory(comp, values, sizeof(double));
        if (!data->rows || !readBytes(stream, data->rows, values * sizeof(double))
            || !tableIsValid(data->rows, data->rowCount)) {
            freeModelData(comp, data);
            return Error;
        }
    }
    if (!readBytes(stream, &length, sizeof(length)) || length > stream->size - stream->position
        || !(data->trajectory_file = allocateMemory(comp, (size_t)length + 1, 1))
        || !readBytes(stream, data->trajectory_file, (size_t)length)) {
        freeModelData(comp, data);
        return Error;
    }
    data->trajectory_file[length] = '\0';
    return OK;
}
