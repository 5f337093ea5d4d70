#include <float.h>
#include <math.h>
#include <string.h>

#include "constants.h"
#include "fixes.h"

static FixVerdict screenInputs(const Estimator *estimator, const FixRules *rules,
                               const double y[3], double yTime, double time, double *residual) {
    double age;

    for (int i = 0; i < 3; i++) {
        if (!isfinite(y[i])) {
            return FixNotFinite;
        }
    }
    if (!isfinite(yTime)) {
        return FixNotFinite;
    }
    for (int i = 0; i < 3; i++) {
        if (!(fabs(y[i]) <= MAX_COORDINATE)) {
            return FixOutOfRange;
        }
    }
    if (yTime > time + FUTURE_TOLERANCE * rules->T_M + 4.0 * DBL_EPSILON * fabs(time)) {
        return FixInFuture;
    }
    if (estimatorCount(estimator) == 0) {
        return FixAccepted;
    }
    age = yTime - estimatorNewestTime(estimator);
    if (age == 0.0) {
        const double *newest = estimatorNewestFix(estimator);
        return y[0] == newest[0] && y[1] == newest[1] && y[2] == newest[2] ? FixNewest
                                                                           : FixSameTime;
    }
    if (!(age > 0.0)) {
        return FixNotAfter;
    }
    if (age < MIN_FIX_INTERVAL * rules->T_M) {
        return FixTooClose;
    }
    if (rules->outlierGate > 0.0 && age <= rules->horizon) {
        double r[3], d[3];
        positionAfter(estimator, age, r);
        for (int i = 0; i < 3; i++) {
            d[i] = y[i] - r[i];
        }
        *residual = sqrt((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]);
        if (!(*residual <= rules->outlierGate)) {
            return FixOutlier;
        }
    }
    return FixAccepted;
}

FixVerdict takeFix(FixScreen *screen, Estimator *estimator, const FixRules *rules,
                   const double y[3], double yTime, double time, double *residual) {
    const double input[4] = {y[0], y[1], y[2], yTime};
    FixVerdict verdict;
    Estimator next;

    if (screen->hasSeen && memcmp(screen->seen, input, sizeof(input)) == 0) {
        return FixUnchanged;
    }
    memcpy(screen->seen, input, sizeof(input));
    screen->hasSeen = true;
    *residual = 0.0;
    verdict = screenInputs(estimator, rules, y, yTime, time, residual);
    screen->inputIsFix = verdict == FixNewest;
    if (verdict != FixAccepted) {
        return verdict;
    }
    next = *estimator;
    estimatorUpdate(&next, y, yTime);
    if (!estimatorIsFinite(&next)) {
        return FixDegenerate;
    }
    *estimator = next;
    screen->inputIsFix = true;
    return FixAccepted;
}

const char *fixVerdictText(FixVerdict verdict) {
    switch (verdict) {
        case FixUnchanged: return "unchanged";
        case FixAccepted: return "accepted";
        case FixNewest: return "the newest fix";
        case FixNotFinite: return "y or y_time is not finite";
        case FixOutOfRange: return "a coordinate of y exceeds the range";
        case FixSameTime: return "y changed but y_time did not (a new fix needs a new time stamp)";
        case FixNotAfter: return "y_time is not after the newest fix's";
        case FixTooClose: return "y_time is less than 1e-6 T_M after the newest fix's";
        case FixInFuture: return "y_time is after the FMU's current time";
        case FixOutlier: return "y is farther than outlier_gate from the prediction";
        case FixDegenerate: return "the estimates from it would not be finite (interval too short)";
    }
    return "unknown";
}
