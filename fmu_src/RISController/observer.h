#ifndef OBSERVER_H
#define OBSERVER_H

/* Kinematic observers: velocity and acceleration from the last fixes (docs/physics.md 5). */

#include <stdbool.h>
#include <stddef.h>

typedef enum {
    ModeNaive = 1,
    ModeOps = 2,
    ModeOpa = 3,
    ModeKfCv = 4,      /* the Kalman modes of kalman.h */
    ModeKfCa = 5,
    ModeImm = 6,
    ModeAdaptive = 7
} PredictionMode;

typedef struct {
    size_t count;     /* fixes received so far */
    double y[3][3];   /* the last three fixes, m, newest first */
    double t[3];      /* their time stamps, s */
    double v[3];      /* velocity estimate, m/s */
    double a[3];      /* acceleration estimate, m/s^2 */
} Observer;

void observerReset(Observer *observer);
bool observerIsFinite(const Observer *observer);
void observerUpdate(Observer *observer, PredictionMode mode, double T_M, const double y[3],
                    double t);

#endif /* OBSERVER_H */
