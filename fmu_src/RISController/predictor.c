#include <math.h>
#include <string.h>

#include "predictor.h"

void estimatorReset(Estimator *e, PredictionMode mode, double T_M, const KalmanOptions *o) {
    memset(e, 0, sizeof(*e));
    e->mode = mode;
    e->T_M = T_M;
    e->sigma_n = o->sigma_n;
    e->v_prior = o->v_prior;
    if (isKalmanMode(mode)) {
        kalmanReset(&e->kalman, mode, T_M, o);
    }
}

/* The observer of unit fixes (fix j = 1 on axis j) at the time stamps of the newest fixes: its
   prediction is the weight of each fix in r_hat (noiseGain). It changes only with a fix, so it
   is kept rather than rebuilt every step. */
static void updateUnitObserver(Estimator *e) {
    const size_t n = e->observer.count < 3 ? e->observer.count : 3;
    observerReset(&e->unit);
    for (size_t j = n; j-- > 0;) {
        double y[3] = {0.0, 0.0, 0.0};
        y[j] = 1.0;
        observerUpdate(&e->unit, e->mode, e->T_M, y, e->observer.t[j]);
    }
}

void estimatorUpdate(Estimator *e, const double y[3], double t) {
    if (isKalmanMode(e->mode)) {
        kalmanUpdate(&e->kalman, y, t);
    } else {
        observerUpdate(&e->observer, e->mode, e->T_M, y, t);
        updateUnitObserver(e);
    }
}

void estimatorRefresh(Estimator *e) {
    if (!isKalmanMode(e->mode)) {
        updateUnitObserver(e);
    }
}

size_t estimatorCount(const Estimator *e) {
    return isKalmanMode(e->mode) ? e->kalman.count : e->observer.count;
}

const double *estimatorNewestFix(const Estimator *e) {
    return isKalmanMode(e->mode) ? e->kalman.y : e->observer.y[0];
}

double estimatorNewestTime(const Estimator *e) {
    return isKalmanMode(e->mode) ? e->kalman.t : e->observer.t[0];
}

double *estimatorVelocity(Estimator *e) {
    return isKalmanMode(e->mode) ? e->kalman.x + 3 : e->observer.v;
}

double *estimatorAcceleration(Estimator *e) {
    return isKalmanMode(e->mode) ? e->kalman.x + 6 : e->observer.a;
}

bool estimatorIsFinite(const Estimator *e) {
    return isKalmanMode(e->mode) ? kalmanIsFinite(&e->kalman) : observerIsFinite(&e->observer);
}

static void extrapolate(const Observer *observer, PredictionMode mode, double T_A, double r[3]) {
    const double *y = observer->y[0];
    const double *v = observer->v;
    const double *a = observer->a;

    for (int i = 0; i < 3; i++) {
        switch (mode) {
            case ModeOps:
                r[i] = y[i] + v[i] * T_A;
                break;
            case ModeOpa:
                r[i] = y[i] + v[i] * T_A + 0.5 * a[i] * T_A * T_A;
                break;
            default:
                r[i] = y[i];
                break;
        }
    }
}

void positionAfter(const Estimator *e, double dt, double r[3]) {
    if (isKalmanMode(e->mode)) {
        extrapolateState(e->kalman.x, dt, r);
    } else {
        extrapolate(&e->observer, e->mode, dt, r);
    }
}

/* sqrt(sum_j c_j^2) of the prediction r = sum_j c_j y_j dt after the newest fix: the weights are
   the prediction from unit fixes (fix j = 1 on axis j) at the same time stamps (e->unit) */
static double noiseGain(const Estimator *e, double dt) {
    double c[3];
    extrapolate(&e->unit, e->mode, dt, c);
    return sqrt((c[0] * c[0] + c[1] * c[1]) + c[2] * c[2]);
}

void stdAfter(const Estimator *e, double dt, double std[3]) {
    double s;

    if (isKalmanMode(e->mode)) {
        kalmanStdAfter(&e->kalman, dt, std);
        return;
    }
    if (e->mode == ModeNaive) {
        const double drift = e->v_prior * dt;
        s = sqrt(e->sigma_n * e->sigma_n + drift * drift);
    } else {
        s = e->sigma_n * noiseGain(e, dt);
    }
    std[0] = std[1] = std[2] = s;
}

void predictPosition(const Estimator *e, double t_d_hat, double horizon, double t_k,
                     Prediction *prediction) {
    double T_A = (t_k - estimatorNewestTime(e)) + t_d_hat;

    prediction->capped = !(T_A <= horizon);
    prediction->T_A = prediction->capped ? horizon : T_A;
    positionAfter(e, prediction->T_A, prediction->r_hat);
}

void predict(const Estimator *e, double t_d_hat, double horizon, double t_k,
             Prediction *prediction) {
    predictPosition(e, t_d_hat, horizon, t_k, prediction);
    stdAfter(e, prediction->T_A, prediction->r_hat_std);
}
