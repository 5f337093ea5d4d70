#include <math.h>
#include <string.h>

#include "cosimulation.h"
#include "model.h"
#include "statebytes.h"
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
    if ((src->rows && !(dst->rows = copyDoubles(comp, src->rows, src->rowCount * TABLE_COLUMNS)))
        || !copyString(comp, &dst->trajectory_file, src->trajectory_file)) {
        freeModelData(comp, dst);
        return Error;
    }
    return OK;
}

void serializeModelData(const ModelData *data, ByteStream *stream) {
    writeBytes(stream, data, sizeof(*data));
    writeBytes(stream, data->rows, data->rowCount * TABLE_COLUMNS * sizeof(double));
    writeString(stream, data->trajectory_file);
}

/* what setters and configure() allow; anything else is a corrupt state */
static bool plausible(const ModelData *d) {
    return isBoolean(&d->isConfigured) && isBoolean(&d->warnedBefore)
           && isBoolean(&d->warnedAfter) && isfinite(d->lead) && d->lead >= 0.0
           && isfinite(d->p[0]) && isfinite(d->p[1]) && isfinite(d->p[2])
           && d->rowCount <= TABLE_MAX_ROWS && (d->rowCount > 0 || !d->isConfigured);
}

Status deserializeModelData(ModelInstance *comp, ModelData *data, ByteStream *stream) {
    if (!readBytes(stream, data, sizeof(*data))) {
        return Error;
    }
    data->rows = NULL;
    data->trajectory_file = NULL;
    if (!plausible(data)) {
        data->rowCount = 0;
        return Error;
    }
    if ((data->rowCount
         && (!readDoubles(comp, stream, &data->rows, data->rowCount * TABLE_COLUMNS)
             || !tableIsValid(data->rows, data->rowCount)))
        || !(data->trajectory_file = readString(comp, stream))) {
        freeModelData(comp, data);
        return Error;
    }
    return OK;
}
