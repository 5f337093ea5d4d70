#include <math.h>
#include <string.h>

#include "cosimulation.h"
#include "model.h"
#include "statebytes.h"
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
    if ((src->rows && !(dst->rows = copyDoubles(comp, src->rows, src->rowCount * TABLE_COLUMNS)))
        || !copyString(comp, &dst->fix_file, src->fix_file)) {
        freeModelData(comp, dst);
        return Error;
    }
    return OK;
}

void serializeModelData(const ModelData *data, ByteStream *stream) {
    writeBytes(stream, data, sizeof(*data));
    writeBytes(stream, data->rows, data->rowCount * TABLE_COLUMNS * sizeof(double));
    writeString(stream, data->fix_file);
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
    if (!readBytes(stream, data, sizeof(*data))) {
        return Error;
    }
    data->rows = NULL;
    data->fix_file = NULL;
    if (!plausible(data)) {
        data->rowCount = 0;
        return Error;
    }
    if ((data->rowCount
         && (!readDoubles(comp, stream, &data->rows, data->rowCount * TABLE_COLUMNS)
             || !tableIsValid(data->rows, data->rowCount)))
        || !(data->fix_file = readString(comp, stream))) {
        freeModelData(comp, data);
        return Error;
    }
    return OK;
}
