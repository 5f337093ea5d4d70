#ifndef KALMAN_FILTER_H
#define KALMAN_FILTER_H

/* One Kalman filter of the Kalman modes: constant velocity (CV) or constant acceleration (CA) on
   the state x = [p (3), v (3), a (3)], x[3 * d + axis] (controller/kalman_filter.py).
   F(h) = kron(F1(h), I3), H = [I3 0 0], Q(h) = q kron(Q1(h), I3), R = r I3, and the prior is
   the same on every axis, so the axes share one 3 x 3 covariance P1 (P = kron(P1, I3)): this
   is the form kf-cv, kf-ca and the adaptive bank run in. The update is the Joseph form, and P1
   is made exactly symmetric after every predict and update, as in the Python reference. */

#include <stdbool.h>
#include <stddef.h>

typedef enum {
    MotionCV,  /* white-noise acceleration, density m^2/s^3; the acceleration state held at 0 */
    MotionCA   /* white-noise jerk, density m^2/s^5 */
} MotionModel;

typedef struct {
    MotionModel model;
    double density;        /* process-noise density q */
    double x[9];           /* state estimate */
    double P[3][3];        /* covariance of one axis */
    double logLikelihood;  /* of the last fix's innovation */
} MotionFilter;

/* F1(h) and Q1(h) (Q1 without the density) of a model */
void motionMatrices(MotionModel model, double h, double F1[3][3], double Q1[3][3]);
/* the position variance the process noise adds over dt, m^2 */
double positionNoise(MotionModel model, double density, double dt);
/* x = [y, 0, 0], P1 = diag(r, vVar, aVar) (aVar is 0 for CV) */
void motionFilterStart(MotionFilter *f, const double y[3], double r, double vVar, double aVar);
/* predict over h with F1, Q1 (motionMatrices of the filter's model) and update with y */
void motionFilterStep(MotionFilter *f, double F1[3][3], double Q1[3][3],
                      const double y[3], double r);
/* mean (3) and variance (one per axis, equal) of the position dt after the newest fix */
void motionFilterPosition(const MotionFilter *f, double dt, double mean[3], double *variance);
bool motionFilterIsFinite(const MotionFilter *f);
/* every one of n values is finite */
bool allFinite(const double values[], size_t n);

/* shared by the full-covariance filters of the IMM: x = kron(F1, I3) x; the log-likelihood of
   an innovation e ~ N(0, S); the position dt after a state */
void propagateState(double F1[3][3], double x[9]);
double gaussianLogLikelihood(const double e[3], double S[3][3]);
void extrapolateState(const double x[9], double dt, double r[3]);

#endif /* KALMAN_FILTER_H */
