/* A whole run's predicted positions for the Kalman modes, with the controller FMU's own filters
 * (fmu_src/RISController: kalman.c, kalman_filter.c, imm.c, adaptive.c, predictor.c), for the
 * study engines (cosim/engines/predictions.py). It computes what the Python reference's
 * predicted_positions does (cosim/engines/reference.py): every fix is filtered in order, and
 * each control step extrapolates the newest fix stamped at or before it over
 * T_A = min((t_k - t_q) + t_d_hat, horizon). Unlike the FMU (model.c, fixes.c) it screens no fix
 * and holds no setting: the reference does neither, and the caller checks the inputs. Pure
 * (all state on the stack), so a thread pool may run realisations side by side. */
#include <math.h>
#include <stddef.h>

#include "predictor.h"  /* fmu_src/RISController */

#define RIS_EXPORT __attribute__((visibility("default")))

/* the length of the options array and its order: KalmanOptions of kalman.h */
#define RIS_PREDICT_OPTIONS (11 + 2 * LADDER_LENGTH)

enum {
    PredictOk = 0,
    PredictBadMode = -1,      /* not a Kalman mode */
    PredictBadOptions = -2,   /* rejected by kalmanOptionsProblem, or T_M not > 0 */
    PredictBadFixTimes = -3,  /* a fix time stamp not finite or not after the previous one */
    PredictNoFix = -4,        /* a control step before the first fix */
    PredictBadSteps = -5      /* step times not finite or decreasing */
};

/* the number of options risPredictRun reads, so the caller can check its layout */
RIS_EXPORT int risPredictOptionCount(void) {
    return RIS_PREDICT_OPTIONS;
}

static void unpackOptions(const double *v, KalmanOptions *o) {
    o->sigma_n = v[0];
    o->q_scale = v[1];
    o->a_ref = v[2];
    o->j_ref = v[3];
    o->v_prior = v[4];
    o->a_prior = v[5];
    o->r_floor = v[6];
    o->imm_stay = v[7];
    o->forget = v[8];
    o->anchor = v[9];
    o->anchor_cv = v[10];
    for (int i = 0; i < LADDER_LENGTH; i++) {
        o->cv_ladder[i] = v[11 + i];
        o->ca_ladder[i] = v[11 + LADDER_LENGTH + i];
    }
}

/* mode: PredictionMode (4 kf-cv, 5 kf-ca, 6 imm, 7 adaptive); options: RIS_PREDICT_OPTIONS
 * doubles (sigma_n, q_scale, a_ref, j_ref, v_prior, a_prior, r_floor, imm_stay, forget, anchor,
 * anchor_cv, cv_ladder[5], ca_ladder[5]); fix_t (n_fixes) strictly increasing, fix_y
 * (n_fixes, 3); t (K) non-decreasing; r_hat (K, 3) out; r_hat_std (K, 3) out or NULL.
 * Returns PredictOk or a negative code (nothing meaningful is written then). */
RIS_EXPORT int risPredictRun(int mode, double T_M, double t_d_hat, double horizon,
                             const double *options, long n_fixes, const double *fix_t,
                             const double *fix_y, long K, const double *t, double *r_hat,
                             double *r_hat_std) {
    KalmanOptions o;
    Estimator e;
    long q = 0;

    if (!isKalmanMode((PredictionMode)mode)) {
        return PredictBadMode;
    }
    unpackOptions(options, &o);
    if (kalmanOptionsProblem(&o) || !(T_M > 0.0) || !isfinite(T_M)) {
        return PredictBadOptions;
    }
    estimatorReset(&e, (PredictionMode)mode, T_M, &o);
    for (long k = 0; k < K; k++) {
        Prediction p;

        if (!isfinite(t[k]) || (k > 0 && !(t[k] >= t[k - 1]))) {
            return PredictBadSteps;
        }
        /* the reference's searchsorted(fix_t, t, side="right") - 1, one fix at a time */
        for (; q < n_fixes && fix_t[q] <= t[k]; q++) {
            if (!isfinite(fix_t[q]) || (q > 0 && !(fix_t[q] > fix_t[q - 1]))) {
                return PredictBadFixTimes;
            }
            estimatorUpdate(&e, &fix_y[3 * q], fix_t[q]);
        }
        if (q == 0) {
            return PredictNoFix;
        }
        if (r_hat_std) {
            predict(&e, t_d_hat, horizon, t[k], &p);
        } else {
            predictPosition(&e, t_d_hat, horizon, t[k], &p);
        }
        for (int a = 0; a < 3; a++) {
            r_hat[3 * k + a] = p.r_hat[a];
            if (r_hat_std) {
                r_hat_std[3 * k + a] = p.r_hat_std[a];
            }
        }
    }
    return PredictOk;
}
