#ifndef FIXES_H
#define FIXES_H

/* Which inputs become fixes: a changed (y, y_time) is screened before the estimator takes it
   (docs/reliability.md). A rejected fix leaves the estimator as it was, like a dropout. */

#include <stdbool.h>

#include "predictor.h"

typedef enum {
    FixUnchanged,    /* the inputs are those screened last time */
    FixAccepted,     /* a new fix, taken by the estimator */
    FixNewest,       /* the inputs are the newest accepted fix again */
    FixNotFinite,
    FixOutOfRange,
    FixSameTime,     /* y_time of the newest fix with a different y */
    FixNotAfter,     /* y_time before the newest fix's */
    FixTooClose,     /* y_time less than MIN_FIX_INTERVAL * T_M after the newest fix's */
    FixInFuture,     /* y_time after the FMU's current time */
    FixOutlier,      /* farther than outlier_gate from the prediction for y_time */
    FixDegenerate    /* the estimates would not be finite */
} FixVerdict;

typedef struct {
    double seen[4];   /* the inputs (y, y_time) screened last, compared bit for bit */
    bool hasSeen;
    bool inputIsFix;  /* they are the newest accepted fix */
} FixScreen;

typedef struct {
    double T_M, horizon, outlierGate;
} FixRules;

FixVerdict takeFix(FixScreen *screen, Estimator *estimator, const FixRules *rules,
                   const double y[3], double yTime, double time, double *residual);
const char *fixVerdictText(FixVerdict verdict);

#endif /* FIXES_H */
