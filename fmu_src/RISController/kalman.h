#ifndef KALMAN_H
#define KALMAN_H

/* The Kalman modes kf-cv, kf-ca, imm and adaptive (controller/kalman.py): the fixes are filtered
   into x = [p, v, a] and the prediction is H F(T_A) x = p + v T_A + a T_A^2 / 2, like OPA. The
   filters run only when a fix is accepted; a control step without one only extrapolates. */

#include <stdbool.h>
#include <stddef.h>

#include "adaptive.h"
#include "imm.h"
#include "observer.h"

#define LADDER_LENGTH 5

/* the tuning of controller/kalman.py's KalmanOptions, and the noise sigma_n the filters assume */
typedef struct {
    double sigma_n, q_scale, a_ref, j_ref, v_prior, a_prior, r_floor, imm_stay, forget, anchor,
        anchor_cv;
    double cv_ladder[LADDER_LENGTH], ca_ladder[LADDER_LENGTH];
} KalmanOptions;

typedef struct {
    PredictionMode mode;
    double r;              /* R's diagonal, max(sigma_n, r_floor)^2, m^2 */
    double vVar, aVar;     /* the prior's velocity and acceleration variances */
    size_t count;          /* fixes taken */
    double y[3], t;        /* the newest fix and its time stamp */
    double x[9];           /* state estimate at the newest fix */
    FilterBank bank;       /* kf-cv, kf-ca, adaptive */
    Imm imm;               /* imm */
} KalmanPredictor;

bool isKalmanMode(PredictionMode mode);
void kalmanDefaultOptions(KalmanOptions *options);
/* the options a setter and a serialized state may hold; NULL, or what is wrong */
const char *kalmanOptionsProblem(const KalmanOptions *options);
void kalmanReset(KalmanPredictor *k, PredictionMode mode, double T_M,
                 const KalmanOptions *options);
void kalmanUpdate(KalmanPredictor *k, const double y[3], double t);
void kalmanStdAfter(const KalmanPredictor *k, double dt, double std[3]);
bool kalmanIsFinite(const KalmanPredictor *k);
/* what a serialized state of the mode may hold */
bool kalmanIsPlausible(const KalmanPredictor *k, PredictionMode mode);

#endif /* KALMAN_H */
