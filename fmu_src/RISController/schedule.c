#include <math.h>

#include "constants.h"
#include "schedule.h"

#define EXACT_LIMIT 9007199254740992.0   /* 2^53: above it floor() no longer counts slots */

int64_t slotUe(double t, uint64_t K, double slot) {
    const double x = t / slot + SLOT_TOLERANCE;
    double r;

    if (!(fabs(x) < EXACT_LIMIT)) {
        return 1;
    }
    r = fmod(floor(x), (double)K);
    if (r < 0.0) {
        r += (double)K;
    }
    return (int64_t)r + 1;
}
