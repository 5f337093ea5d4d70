#include <math.h>
#include <string.h>

#include "constants.h"
#include "cosimulation.h"
#include "model.h"
#include "statebytes.h"

/* The model data's memory: one buffer holds the cell centres, the per-cell arrays, the LUT and
   the reflection coefficient of each LUT bin; the input V and the delay line's records have
   their own blocks. Deep copies and (de)serialization serve the FMU state functions. */

#define CELL_ARRAYS 13     /* doubles per cell in the buffer */

size_t cellCount(const ModelData *d) {
    return (size_t)(d->M * d->N);
}

static size_t bufferLengthFor(const ModelData *d) {
    return CELL_ARRAYS * cellCount(d) + 3 * d->lut.L;
}

void attachBuffers(ModelData *d) {
    size_t n = cellCount(d);
    double *b = d->buffer;
    d->geometry.cells = b;
    d->distTx = b ? b + 3 * n : NULL;
    d->gainTx = b ? d->distTx + n : NULL;
    d->sinTx = b ? d->gainTx + n : NULL;
    d->phi = b ? d->sinTx + n : NULL;
    d->gamma = b ? d->phi + n : NULL;
    d->terms.term = b ? d->gamma + 2 * n : NULL;
    d->terms.path = b ? d->terms.term + n : NULL;
    d->terms.phasorRe = b ? d->terms.path + n : NULL;
    d->terms.phasorIm = b ? d->terms.phasorRe + n : NULL;
    d->lut.voltages = b ? d->terms.phasorIm + n : NULL;
    d->gammaOfBin = b ? d->lut.voltages + d->lut.L : NULL;
}

double *inputVoltages(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    if (!d->V && cellCount(d) > MAX_CELLS) {
        logError(comp, "M * N = %zu cells is more than %d.", cellCount(d), MAX_CELLS);
        return NULL;
    }
    if (!d->V) {
        d->V = allocateMemory(comp, cellCount(d), sizeof(double));   /* zeros: the start value */
        if (!d->V) {
            logError(comp, "Out of memory for the input V of %zu cells.", cellCount(d));
        }
    }
    return d->V;
}

void freeModelData(ModelInstance *comp, ModelData *data) {
    freeMemory(comp, data->buffer);
    freeMemory(comp, data->lut_file);
    freeMemory(comp, data->V);
    delayFree(comp, &data->delay);
    data->buffer = NULL;
    data->bufferLength = 0;
    data->lut_file = NULL;
    data->V = NULL;
    data->isConfigured = false;
    attachBuffers(data);
}

Status copyModelData(ModelInstance *comp, ModelData *dst, const ModelData *src) {
    *dst = *src;
    dst->buffer = NULL;
    dst->lut_file = NULL;
    dst->V = NULL;
    dst->delay.records = NULL;
    dst->delay.capacity = dst->delay.count = dst->delay.head = 0;
    attachBuffers(dst);
    if ((src->buffer && !(dst->buffer = copyDoubles(comp, src->buffer, src->bufferLength)))
        || (src->V && !(dst->V = copyDoubles(comp, src->V, cellCount(src))))
        || !copyString(comp, &dst->lut_file, src->lut_file)
        || !delayCopy(comp, &dst->delay, &src->delay)) {
        freeModelData(comp, dst);
        return Error;
    }
    attachBuffers(dst);
    return OK;
}

/* the struct, the buffer, V (its length first: 0 if never allocated), the delay line's records
   oldest first, the LUT file name (its length first) */
void serializeModelData(const ModelData *data, ByteStream *stream) {
    uint64_t vLength = data->V ? cellCount(data) : 0;
    writeBytes(stream, data, sizeof(*data));
    writeBytes(stream, data->buffer, data->bufferLength * sizeof(double));
    writeBytes(stream, &vLength, sizeof(vLength));
    writeBytes(stream, data->V, (size_t)vLength * sizeof(double));
    for (size_t i = 0; i < data->delay.count; i++) {
        writeBytes(stream, delayRecord(&data->delay, i), data->delay.width * sizeof(double));
    }
    writeString(stream, data->lut_file);
}

static bool allFiniteValues(const double *values, size_t n) {
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(values[i])) {
            return false;
        }
    }
    return true;
}

/* what configure() computed must be finite; the rest of the buffer is scratch space of the
   evaluation (it may hold the NaN of a rejected input) */
static bool fixedPartsFinite(const ModelData *d) {
    size_t n = cellCount(d);
    return !d->buffer || (allFiniteValues(d->buffer, 6 * n)
                          && allFiniteValues(d->lut.voltages, 3 * d->lut.L));
}

/* a serialized ModelData must hold what the setters and configure() allow; anything else is
   corrupt. Inputs (p, r_hat, V) may hold any value. */
static bool plausible(const ModelInstance *comp, const ModelData *d) {
    const bool *flags[] = {&d->isConfigured, &d->valid, &d->rejecting, &d->pSet};
    for (size_t i = 0; i < sizeof(flags) / sizeof(flags[0]); i++) {
        if (!isBoolean(flags[i])) {
            return false;
        }
    }
    return d->M >= 1 && d->M <= MAX_CELLS_PER_AXIS && d->N >= 1 && d->N <= MAX_CELLS_PER_AXIS
           && d->M * d->N <= MAX_CELLS
           && (comp->fmiVersion == FMIVersion3 || (d->M == FMI2_M && d->N == FMI2_N))
           && (d->power == PowerCoherent || d->power == PowerPaper)
           && (d->reflection == ReflectionIdeal || d->reflection == ReflectionVaractor)
           && isfinite(d->f) && isfinite(d->p_tx) && d->p_tx > 0.0 && isfinite(d->q)
           && d->q >= 0.0 && isfinite(d->t_d) && d->t_d >= 0.0
           && allFiniteValues(d->r_tx, 3) && allFiniteValues(d->ris_normal, 3)
           && allFiniteValues(d->ris_axis_m, 3) && allFiniteValues(d->ris_axis_n, 3)
           && isfinite(d->P_r) && isfinite(d->P_ideal) && isfinite(d->loss)
           && d->delay.width == RECORD_V + cellCount(d)
           && (!d->bufferLength || (d->lut.L >= 2 && d->lut.L <= LUT_MAX_BINS
                                    && d->geometry.M == d->M && d->geometry.N == d->N
                                    && isfinite(d->geometry.k0)
                                    && d->bufferLength == bufferLengthFor(d)));
}

Status deserializeModelData(ModelInstance *comp, ModelData *data, ByteStream *stream) {
    uint64_t vLength = 0;
    size_t records;

    if (!readBytes(stream, data, sizeof(*data))) {
        return Error;
    }
    records = data->delay.count;
    data->buffer = NULL;
    data->lut_file = NULL;
    data->V = NULL;
    data->delay.records = NULL;
    data->delay.capacity = data->delay.count = data->delay.head = 0;
    if (!plausible(comp, data)) {
        data->bufferLength = 0;
        attachBuffers(data);
        return Error;
    }
    if (!data->bufferLength) {
        data->isConfigured = false;
    }
    if ((data->bufferLength && !readDoubles(comp, stream, &data->buffer, data->bufferLength))
        || !readBytes(stream, &vLength, sizeof(vLength))
        || (vLength != 0 && vLength != cellCount(data))
        || (vLength && !readDoubles(comp, stream, &data->V, (size_t)vLength))
        || (records > 0
            && (records > (stream->size - stream->position) / sizeof(double) / data->delay.width
                || !readDoubles(comp, stream, &data->delay.records,
                                records * data->delay.width)))) {
        freeModelData(comp, data);
        return Error;
    }
    data->delay.capacity = data->delay.count = records;
    attachBuffers(data);
    if (!fixedPartsFinite(data) || !(data->lut_file = readString(comp, stream))) {
        freeModelData(comp, data);
        return Error;
    }
    return OK;
}
