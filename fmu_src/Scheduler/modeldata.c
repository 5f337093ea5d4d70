#include <math.h>

#include "cosimulation.h"
#include "model.h"

/* The model data holds no memory of its own: a state is its bytes. */

void freeModelData(ModelInstance *comp, ModelData *data) {
    (void)comp;
    data->isConfigured = false;
}

Status copyModelData(ModelInstance *comp, ModelData *dst, const ModelData *src) {
    (void)comp;
    *dst = *src;
    return OK;
}

void serializeModelData(const ModelData *data, ByteStream *stream) {
    writeBytes(stream, data, sizeof(*data));
}

/* what setters and configure() allow; anything else is a corrupt state. The inputs (and so
   the output p) may hold any value. */
static bool plausible(const ModelData *d) {
    return isBoolean(&d->isConfigured) && d->K >= 1 && d->K <= SCHEDULER_MAX_UES
           && isfinite(d->slot) && d->slot > 0.0 && isfinite(d->lag) && d->lag >= 0.0
           && isfinite(d->lead) && d->lead >= 0.0
           && d->ue >= 1 && d->ue <= d->K && isfinite(d->t0);
}

Status deserializeModelData(ModelInstance *comp, ModelData *data, ByteStream *stream) {
    (void)comp;
    if (!readBytes(stream, data, sizeof(*data))) {
        return Error;
    }
    return plausible(data) ? OK : Error;
}
