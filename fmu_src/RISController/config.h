#ifndef CONFIG_H
#define CONFIG_H

#include <stdbool.h>
#include <stdint.h>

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
    vr_y_time = 8,
    vr_T_A = 9,
    vr_r_tx = 10,
    vr_ris_normal = 13,
    vr_ris_axis_m = 16,
    vr_ris_axis_n = 19,
    vr_y = 22,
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
    vr_V = 100
};

typedef struct {
    PredictionMode mode;
    double t_d_hat, T_M, f, horizon, outlier_gate;
    uint64_t M, N;
    double r_tx[3], ris_normal[3], ris_axis_m[3], ris_axis_n[3];
    char *lut_file;
    double y[3], y_time;
    bool inputsSet;   /* y or y_time set since instantiation: the start values are no fix */
    KalmanOptions kalman;
    FixScreen screen;
    Estimator estimator;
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

#endif /* CONFIG_H */
