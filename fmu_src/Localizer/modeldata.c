#include <math.h>
#include <string.h>

#include "cosimulation.h"
#include "model.h"
#include "table.h"

/* The model data's memory (the replay table and the file name): deep copies and
   (de)serialization for the FMU state functions. */

void freeModelData(ModelInstance *comp, ModelData *data) {
    freeMemory(comp, data->rows);
    freeMemory(comp, data->fix_file);
    data->rows = NULL;
    data->rowCount = 0;
    data->fix_file = NULL;
    data->isConfigured = false;
}

Status copyModelData(ModelInstance *comp, ModelData *dst, const ModelData *src) {
    *dst = *src;
    dst->rows = NULL;
    dst->fix_file = NULL;
    if (src->rows) {
        dst->rows = allocateMemory(comp, src->rowCount * TABLE_COLUMNS, sizeof(double));
        if (!dst->rows) {
            freeModelData(comp, dst);
            return Error;
        }
        memcpy(dst->rows, src->rows, src->rowCount * TABLE_COLUMNS * sizeof(double));
    }
    if (src->fix_file && !(dst->fix_file = duplicateString(comp, src->fix_file))) {
        freeModelData(comp, dst);
        return Error;
    }
    return OK;
}

void serializeModelData(const ModelData *data, ByteStream *stream) {
    uint64_t length = data->fix_file ? strlen(data->fix_file) : 0;
    writeBytes(stream, data, sizeof(*data));
    writeBytes(stream, data->rows, data->rowCount * TABLE_COLUMNS * sizeof(double));
    writeBytes(stream, &length, sizeof(length));
    writeBytes(stream, data->fix_file, (size_t)length);
}

static bool holdIsPlausible(const FixHold *h) {
    return isBoolean(&h->hasFix) && h->next <= MAX_FIX_INDEX + 1u && isfinite(h->y[0])
           && isfinite(h->y[1]) && isfinite(h->y[2]) && isfinite(h->y_time);
}

/* what setters and configure() allow; anything else is a corrupt state. The input p may hold
   any value. */
static bool plausible(const ModelData *d) {
    return isBoolean(&d->isConfigured) && isBoolean(&d->hasCurrent)
           && (d->mode == LocalizerLive || d->mode == LocalizerReplay)
           && isfinite(d->T_M) && d->T_M > 0.0 && isfinite(d->T) && d->T > 0.0
           && isfinite(d->sigma_n) && d->sigma_n >= 0.0 && d->dropout >= 0.0
           && d->dropout <= 1.0 && isfinite(d->lag) && d->lag >= 0.0 && isfinite(d->t0)
           && isfinite(d->currentTime) && holdIsPlausible(&d->committed)
           && holdIsPlausible(&d->current) && d->rowCount <= TABLE_MAX_ROWS
           && (!d->isConfigured || d->mode == LocalizerLive || d->rowCount > 0);
}

Status deserializeModelData(ModelInstance *comp, ModelData *data, ByteStream *stream) {
    uint64_t length;
    size_t values;

    if (!readBytes(stream, data, sizeof(*data))) {
        return Error;
    }
    data->rows = NULL;
    data->fix_file = NULL;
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
        || !(data->fix_file = allocateMemory(comp, (size_t)length + 1, 1))
        || !readBytes(stream, data->fix_file, (size_t)length)) {
        freeModelData(comp, data);
        return Error;
    }
    data->fix_file[length] = '\0';
    return OK;
}
