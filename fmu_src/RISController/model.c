#include <math.h>
#include <stdio.h>
#include <string.h>

#include "beamformer.h"
#include "constants.h"
#include "cosimulation.h"
#include "datafile.h"
#include "model.h"
#include "schedule.h"

void setStartValues(ModelInstance *comp) {
    static const double rTx[3] = DEFAULT_R_TX, normal[3] = DEFAULT_RIS_NORMAL,
                        axisM[3] = DEFAULT_RIS_AXIS_M, axisN[3] = DEFAULT_RIS_AXIS_N;
    ModelData *d = &comp->modelData;

    memset(d, 0, sizeof(*d));
    d->mode = DEFAULT_MODE;
    d->t_d_hat = DEFAULT_T_D_HAT;
    d->T_M = DEFAULT_T_M;
    d->f = DEFAULT_FREQUENCY;
    d->horizon = DEFAULT_HORIZON;
    d->outlier_gate = DEFAULT_OUTLIER_GATE;
    d->M = DEFAULT_M;
    d->N = DEFAULT_N;
    d->K = 1;
    d->slot = DEFAULT_SLOT;
    d->switch_ahead = true;
    d->ue_served = 1;
    memcpy(d->r_tx, rTx, sizeof(rTx));
    memcpy(d->ris_normal, normal, sizeof(normal));
    memcpy(d->ris_axis_m, axisM, sizeof(axisM));
    memcpy(d->ris_axis_n, axisN, sizeof(axisN));
    kalmanDefaultOptions(&d->kalman);
}

static Status validateParameters(ModelInstance *comp) {
    const ModelData *d = &comp->modelData;
    const char *orientation = checkOrientation(d->ris_normal, d->ris_axis_m, d->ris_axis_n);
    const char *kalman = kalmanOptionsProblem(&d->kalman);

    if (!(d->T_M > 0.0) || !isfinite(d->T_M)) {
        logError(comp, "T_M must be a positive number of seconds, got %g.", d->T_M);
    } else if (!(d->f > 0.0) || !(d->f <= MAX_FREQUENCY)) {
        logError(comp, "f must be a positive frequency up to %g Hz, got %g.", MAX_FREQUENCY,
                 d->f);
    } else if (!(fabs(d->r_tx[0]) <= MAX_COORDINATE) || !(fabs(d->r_tx[1]) <= MAX_COORDINATE)
               || !(fabs(d->r_tx[2]) <= MAX_COORDINATE)) {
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
    } else if (kalman) {
        logError(comp, "Invalid Kalman parameters: %s.", kalman);
    } else {
        return OK;
    }
    return Error;
}

/* the LUT of lut_file (empty: resources/lut.csv) into a new buffer, after offset doubles */
static Status loadLut(ModelInstance *comp, size_t offset, double **buffer, size_t *L) {
    static const DataFile lut = {"lut_file", LUT_FILE_NAME, "LUT", lutRead, 1};
    return loadDataFile(comp, &lut, comp->modelData.lut_file, offset, buffer, L);
}

/* before the first accepted fix: every cell at the voltage of phase 0 (specular reflection) */
static void fallbackSetting(ModelData *d) {
    size_t n = cellCount(d);
    memset(&d->prediction, 0, sizeof(d->prediction));
    for (size_t i = 0; i < n; i++) {
        d->phi[i] = 0.0;
    }
    lutVoltages(&d->lut, d->phi, d->V, n);
    d->valid = false;
}

/* only once configured: the buffers then match M and N, the tracks K */
static void resetRun(ModelData *d) {
    for (size_t k = 0; k < d->trackCount; k++) {
        estimatorReset(&d->tracks[k].estimator, d->mode, d->T_M, &d->kalman);
        memset(&d->tracks[k].screen, 0, sizeof(d->tracks[k].screen));
    }
    fallbackSetting(d);
    d->held = false;
    d->ue_served = 1;
    d->ueWarned = 0;
}

/* a fix screen and an estimator per UE */
static Status allocateTracks(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    UeTrack *tracks;

    if (d->trackCount == d->K) {
        return OK;
    }
    tracks = allocateMemory(comp, (size_t)d->K, sizeof(UeTrack));
    if (!tracks) {
        logError(comp, "Out of memory for the tracks of %llu UEs.", (unsigned long long)d->K);
        return Error;
    }
    freeMemory(comp, d->tracks);
    d->tracks = tracks;
    d->trackCount = (size_t)d->K;
    return OK;
}

Status configure(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    Status status = OK;
    double *buffer;
    size_t L, n;

    if (validateParameters(comp) != OK || allocateTracks(comp) != OK) {
        return Error;
    }
    n = cellCount(d);
    if (loadLut(comp, 6 * n, &buffer, &L) != OK) {
        return Error;
    }
    freeMemory(comp, d->buffer);
    d->buffer = buffer;
    d->bufferLength = 6 * n + L;
    d->lut.L = L;
    attachBuffers(d);
    geometryInit(&d->geometry, (size_t)d->M, (size_t)d->N, d->f, d->ris_axis_m, d->ris_axis_n);
    cellDistances(&d->geometry, d->r_tx, d->distTx);
    cellsToPlanes(d->geometry.cells, n, d->phi);    /* phi and V: scratch until resetRun */
    resetRun(d);
    d->isConfigured = true;
    comp->isDirtyValues = true;
    logEvent(comp, "Configured %llu x %llu cells at %g Hz, mode %d, %llu UE(s), LUT of %zu bins "
             "from %s.", (unsigned long long)d->M, (unsigned long long)d->N, d->f, (int)d->mode,
             (unsigned long long)d->K, L,
             d->lut_file && *d->lut_file ? d->lut_file : "resources/" LUT_FILE_NAME);
    if (d->horizon < d->T_M) {
        logWarning(comp, "horizon = %g s is shorter than T_M = %g s: the look-ahead will be "
                   "capped (valid = false) between regular fixes.", d->horizon, d->T_M);
        status = Warning;
    }
    return status;
}

Status startRun(ModelInstance *comp) {
    Status status = OK;
    if (comp->modelData.isConfigured) {
        resetRun(&comp->modelData);
    } else {
        status = configure(comp);
    }
    comp->isDirtyValues = true;
    return status;
}

/* UE k's newest inputs -> a fix, or a rejection (a Warning the first time they are seen) */
static Status screenFix(ModelInstance *comp, size_t k) {
    ModelData *d = &comp->modelData;
    const FixRules rules = {d->T_M, d->horizon, d->outlier_gate};
    const double *y = d->y + 3 * k, yTime = d->y_time[k];
    UeTrack *track = &d->tracks[k];
    char detail[128] = "", who[32] = "";
    double residual = 0.0;
    FixVerdict verdict = takeFix(&track->screen, &track->estimator, &rules, y, yTime,
                                 comp->time, &residual);

    if (verdict == FixUnchanged || verdict == FixNewest) {
        return OK;
    }
    if (d->K > 1) {
        snprintf(who, sizeof(who), "UE %zu: ", k + 1);
    }
    if (verdict == FixAccepted) {
        logEvent(comp, "t = %.17g s: %sfix %zu, y = (%.17g, %.17g, %.17g) m at y_time = %.17g s.",
                 comp->time, who, estimatorCount(&track->estimator), y[0], y[1], y[2], yTime);
        return OK;
    }
    if (verdict == FixOutlier) {
        snprintf(detail, sizeof(detail), " (%.6g m > outlier_gate = %g m)", residual,
                 d->outlier_gate);
    } else if (verdict == FixOutOfRange) {
        snprintf(detail, sizeof(detail), " (+/- %g m)", MAX_COORDINATE);
    } else if (verdict == FixInFuture) {
        snprintf(detail, sizeof(detail), " (%.17g s)", comp->time);
    }
    if (estimatorCount(&track->estimator) > 0) {
        logWarning(comp, "t = %.17g s: %sfix y = (%.17g, %.17g, %.17g) m at y_time = %.17g s "
                   "rejected: %s%s; the outputs extrapolate the fix at %.17g s (valid = false).",
                   comp->time, who, y[0], y[1], y[2], yTime, fixVerdictText(verdict), detail,
                   estimatorNewestTime(&track->estimator));
    } else {
        logWarning(comp, "t = %.17g s: %sfix y = (%.17g, %.17g, %.17g) m at y_time = %.17g s "
                   "rejected: %s%s; no fix accepted yet (valid = false).", comp->time, who,
                   y[0], y[1], y[2], yTime, fixVerdictText(verdict), detail);
    }
    return Warning;
}

/* the UE the setting computed now is for: the input ue, else the schedule's (a Warning the
   first time a bad ue is seen) */
static Status chooseUe(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    const bool named = d->ue >= 1 && (uint64_t)d->ue <= d->K;

    d->ue_served = named ? d->ue
                         : slotUe(d->switch_ahead ? comp->time + d->t_d_hat : comp->time, d->K,
                                  d->slot);
    if (named || d->ue == 0) {
        d->ueWarned = 0;
        return OK;
    }
    if (d->ue == d->ueWarned) {
        return OK;
    }
    d->ueWarned = d->ue;
    logWarning(comp, "t = %.17g s: ue = %lld is not 0 (the schedule) or a UE in 1..%llu; the "
               "round-robin schedule serves UE %lld.", comp->time, (long long)d->ue,
               (unsigned long long)d->K, (long long)d->ue_served);
    return Warning;
}

/* the setting for the served UE */
static Status computeOutputs(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    const bool wasCapped = d->prediction.capped, wasValid = d->valid;
    const UeTrack *track = &d->tracks[d->ue_served - 1];
    Prediction p;

    if (estimatorCount(&track->estimator) == 0) {
        fallbackSetting(d);
        return OK;
    }
    predict(&track->estimator, d->t_d_hat, d->horizon, comp->time, &p);
    if (!(fabs(p.r_hat[0]) <= MAX_COORDINATE) || !(fabs(p.r_hat[1]) <= MAX_COORDINATE)
        || !(fabs(p.r_hat[2]) <= MAX_COORDINATE) || !isfinite(p.T_A)
        || !isfinite(p.r_hat_std[0]) || !isfinite(p.r_hat_std[1])
        || !isfinite(p.r_hat_std[2])) {
        Status status = d->held ? OK : Warning;
        if (!d->held) {
            logWarning(comp, "t = %.17g s: the prediction (%g, %g, %g) m is outside +/- %g m "
                       "or its standard deviation is not finite; the outputs hold the last "
                       "setting (valid = false).", comp->time, p.r_hat[0], p.r_hat[1],
                       p.r_hat[2], MAX_COORDINATE);
        }
        d->held = true;
        d->valid = false;
        return status;
    }
    d->held = false;
    d->prediction = p;
    d->fallbackCells += beamformerVoltages(&d->geometry, d->distTx, d->prediction.r_hat,
                                           &d->lut, d->V);
    d->valid = track->screen.inputIsFix && !p.capped;
    if (p.capped && !wasCapped) {
        logWarning(comp, "t = %.17g s: no new fix since y_time = %.17g s; the look-ahead is "
                   "capped at horizon = %g s and the setting held (valid = false).", comp->time,
                   estimatorNewestTime(&track->estimator), d->horizon);
        return Warning;
    }
    if (d->valid && !wasValid) {
        logEvent(comp, "t = %.17g s: valid (the outputs extrapolate the fix at %.17g s).",
                 comp->time, estimatorNewestTime(&track->estimator));
    }
    return OK;
}

Status calculateValues(ModelInstance *comp) {
    Status status = OK, s;

    if (!comp->modelData.isConfigured) {
        status = configure(comp);
        if (status > Warning) {
            return status;
        }
    }
    for (size_t k = 0; k < comp->modelData.trackCount; k++) {
        if (comp->modelData.inputsSet[k]) {
            s = screenFix(comp, k);
            status = s > status ? s : status;
        }
    }
    s = chooseUe(comp);
    status = s > status ? s : status;
    s = computeOutputs(comp);
    return s > status ? s : status;
}

#if defined(_WIN32)
#define DIAGNOSTIC_EXPORT __declspec(dllexport)
#elif defined(__GNUC__)
#define DIAGNOSTIC_EXPORT __attribute__((visibility("default")))
#else
#define DIAGNOSTIC_EXPORT
#endif

/* Not part of the FMI API (nor of the model description, so the FMU stays a plain FMI one): a
   diagnostic that fmu_bench finds with dlsym. The number of cells whose phase remainder took the
   exact scalar fallback, the C library's fmod (x >= MOD_LIMIT), since the instance was created:
   the cell loop's other paths are all vectorised. instance: an fmi2Component or fmi3Instance of
   this FMU. */
DIAGNOSTIC_EXPORT unsigned long long risControllerFallbackCells(const void *instance);

unsigned long long risControllerFallbackCells(const void *instance) {
    const ModelInstance *comp = (const ModelInstance *)instance;
    return comp ? (unsigned long long)comp->modelData.fallbackCells : 0;
}
