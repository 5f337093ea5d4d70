#include <math.h>
#include <string.h>

#include "constants.h"
#include "cosimulation.h"
#include "model.h"
#include "statebytes.h"

/* The model data's memory: one buffer holds the cell centres, the BS distances, the phases,
   the voltages and the LUT, another the UEs' tracks; deep copies and (de)serialization serve
   the FMU state functions. */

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

Estimator *servedEstimator(ModelData *d) {
    if (!d->tracks || d->ue_served < 1 || (uint64_t)d->ue_served > d->trackCount) {
        return NULL;
    }
    return &d->tracks[d->ue_served - 1].estimator;
}

void freeModelData(ModelInstance *comp, ModelData *data) {
    freeMemory(comp, data->buffer);
    freeMemory(comp, data->lut_file);
    freeMemory(comp, data->tracks);
    data->buffer = NULL;
    data->bufferLength = 0;
    data->lut_file = NULL;
    data->tracks = NULL;
    data->trackCount = 0;
    data->isConfigured = false;
    attachBuffers(data);
}

static UeTrack *copyTracks(const ModelInstance *comp, const UeTrack *src, size_t n) {
    UeTrack *copy = allocateMemory(comp, n, sizeof(UeTrack));
    if (copy) {
        memcpy(copy, src, n * sizeof(UeTrack));
    }
    return copy;
}

Status copyModelData(ModelInstance *comp, ModelData *dst, const ModelData *src) {
    *dst = *src;
    dst->buffer = NULL;
    dst->lut_file = NULL;
    dst->tracks = NULL;
    if ((src->buffer && !(dst->buffer = copyDoubles(comp, src->buffer, src->bufferLength)))
        || !copyString(comp, &dst->lut_file, src->lut_file)
        || (src->tracks && !(dst->tracks = copyTracks(comp, src->tracks, src->trackCount)))) {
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
    writeBytes(stream, data->tracks, data->trackCount * sizeof(UeTrack));
}

static bool allBoolean(const bool *const flags[], size_t n) {
    for (size_t i = 0; i < n; i++) {
        if (!isBoolean(flags[i])) {
            return false;
        }
    }
    return true;
}

/* a serialized track must hold what its estimator and screen can reach */
static bool trackIsPlausible(const UeTrack *t) {
    const bool *flags[] = {&t->screen.hasSeen, &t->screen.inputIsFix};
    const Estimator *e = &t->estimator;
    const Observer *o = &e->observer;

    return allBoolean(flags, sizeof(flags) / sizeof(flags[0]))
           && (int)e->mode >= 0 && e->mode <= ModeAdaptive && isfinite(e->T_M)
           && isfinite(e->sigma_n) && isfinite(e->v_prior)
           && kalmanIsPlausible(&e->kalman, isKalmanMode(e->mode) ? e->mode : 0)
           && allFinite(&o->y[0][0], 9) && allFinite(o->t, 3) && allFinite(o->v, 3)
           && allFinite(o->a, 3);
}

/* a serialized ModelData must hold what setters and configure() allow; anything else is
   corrupt. Inputs (y, y_time and their screened copies) may hold any value. */
static bool plausible(const ModelData *d) {
    const bool *flags[5 + MAX_UES] = {&d->isConfigured, &d->valid, &d->held,
                                      &d->prediction.capped, &d->switch_ahead};
    size_t nFlags = 5;

    for (size_t k = 0; k < MAX_UES; k++) {
        flags[nFlags++] = &d->inputsSet[k];
    }
    return allBoolean(flags, nFlags)
           && d->mode >= ModeNaive && d->mode <= ModeAdaptive && !kalmanOptionsProblem(&d->kalman)
           && d->M >= 1 && d->M <= MAX_CELLS_PER_AXIS && d->N >= 1 && d->N <= MAX_CELLS_PER_AXIS
           && d->K >= 1 && d->K <= MAX_UES && (d->trackCount == 0 || d->trackCount == d->K)
           && (!d->isConfigured || d->trackCount == d->K)
           && d->ue_served >= 1 && (uint64_t)d->ue_served <= d->K
           && isfinite(d->slot) && d->slot > 0.0
           && isfinite(d->t_d_hat) && d->t_d_hat >= 0.0 && isfinite(d->T_M)
           && isfinite(d->f) && isfinite(d->horizon) && d->horizon > 0.0
           && isfinite(d->outlier_gate) && d->outlier_gate >= 0.0
           && allFinite(d->r_tx, 3) && allFinite(d->ris_normal, 3) && allFinite(d->ris_axis_m, 3)
           && allFinite(d->ris_axis_n, 3) && allFinite(d->prediction.r_hat, 3)
           && allFinite(d->prediction.r_hat_std, 3)
           && isfinite(d->prediction.T_A)
           && (!d->bufferLength || (d->lut.L >= 2 && d->geometry.M == d->M
                                    && d->geometry.N == d->N && isfinite(d->geometry.k0)
                                    && d->bufferLength == 6 * cellCount(d) + d->lut.L));
}

/* the tracks of the stream into new memory (data->tracks), each plausible */
static bool readTracks(const ModelInstance *comp, ModelData *data, ByteStream *stream) {
    size_t n = data->trackCount;

    data->tracks = NULL;
    if (!n) {
        return true;
    }
    if (n * sizeof(UeTrack) > stream->size - stream->position
        || !(data->tracks = allocateMemory(comp, n, sizeof(UeTrack)))
        || !readBytes(stream, data->tracks, n * sizeof(UeTrack))) {
        return false;
    }
    for (size_t k = 0; k < n; k++) {
        if (!trackIsPlausible(&data->tracks[k])) {
            return false;
        }
        estimatorRefresh(&data->tracks[k].estimator);   /* derived data: not from the bytes */
    }
    return true;
}

Status deserializeModelData(ModelInstance *comp, ModelData *data, ByteStream *stream) {
    if (!readBytes(stream, data, sizeof(*data))) {
        return Error;
    }
    data->buffer = NULL;
    data->lut_file = NULL;
    data->tracks = NULL;
    if (!plausible(data)
        || (comp->fmiVersion == FMIVersion2
            && (data->M != FMI2_M || data->N != FMI2_N || data->K > FMI2_K))) {
        data->bufferLength = 0;
        data->trackCount = 0;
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
        || !(data->lut_file = readString(comp, stream)) || !readTracks(comp, data, stream)) {
        freeModelData(comp, data);
        return Error;
    }
    return OK;
}
