#include <math.h>
#include <string.h>

#include "constants.h"
#include "cosimulation.h"
#include "model.h"
#include "statebytes.h"

/* The model data's memory: one buffer holds the cell centres, the BS distances, the phases,
   the voltages and the LUT; deep copies and (de)serialization serve the FMU state functions. */

size_t cellCount(const ModelData *d) {
    return (size_t)(d->M * d->N);
}

void attachBuffers(ModelData *d) {
    size_t n = cellCount(d);
    d->geometry.cells = d->buffer;
    d->distTx = d->buffer ? d->buffer + 3 * n : NULL;
    d->phi = d->buffer ? d->distTx + n : NULL;
    d->V = d->buffer ? d->phi + n : NULL;
    d->lut.voltages = d->buffer ? d->V + n : NULL;
}

void freeModelData(ModelInstance *comp, ModelData *data) {
    freeMemory(comp, data->buffer);
    freeMemory(comp, data->lut_file);
    data->buffer = NULL;
    data->bufferLength = 0;
    data->lut_file = NULL;
    data->isConfigured = false;
    attachBuffers(data);
}

Status copyModelData(ModelInstance *comp, ModelData *dst, const ModelData *src) {
    *dst = *src;
    dst->buffer = NULL;
    dst->lut_file = NULL;
    if ((src->buffer && !(dst->buffer = copyDoubles(comp, src->buffer, src->bufferLength)))
        || !copyString(comp, &dst->lut_file, src->lut_file)) {
        freeModelData(comp, dst);
        return Error;
    }
    attachBuffers(dst);
    return OK;
}

void serializeModelData(const ModelData *data, ByteStream *stream) {
    writeBytes(stream, data, sizeof(*data));
    writeBytes(stream, data->buffer, data->bufferLength * sizeof(double));
    writeString(stream, data->lut_file);
}

/* a serialized ModelData must hold what setters and configure() allow; anything else is
   corrupt. Inputs (y, y_time and their screened copy) may hold any value. */
static bool plausible(const ModelData *d) {
    const bool *flags[] = {&d->isConfigured, &d->valid, &d->held, &d->inputsSet,
                           &d->screen.hasSeen, &d->screen.inputIsFix, &d->prediction.capped};
    const Estimator *e = &d->estimator;
    const Observer *o = &e->observer;

    for (size_t i = 0; i < sizeof(flags) / sizeof(flags[0]); i++) {
        if (!isBoolean(flags[i])) {
            return false;
        }
    }
    return d->mode >= ModeNaive && d->mode <= ModeAdaptive && !kalmanOptionsProblem(&d->kalman)
           && (int)e->mode >= 0 && e->mode <= ModeAdaptive && isfinite(e->T_M)
           && isfinite(e->sigma_n) && isfinite(e->v_prior)
           && kalmanIsPlausible(&e->kalman, isKalmanMode(e->mode) ? e->mode : 0)
           && d->M >= 1 && d->M <= MAX_CELLS_PER_AXIS && d->N >= 1 && d->N <= MAX_CELLS_PER_AXIS
           && isfinite(d->t_d_hat) && d->t_d_hat >= 0.0 && isfinite(d->T_M)
           && isfinite(d->f) && isfinite(d->horizon) && d->horizon > 0.0
           && isfinite(d->outlier_gate) && d->outlier_gate >= 0.0
           && allFinite(d->r_tx, 3) && allFinite(d->ris_normal, 3) && allFinite(d->ris_axis_m, 3)
           && allFinite(d->ris_axis_n, 3) && allFinite(&o->y[0][0], 9) && allFinite(o->t, 3)
           && allFinite(o->v, 3) && allFinite(o->a, 3) && allFinite(d->prediction.r_hat, 3)
           && allFinite(d->prediction.r_hat_std, 3)
           && isfinite(d->prediction.T_A)
           && (!d->bufferLength || (d->lut.L >= 2 && d->geometry.M == d->M
                                    && d->geometry.N == d->N && isfinite(d->geometry.k0)
                                    && d->bufferLength == 6 * cellCount(d) + d->lut.L));
}

Status deserializeModelData(ModelInstance *comp, ModelData *data, ByteStream *stream) {
    if (!readBytes(stream, data, sizeof(*data))) {
        return Error;
    }
    data->buffer = NULL;
    data->lut_file = NULL;
    if (!plausible(data)
        || (comp->fmiVersion == FMIVersion2 && (data->M != FMI2_M || data->N != FMI2_N))) {
        data->bufferLength = 0;
        attachBuffers(data);
        return Error;
    }
    if (!data->bufferLength) {
        data->isConfigured = false;
    }
    if (data->bufferLength && !readDoubles(comp, stream, &data->buffer, data->bufferLength)) {
        freeModelData(comp, data);
        return Error;
    }
    attachBuffers(data);
    if (!allFinite(data->buffer, data->bufferLength)
        || !(data->lut_file = readString(comp, stream))) {
        freeModelData(comp, data);
        return Error;
    }
    estimatorRefresh(&data->estimator);      /* derived data: not taken from the bytes */
    return OK;
}
