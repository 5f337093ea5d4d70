#include <math.h>
#include <stdio.h>
#include <string.h>

#include "beamformer.h"
#include "constants.h"
#include "cosimulation.h"
#include "datafile.h"
#include "model.h"
#include "phase.h"

/* The plant's delay line and backscatter blocks (plant/delay.py, plant/backscatter.py) and the
   ideal benchmark of the reference engine, as one FMU: docs/plant-fmus-channel.md. */

static void fallbackOutputs(ModelData *d) {
    d->P_r = FALLBACK_DBM;
    d->P_ideal = FALLBACK_DBM;
    d->loss = 0.0;
    d->valid = false;
}

void setStartValues(ModelInstance *comp) {
    static const double rTx[3] = DEFAULT_R_TX, normal[3] = DEFAULT_RIS_NORMAL,
                        axisM[3] = DEFAULT_RIS_AXIS_M, axisN[3] = DEFAULT_RIS_AXIS_N;
    ModelData *d = &comp->modelData;

    memset(d, 0, sizeof(*d));
    d->M = DEFAULT_M;
    d->N = DEFAULT_N;
    d->f = DEFAULT_FREQUENCY;
    d->p_tx = DEFAULT_P_TX;
    d->q = DEFAULT_BS_PATTERN_Q;
    d->t_d = DEFAULT_T_D;
    d->power = PowerCoherent;
    d->reflection = ReflectionIdeal;      /* plant/backscatter.py's Backscatter default */
    memcpy(d->r_tx, rTx, sizeof(rTx));
    memcpy(d->ris_normal, normal, sizeof(normal));
    memcpy(d->ris_axis_m, axisM, sizeof(axisM));
    memcpy(d->ris_axis_n, axisN, sizeof(axisN));
    delayInit(&d->delay, cellCount(d));
    fallbackOutputs(d);
}

static bool withinRange(const double x[3]) {
    return fabs(x[0]) <= MAX_COORDINATE && fabs(x[1]) <= MAX_COORDINATE
           && fabs(x[2]) <= MAX_COORDINATE;
}

static Status validateParameters(ModelInstance *comp) {
    const ModelData *d = &comp->modelData;
    const char *orientation = checkOrientation(d->ris_normal, d->ris_axis_m, d->ris_axis_n);

    if (!(d->f > 0.0) || !(d->f <= MAX_FREQUENCY)) {
        logError(comp, "f must be a positive frequency up to %g Hz, got %g.", MAX_FREQUENCY,
                 d->f);
    } else if (!withinRange(d->r_tx)) {
        logError(comp, "r_tx must have coordinates within +/- %g m, got (%g, %g, %g).",
                 MAX_COORDINATE, d->r_tx[0], d->r_tx[1], d->r_tx[2]);
    } else if (d->M < 1 || d->N < 1 || d->M > MAX_CELLS_PER_AXIS || d->N > MAX_CELLS_PER_AXIS
               || d->M * d->N > MAX_CELLS) {
        logError(comp, "M and N must be in 1..%d with M * N <= %d, got M = %llu, N = %llu.",
                 MAX_CELLS_PER_AXIS, MAX_CELLS, (unsigned long long)d->M,
                 (unsigned long long)d->N);
    } else if (orientation) {
        logError(comp, "Invalid RIS orientation: %s (tolerance %g).", orientation,
                 ORTHONORMAL_TOLERANCE);
    } else if (!(d->p_tx > 0.0) || !isfinite(d->p_tx)) {
        logError(comp, "p_tx must be a positive power in W, got %g.", d->p_tx);
    } else if (!(d->q >= 0.0) || !isfinite(d->q)) {
        logError(comp, "q must be finite and >= 0, got %g.", d->q);
    } else if (!(d->t_d >= 0.0) || !isfinite(d->t_d)) {
        logError(comp, "t_d must be finite and >= 0 s, got %g.", d->t_d);
    } else {
        return OK;
    }
    return Error;
}

/* the LUT of lut_file (empty: resources/lut.csv) into a new buffer, after offset doubles and
   with 2 L doubles after it (for Gamma of each bin) */
static Status loadLut(ModelInstance *comp, size_t offset, double **buffer, size_t *L) {
    static const DataFile lut = {"lut_file", LUT_FILE_NAME, "LUT", lutRead, 3};
    return loadDataFile(comp, &lut, comp->modelData.lut_file, offset, buffer, L);
}

static void resetRun(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    delayFree(comp, &d->delay);
    delayInit(&d->delay, cellCount(d));
    fallbackOutputs(d);
    d->rejecting = false;
}

Status configure(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    double *buffer;
    size_t L, n;

    if (validateParameters(comp) != OK) {
        return Error;
    }
    n = cellCount(d);
    if (loadLut(comp, 13 * n, &buffer, &L) != OK) {
        return Error;
    }
    freeMemory(comp, d->buffer);
    d->buffer = buffer;
    d->lut.L = L;
    d->bufferLength = 13 * n + 3 * L;
    attachBuffers(d);
    geometryInit(&d->geometry, (size_t)d->M, (size_t)d->N, d->f, d->ris_axis_m, d->ris_axis_n);
    /* the cell of tab:param_cell as designed, whatever f (as CellParameters() in Python) */
    cellModelInit(&d->cell, DEFAULT_FREQUENCY);
    for (size_t i = 0; i < L; i++) {
        Complex g = cellReflection(&d->cell, d->lut.voltages[i]);
        d->gammaOfBin[2 * i] = g.re;
        d->gammaOfBin[2 * i + 1] = g.im;
    }
    if (!transmitTermsInit(&d->geometry, d->r_tx, d->ris_normal, d->q, d->distTx, d->gainTx,
                           d->sinTx)) {
        logError(comp, "r_tx = (%g, %g, %g) m gives a BS pattern that is not finite: the BS must "
                 "not be at the RIS centre or at a cell.", d->r_tx[0], d->r_tx[1], d->r_tx[2]);
        return Error;
    }
    for (size_t i = 0; i < n; i++) {
        if (!(d->distTx[i] >= MIN_CELL_DISTANCE)) {
            logError(comp, "r_tx = (%g, %g, %g) m is %g m from cell %zu, closer than %g m.",
                     d->r_tx[0], d->r_tx[1], d->r_tx[2], d->distTx[i], i, MIN_CELL_DISTANCE);
            return Error;
        }
    }
    for (size_t i = 0; i < 2 * L; i++) {
        if (!isfinite(d->gammaOfBin[i])) {
            logError(comp, "The LUT's voltage %g V of bin %zu gives no finite reflection "
                     "coefficient.", d->lut.voltages[i / 2], i / 2);
            return Error;
        }
    }
    resetRun(comp);
    d->isConfigured = true;
    comp->isDirtyValues = true;
    logEvent(comp, "Configured %llu x %llu cells at %g Hz, t_d = %g s, power %s, reflection "
             "%s, LUT of %zu bins from %s.", (unsigned long long)d->M, (unsigned long long)d->N,
             d->f, d->t_d, d->power == PowerCoherent ? "coherent" : "paper",
             d->reflection == ReflectionIdeal ? "ideal" : "varactor", L,
             d->lut_file && *d->lut_file ? d->lut_file : "resources/" LUT_FILE_NAME);
    return OK;
}

Status startRun(ModelInstance *comp) {
    Status status = OK;
    if (comp->modelData.isConfigured) {
        resetRun(comp);
    } else {
        status = configure(comp);
    }
    comp->isDirtyValues = true;
    return status;
}

/* the setting (V, and r_hat under ideal reflection) is usable: NULL, or what is wrong */
static const char *settingProblem(const ModelData *d, char *detail, size_t size) {
    size_t n = cellCount(d);
    for (size_t i = 0; i < n; i++) {
        if (!(d->V[i] >= V_MIN && d->V[i] <= V_MAX)) {
            snprintf(detail, size, "V[%zu,%zu] = %.17g V is not in [%g, %g] V",
                     i / (size_t)d->N + 1, i % (size_t)d->N + 1, d->V[i], V_MIN, V_MAX);
            return detail;
        }
    }
    if (d->reflection == ReflectionIdeal
        && !(isfinite(d->r_hat[0]) && isfinite(d->r_hat[1]) && isfinite(d->r_hat[2]))) {
        snprintf(detail, size, "r_hat = (%.17g, %.17g, %.17g) m is not finite (ideal "
                 "reflection beamforms for it)", d->r_hat[0], d->r_hat[1], d->r_hat[2]);
        return detail;
    }
    return NULL;
}

/* Gamma of the cells for the setting record (varactor), into d->gamma */
static void settingReflection(ModelData *d, const double *record) {
    size_t n = cellCount(d);
    for (size_t i = 0; i < n; i++) {
        Complex g = cellReflection(&d->cell, record[RECORD_V + i]);
        d->gamma[2 * i] = g.re;
        d->gamma[2 * i + 1] = g.im;
    }
}

/* the ideal benchmark's Gamma: that of the LUT voltage of each phase's bin, into d->gamma */
static void benchmarkReflection(ModelData *d) {
    int32_t bins[RIS_BIN_BLOCK];
    size_t n = cellCount(d);
    for (size_t start = 0; start < n; start += RIS_BIN_BLOCK) {
        size_t count = n - start < RIS_BIN_BLOCK ? n - start : RIS_BIN_BLOCK;
        risPhaseBins(d->phi + start, count, d->lut.L, bins);
        for (size_t i = 0; i < count; i++) {
            d->gamma[2 * (start + i)] = d->gammaOfBin[2 * bins[i]];
            d->gamma[2 * (start + i) + 1] = d->gammaOfBin[2 * bins[i] + 1];
        }
    }
}

/* P_r for the setting in effect and P_ideal at p (the terms of p already computed), dBm */
static void powers(ModelData *d, const double *record, double *pR, double *pIdeal) {
    const size_t n = cellCount(d);
    const double lambda = d->geometry.wavelength;
    Complex s;

    if (d->reflection == ReflectionIdeal) {
        beamformerPhases(&d->geometry, d->distTx, record + RECORD_R_HAT, d->phi);
        s = cellSum(&d->terms, n, d->power, NULL, d->phi);
    } else {
        settingReflection(d, record);
        s = cellSum(&d->terms, n, d->power, d->gamma, NULL);
    }
    *pR = dbm(receivedPower(s, d->power, d->p_tx, lambda));
    beamformerPhases(&d->geometry, d->distTx, d->p, d->phi);
    if (d->reflection == ReflectionIdeal) {
        s = cellSum(&d->terms, n, d->power, NULL, d->phi);
    } else {
        benchmarkReflection(d);
        s = cellSum(&d->terms, n, d->power, d->gamma, NULL);
    }
    *pIdeal = dbm(receivedPower(s, d->power, d->p_tx, lambda));
}

/* the outputs from p and the setting in effect: NULL, or what is wrong with p */
static const char *evaluatePlant(ModelInstance *comp, const double *record, char *detail,
                                 size_t size) {
    ModelData *d = &comp->modelData;
    TransmitTerms tx = {&d->geometry, d->distTx, d->gainTx, d->sinTx};
    double pR, pIdeal, nearestDistance;
    size_t nearest;

    if (!(isfinite(d->p[0]) && isfinite(d->p[1]) && isfinite(d->p[2])) || !withinRange(d->p)) {
        snprintf(detail, size, "p = (%.17g, %.17g, %.17g) m is not finite or beyond +/- %g m",
                 d->p[0], d->p[1], d->p[2], MAX_COORDINATE);
        return detail;
    }
    nearestDistance = cellTermsAt(&tx, d->ris_normal, d->p, d->power, &d->terms, &nearest);
    if (!(nearestDistance >= MIN_CELL_DISTANCE)) {
        snprintf(detail, size, "p = (%.17g, %.17g, %.17g) m is %g m from the centre of cell "
                 "(%zu, %zu), closer than %g m", d->p[0], d->p[1], d->p[2], nearestDistance,
                 nearest / (size_t)d->N + 1, nearest % (size_t)d->N + 1, MIN_CELL_DISTANCE);
        return detail;
    }
    powers(d, record, &pR, &pIdeal);
    if (!isfinite(pR) || !isfinite(pIdeal)) {
        snprintf(detail, size, "the received power at p = (%.17g, %.17g, %.17g) m is %g W "
                 "(P_r = %g dBm, P_ideal = %g dBm): not a finite power in dBm", d->p[0],
                 d->p[1], d->p[2], pow(10.0, (pR - 30.0) / 10.0), pR, pIdeal);
        return detail;
    }
    d->P_r = pR;
    d->P_ideal = pIdeal;
    d->loss = pIdeal - pR;
    return NULL;
}

Status calculateValues(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    char detail[256];
    const char *problem;
    const double *record;

    if (!d->isConfigured && configure(comp) > Warning) {
        return Error;
    }
    if (!inputVoltages(comp)) {
        return Error;
    }
    problem = settingProblem(d, detail, sizeof(detail));
    if (!problem && !delayPush(comp, &d->delay, comp->time, d->r_hat, d->V)) {
        logError(comp, "Out of memory for the delay line (%zu records of %zu cells).",
                 d->delay.count + 1, cellCount(d));
        return Error;
    }
    record = delayInEffect(&d->delay, comp->time, d->t_d);
    if (!problem && !d->pSet) {
        fallbackOutputs(d);              /* no position yet: nothing to receive */
        return OK;
    }
    if (!problem) {                      /* a setting was just recorded: record != NULL */
        problem = evaluatePlant(comp, record, detail, sizeof(detail));
    }
    if (!problem) {
        if (d->rejecting) {
            logEvent(comp, "t = %.17g s: the inputs are valid again.", comp->time);
        }
        d->valid = true;
        d->rejecting = false;
        return OK;
    }
    d->valid = false;
    if (d->rejecting) {
        return OK;
    }
    d->rejecting = true;
    logWarning(comp, "t = %.17g s: input rejected: %s; the outputs hold their last valid values "
               "(P_r = %.17g dBm, P_ideal = %.17g dBm; valid = false) until the inputs are "
               "valid again.", comp->time, problem, d->P_r,
               d->P_ideal);
    return Warning;
}
