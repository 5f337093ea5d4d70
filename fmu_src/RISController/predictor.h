#ifndef PREDICTOR_H
#define PREDICTOR_H

/* Predictors: extrapolate the newest fix over the look-ahead T_A (docs/physics.md 5), from the
   observer (naive, OPS, OPA) or a Kalman filter's state (kf-cv, kf-ca, imm, adaptive). The
   Estimator is whichever of the two the mode runs: the Python Predictor subclasses. */

#include <stdbool.h>

#include "kalman.h"
#include "observer.h"

typedef struct {
    double r_hat[3];      /* predicted UE position, m */
    double r_hat_std[3];  /* its standard deviation per axis, m */
    double T_A;           /* look-ahead min((t_k - t_q) + t_d_hat, horizon), s */
    bool capped;          /* (t_k - t_q) + t_d_hat exceeded the horizon */
} Prediction;

typedef struct {
    PredictionMode mode;
    double T_M;
    double sigma_n, v_prior;  /* for r_hat_std of naive, OPS and OPA */
    Observer observer;        /* naive, OPS, OPA */
    Observer unit;            /* OPS, OPA: unit fixes at the observer's times (noiseGain) */
    KalmanPredictor kalman;   /* the Kalman modes */
} Estimator;

void estimatorReset(Estimator *e, PredictionMode mode, double T_M, const KalmanOptions *options);
void estimatorUpdate(Estimator *e, const double y[3], double t);
/* recomputes what the estimator keeps derived from its fixes (after a state was read back) */
void estimatorRefresh(Estimator *e);
size_t estimatorCount(const Estimator *e);
const double *estimatorNewestFix(const Estimator *e);
double estimatorNewestTime(const Estimator *e);
double *estimatorVelocity(Estimator *e);
double *estimatorAcceleration(Estimator *e);
bool estimatorIsFinite(const Estimator *e);
/* the position dt after the newest fix (no cap) and its standard deviation per axis */
void positionAfter(const Estimator *e, double dt, double r[3]);
void stdAfter(const Estimator *e, double dt, double std[3]);
/* the prediction for the control step at t_k: predictPosition leaves r_hat_std unset (it
   costs more than r_hat), predict fills it too */
void predictPosition(const Estimator *e, double t_d_hat, double horizon, double t_k,
                     Prediction *prediction);
void predict(const Estimator *e, double t_d_hat, double horizon, double t_k,
             Prediction *prediction);

#endif /* PREDICTOR_H */
