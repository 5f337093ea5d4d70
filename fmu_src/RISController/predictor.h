#ifndef PREDICTOR_H
#define PREDICTOR_H

/* Kinematic predictors: extrapolate the newest fix over the look-ahead T_A (docs/physics.md 5). */

#include <stdbool.h>

#include "observer.h"

typedef struct {
    double r_hat[3];  /* predicted UE position, m */
    double T_A;       /* look-ahead min((t_k - t_q) + t_d_hat, horizon), s */
    bool capped;      /* (t_k - t_q) + t_d_hat exceeded the horizon */
} Prediction;

void extrapolate(const Observer *observer, PredictionMode mode, double T_A, double r[3]);
void predict(const Observer *observer, PredictionMode mode, double t_d_hat, double horizon,
             double t_k, Prediction *prediction);

#endif /* PREDICTOR_H */
