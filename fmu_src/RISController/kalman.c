#include <math.h>
#include <string.h>

#include "constants.h"
#include "kalman.h"

bool isKalmanMode(PredictionMode mode) {
    return mode >= ModeKfCv && mode <= ModeAdaptive;
}

void kalmanDefaultOptions(KalmanOptions *o) {
    static const double cv[LADDER_LENGTH] = DEFAULT_CV_LADDER, ca[LADDER_LENGTH] =
        DEFAULT_CA_LADDER;
    o->sigma_n = DEFAULT_SIGMA_N;
    o->q_scale = DEFAULT_Q_SCALE;
    o->a_ref = DEFAULT_A_REF;
    o->j_ref = DEFAULT_J_REF;
    o->v_prior = DEFAULT_V_PRIOR;
    o->a_prior = DEFAULT_A_PRIOR;
    o->r_floor = DEFAULT_R_FLOOR;
    o->imm_stay = DEFAULT_IMM_STAY;
    o->forget = DEFAULT_FORGET;
    o->anchor = DEFAULT_ANCHOR;
    o->anchor_cv = DEFAULT_ANCHOR_CV;
    memcpy(o->cv_ladder, cv, sizeof(cv));
    memcpy(o->ca_ladder, ca, sizeof(ca));
}

static bool nonNegative(double x) {
    return isfinite(x) && x >= 0.0;
}

const char *kalmanOptionsProblem(const KalmanOptions *o) {
    const double values[] = {o->sigma_n, o->q_scale, o->a_ref, o->j_ref, o->v_prior,
                             o->a_prior};
    for (size_t i = 0; i < sizeof(values) / sizeof(values[0]); i++) {
        if (!nonNegative(values[i])) {
            return "sigma_n, q_scale, a_ref, j_ref, v_prior and a_prior must be finite and >= 0";
        }
    }
    for (int i = 0; i < LADDER_LENGTH; i++) {
        if (!nonNegative(o->cv_ladder[i]) || !nonNegative(o->ca_ladder[i])) {
            return "cv_ladder and ca_ladder must be finite and >= 0";
        }
    }
    if (!(isfinite(o->r_floor) && o->r_floor > 0.0)) {
        return "r_floor must be finite and > 0";
    }
    if (!(o->imm_stay > 0.0 && o->imm_stay < 1.0)) {
        return "imm_stay must lie in (0, 1)";
    }
    if (!(o->forget >= 0.0 && o->forget <= 1.0) || !(o->anchor >= 0.0 && o->anchor <= 1.0)
        || !(o->anchor_cv >= 0.0 && o->anchor_cv <= 1.0)) {
        return "forget, anchor and anchor_cv must lie in [0, 1]";
    }
    return NULL;
}

static void addFilter(FilterBank *bank, MotionModel model, double density) {
    MotionFilter *f = &bank->filter[bank->n++];
    memset(f, 0, sizeof(*f));
    f->model = model;
    f->density = density;
}

/* the filters in controller/kalman.py's order: kf-cv, kf-ca; adaptive adds the ladders */
void kalmanReset(KalmanPredictor *k, PredictionMode mode, double T_M, const KalmanOptions *o) {
    const double q = o->q_scale, qCv = q * (o->a_ref * o->a_ref) * T_M,
                 qCa = q * (o->j_ref * o->j_ref) * T_M, sigma = fmax(o->sigma_n, o->r_floor);
    const double density[2] = {qCv, qCa};
    double prior[BANK_SIZE];

    memset(k, 0, sizeof(*k));
    k->mode = mode;
    k->r = sigma * sigma;
    k->vVar = o->v_prior * o->v_prior;
    k->aVar = o->a_prior * o->a_prior;
    immInit(&k->imm, density, o->imm_stay);
    if (mode == ModeKfCv || mode == ModeAdaptive) {
        addFilter(&k->bank, MotionCV, qCv);
    }
    if (mode == ModeKfCa || mode == ModeAdaptive) {
        addFilter(&k->bank, MotionCA, qCa);
    }
    if (mode == ModeAdaptive) {
        for (int i = 0; i < LADDER_LENGTH; i++) {
            if (o->cv_ladder[i] != o->a_ref) {
                addFilter(&k->bank, MotionCV, q * o->cv_ladder[i] * o->cv_ladder[i] * T_M);
            }
        }
        for (int i = 0; i < LADDER_LENGTH; i++) {
            if (o->ca_ladder[i] != o->j_ref) {
                addFilter(&k->bank, MotionCA, q * o->ca_ladder[i] * o->ca_ladder[i] * T_M);
            }
        }
        bankPriorWeights(k->bank.n, o->anchor, o->anchor_cv, prior);
    }
    bankInit(&k->bank, mode == ModeAdaptive ? prior : NULL, o->forget);
}

void kalmanUpdate(KalmanPredictor *k, const double y[3], double t) {
    if (k->count == 0) {
        if (k->mode == ModeImm) {
            immStart(&k->imm, y, k->r, k->vVar, k->aVar);
            memcpy(k->x, k->imm.filter[0].x, sizeof(k->x));
        } else {
            bankStart(&k->bank, y, k->r, k->vVar, k->aVar);
            memcpy(k->x, k->bank.filter[0].x, sizeof(k->x));   /* every filter: [y, 0, 0] */
        }
    } else if (k->mode == ModeImm) {
        immStep(&k->imm, t - k->t, y, k->r);
        memcpy(k->x, k->imm.x, sizeof(k->x));
    } else {
        bankStep(&k->bank, t - k->t, y, k->r);
        bankState(&k->bank, k->x);
    }
    memcpy(k->y, y, sizeof(k->y));
    k->t = t;
    k->count++;
}

void kalmanStdAfter(const KalmanPredictor *k, double dt, double std[3]) {
    double mean[3], variance[3];

    extrapolateState(k->x, dt, mean);
    if (k->mode == ModeImm) {
        immPositionVariance(&k->imm, dt, mean, variance);
    } else {
        bankPositionVariance(&k->bank, dt, mean, variance);
    }
    for (int a = 0; a < 3; a++) {
        std[a] = sqrt(variance[a]);
    }
}

bool kalmanIsFinite(const KalmanPredictor *k) {
    return allFinite(k->x, 9)
           && (k->mode == ModeImm ? immIsFinite(&k->imm) : bankIsFinite(&k->bank));
}

static bool validModel(MotionModel model) {
    return model == MotionCV || model == MotionCA;
}

bool kalmanIsPlausible(const KalmanPredictor *k, PredictionMode mode) {
    const FilterBank *b = &k->bank;
    const Imm *imm = &k->imm;

    if (k->mode != mode || b->n > BANK_SIZE || !allFinite(k->x, 9) || !allFinite(k->y, 3)
        || !isfinite(k->t) || !isfinite(k->r) || !isfinite(k->vVar) || !isfinite(k->aVar)
        || !allFinite(b->logPrior, BANK_SIZE) || !allFinite(b->score, BANK_SIZE)
        || !allFinite(b->w, BANK_SIZE) || !isfinite(b->forget) || !isfinite(imm->stay)
        || !allFinite(imm->mu, 2) || !allFinite(imm->cbar, 2)
        || !allFinite(&imm->omega[0][0], 4) || !allFinite(imm->x, 9)) {
        return false;
    }
    for (size_t i = 0; i < BANK_SIZE; i++) {
        const MotionFilter *f = &b->filter[i];
        if (!validModel(f->model) || !isfinite(f->density) || !allFinite(f->x, 9)
            || !allFinite(&f->P[0][0], 9) || !isfinite(f->logLikelihood)) {
            return false;
        }
    }
    for (size_t j = 0; j < 2; j++) {
        const FullFilter *f = &imm->filter[j];
        if (!validModel(f->model) || !isfinite(f->density) || !allFinite(f->x, 9)
            || !allFinite(&f->P[0][0], 81) || !isfinite(f->likelihood)) {
            return false;
        }
    }
    return true;
}
