#ifndef CONFIG_H
#define CONFIG_H

#include <stdbool.h>
#include <stdint.h>

#include "constants.h"
#include "fixes.h"
#include "geometry.h"
#include "kalman.h"
#include "lut.h"
#include "predictor.h"

#define MODEL_IDENTIFIER RISController
#define INSTANTIATION_TOKEN "{f80ea68d-5181-4119-be48-23d67cd9b7bb}"

/* FMI 2 has one scalar variable per element, so its array sizes are fixed */
#define FMI2_M 30
#define FMI2_N 30
#define FMI2_K 4      /* UEs whose inputs FMI 2 exposes (K may be smaller) */

typedef unsigned int ValueReference;

/* FMI 3 addresses an array by its first value reference; FMI 2 uses one per element */
enum {
    vr_time = 0,
    vr_mode = 1,
    vr_t_d_hat = 2,
    vr_T_M = 3,
    vr_M = 4,
    vr_N = 5,
    vr_f = 6,
    vr_lut_file = 7,
    vr_T_A = 9,
    vr_r_tx = 10,
    vr_ris_normal = 13,
    vr_ris_axis_m = 16,
    vr_ris_axis_n = 19,
    vr_r_hat = 25,
    vr_v_hat = 28,
    vr_a_hat = 31,
    vr_horizon = 34,
    vr_outlier_gate = 35,
    vr_valid = 36,
    vr_r_hat_std = 37,
    vr_sigma_n = 40,
    vr_q_scale = 41,
    vr_a_ref = 42,
    vr_j_ref = 43,
    vr_v_prior = 44,
    vr_a_prior = 45,
    vr_r_floor = 46,
    vr_imm_stay = 47,
    vr_forget = 48,
    vr_anchor = 49,
    vr_anchor_cv = 50,
    vr_cv_ladder = 51,
    vr_ca_ladder = 56,
    vr_K = 60,
    vr_slot = 61,
    vr_switch_ahead = 62,
    vr_ue = 63,
    vr_ue_served = 64,
    vr_V = 100,
    /* after V's FMI 2 elements (100 .. 100 + FMI2_M * FMI2_N - 1) */
    vr_y = 1000,        /* FMI 2: UE k's coordinate i at vr_y + 3 (k - 1) + (i - 1) */
    vr_y_time = 1050    /* FMI 2: UE k's at vr_y_time + (k - 1) */
};

/* one UE's fix screen and estimator */
typedef struct {
    FixScreen screen;
    Estimator estimator;
} UeTrack;

typedef struct {
    PredictionMode mode;
    double t_d_hat, T_M, f, horizon, outlier_gate;
    uint64_t M, N;
    double r_tx[3], ris_normal[3], ris_axis_m[3], ris_axis_n[3];
    char *lut_file;
    uint64_t K;       /* UEs */
    double slot;
    bool switch_ahead;   /* serve the UE scheduled at t + t_d_hat, not at t */
    int64_t ue;          /* input: the UE to serve (0: the schedule decides) */
    int64_t ue_served;
    int64_t ueWarned;    /* the bad ue last warned about (0: none since a good one) */
    double y[3 * MAX_UES], y_time[MAX_UES];   /* row k - 1: UE k's fix */
    bool inputsSet[MAX_UES];   /* UE k's y or y_time set: its start values are no fix */
    KalmanOptions kalman;
    UeTrack *tracks;       /* K of them once configured (trackCount) */
    size_t trackCount;
    Prediction prediction;
    bool valid;       /* the outputs are the prediction from the inputs as set */
    bool held;        /* the last prediction was not finite: the outputs are held */
    uint64_t fallbackCells;  /* cells whose remainder took fmod (risControllerFallbackCells) */
    RisGeometry geometry;
    PhaseLut lut;
    double *distTx, *phi, *V;
    double *buffer;  /* owns cells (as planes, cellsToPlanes), distTx, phi, V and the LUT */
    size_t bufferLength;
    bool isConfigured;
} ModelData;

size_t cellCount(const ModelData *d);
void attachBuffers(ModelData *d);
/* the served UE's estimator; NULL before the tracks are allocated */
Estimator *servedEstimator(ModelData *d);

#endif /* CONFIG_H */
