#include <math.h>
#include <stdio.h>
#include <string.h>

#include "constants.h"
#include "cosimulation.h"
#include "model.h"
#include "noise.h"
#include "table.h"
#include "tablefile.h"

void setStartValues(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    memset(d, 0, sizeof(*d));
    d->mode = LocalizerLive;
    d->T_M = LOCALIZER_DEFAULT_T_M;
    d->T = LOCALIZER_DEFAULT_T;
}

/* fix q's step on the grid of T: round-half-even(q T_M / T), as numpy's round in
   plant/localizer.py's fix_steps (below 2^52 the fraction x - floor(x) is exact) */
static double fixStep(const ModelData *d, uint64_t q) {
    const double x = (double)q * d->T_M / d->T;
    double n = floor(x);
    const double fraction = x - n;
    if (fraction > 0.5 || (fraction == 0.5 && fmod(n, 2.0) != 0.0)) {
        n += 1.0;
    }
    return n;
}

static double fixTime(const ModelData *d, uint64_t q) {
    return d->t0 + fixStep(d, q) * d->T;
}

/* a q whose step repeats the previous one's is no fix (np.unique in fix_steps) */
static bool isFix(const ModelData *d, uint64_t q) {
    return q == 0 || fixStep(d, q) != fixStep(d, q - 1);
}

/* the largest q due at table time s (fix 0 at t0 <= s always is) */
static uint64_t lastDueFix(const ModelData *d, double s) {
    const double limit = s + TIME_TOLERANCE;
    const double estimate = floor((limit - d->t0) / d->T_M);
    uint64_t q = !(estimate > 0.0) ? 0 : estimate >= (double)MAX_FIX_INDEX ? MAX_FIX_INDEX
                                                                           : (uint64_t)estimate;
    while (q > 0 && !(fixTime(d, q) <= limit)) {
        q--;
    }
    while (q < MAX_FIX_INDEX && fixTime(d, q + 1) <= limit) {
        q++;
    }
    return q;
}

static Status validateParameters(ModelInstance *comp) {
    const ModelData *d = &comp->modelData;
    if (!(d->T <= d->T_M)) {
        logError(comp, "T = %g s (the step grid of the fix times) must not be longer than T_M = "
                 "%g s.", d->T, d->T_M);
    } else if (!(d->T_M / d->T <= (double)MAX_FIX_INDEX)) {
        logError(comp, "T_M / T = %g is larger than 2^52.", d->T_M / d->T);
    } else if (d->mode == LocalizerLive && !(d->dropout < 1.0)) {
        logError(comp, "dropout must be in [0, 1) (a probability; 1 would lose every fix after "
                 "the first), got %g.", d->dropout);
    } else {
        return OK;
    }
    return Error;
}

/* a new run from the current time: fix 0 is due at once */
static Status resetRun(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    d->t0 = comp->time;
    memset(&d->committed, 0, sizeof(d->committed));
    d->committed.y_time = d->t0;
    d->current = d->committed;
    d->hasCurrent = false;
    comp->isDirtyValues = true;
    if (d->mode == LocalizerReplay && !(d->rows[0] <= d->t0 + TIME_TOLERANCE)) {
        logError(comp, "The first fix of fix_file %s is at %.17g s, after the start time %.17g s: "
                 "there would be no fix to output.", d->fix_file, d->rows[0], d->t0);
        return Error;
    }
    return OK;
}

Status configure(ModelInstance *comp) {
    ModelData *d = &comp->modelData;

    if (validateParameters(comp) != OK) {
        return Error;
    }
    freeMemory(comp, d->rows);
    d->rows = NULL;
    d->rowCount = 0;
    if (d->mode == LocalizerReplay
        && loadTable(comp, d->fix_file, FIXES_FILE_NAME, "fix_file", &d->rows, &d->rowCount) != OK) {
        return Error;
    }
    if (resetRun(comp) != OK) {
        return Error;
    }
    d->isConfigured = true;
    if (d->mode == LocalizerLive) {
        logEvent(comp, "Live: a fix every T_M = %g s on the grid of T = %g s, sigma_n = %g m, "
                 "seed %llu, dropout %g, lag %g s.", d->T_M, d->T, d->sigma_n,
                 (unsigned long long)d->seed, d->dropout, d->lag);
    } else {
        logEvent(comp, "Replay: %zu fixes from %s, lag %g s.", d->rowCount, d->fix_file, d->lag);
    }
    return OK;
}

Status startRun(ModelInstance *comp) {
    return comp->modelData.isConfigured ? resetRun(comp) : configure(comp);
}

static bool isPosition(const double p[3]) {
    return fabs(p[0]) <= MAX_COORDINATE && fabs(p[1]) <= MAX_COORDINATE
           && fabs(p[2]) <= MAX_COORDINATE;
}

/* live: of the fixes newly due by table time s, the newest kept one, from the input p (several
   fall due at once after a step longer than T_M or a jump of lag) */
static Status takeLiveFixes(ModelInstance *comp, FixHold *hold, double s) {
    const ModelData *d = &comp->modelData;
    const uint64_t last = lastDueFix(d, s);
    uint64_t q = last;
    double n[3];

    if (hold->next > last) {
        return OK;
    }
    while (!(isFix(d, q) && fixKept(d->seed, q, d->dropout))) {
        if (q == hold->next) {
            hold->next = last + 1;
            return OK;           /* every newly due fix was lost */
        }
        q--;
    }
    hold->next = last + 1;
    if (!isPosition(d->p)) {
        char held[96];
        if (hold->hasFix) {
            snprintf(held, sizeof(held), "the fix at %.17g s", hold->y_time);
        } else {
            snprintf(held, sizeof(held), "no fix yet: y = (0, 0, 0) m, y_time = t0");
        }
        logWarning(comp, "t = %.17g s: fix %llu due at %.17g s not taken: the input p = (%.17g, "
                   "%.17g, %.17g) m is not finite or beyond +/- %g m; the outputs hold %s.",
                   comp->time, (unsigned long long)q, fixTime(d, q), d->p[0], d->p[1], d->p[2],
                   MAX_COORDINATE, held);
        return Warning;
    }
    fixNoise(d->seed, q, n);
    for (int i = 0; i < 3; i++) {
        hold->y[i] = d->p[i] + d->sigma_n * n[i];
    }
    hold->y_time = fixTime(d, q);
    hold->hasFix = true;
    return OK;
}

/* replay: the newest row at or before table time s (row 0 is at or before t0 <= s) */
static void replayFix(const ModelData *d, FixHold *hold, double s) {
    const size_t i = tableRowAtOrBefore(d->rows, d->rowCount, s);
    if (i < d->rowCount) {
        const double *row = d->rows + i * TABLE_COLUMNS;
        memcpy(hold->y, row + 1, sizeof(hold->y));
        hold->y_time = row[0];
        hold->hasFix = true;
    }
}

Status calculateValues(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    double s;

    if (!d->isConfigured) {
        Status status = configure(comp);
        if (status > Warning) {
            return status;
        }
    }
    /* time moved on: the last evaluation at the earlier time (doStep's) is final */
    if (d->hasCurrent && comp->time != d->currentTime) {
        d->committed = d->current;
    }
    d->current = d->committed;
    d->currentTime = comp->time;
    d->hasCurrent = true;
    s = comp->time - d->lag;
    if (!(s >= d->t0)) {
        s = d->t0;
    }
    if (d->mode == LocalizerReplay) {
        replayFix(d, &d->current, s);
        return OK;
    }
    return takeLiveFixes(comp, &d->current, s);
}
