#ifndef CONFIG_H
#define CONFIG_H

#include <stdbool.h>
#include <stdint.h>

#include "backscatter.h"
#include "cell.h"
#include "delayline.h"
#include "geometry.h"
#include "lut.h"

#define MODEL_IDENTIFIER RISChannel
#define INSTANTIATION_TOKEN "{69280f1c-07d7-4528-be55-b89bb9f1ee54}"

/* FMI 2 has one scalar variable per element, so its array sizes are fixed */
#define FMI2_M 30
#define FMI2_N 30

typedef unsigned int ValueReference;

/* FMI 3 addresses an array by its first value reference; FMI 2 uses one per element. The
   names and references the controller also has are the controller's. */
enum {
    vr_time = 0,
    vr_p_tx = 1,
    vr_q = 2,
    vr_power = 3,
    vr_M = 4,
    vr_N = 5,
    vr_f = 6,
    vr_lut_file = 7,
    vr_reflection = 8,
    vr_t_d = 9,
    vr_r_tx = 10,
    vr_ris_normal = 13,
    vr_ris_axis_m = 16,
    vr_ris_axis_n = 19,
    vr_p = 22,
    vr_r_hat = 25,
    vr_P_r = 28,
    vr_P_ideal = 29,
    vr_loss = 30,
    vr_valid = 31,
    vr_V = 100
};

typedef enum {
    ReflectionIdeal = 1,     /* |Gamma| = 1 at the exact phase for r_hat */
    ReflectionVaractor = 2   /* Gamma(V) of the cell model */
} ReflectionModel;

typedef struct {
    uint64_t M, N;
    double f, p_tx, q, t_d;
    double r_tx[3], ris_normal[3], ris_axis_m[3], ris_axis_n[3];
    PowerModel power;
    ReflectionModel reflection;
    char *lut_file;
    double p[3], r_hat[3];
    double *V;             /* the input, M * N cells: its own block (it is set before configure) */
    bool pSet;             /* p set since instantiation: its start value is no position */
    double P_r, P_ideal, loss;
    bool valid;            /* the outputs come from the inputs as set */
    bool rejecting;        /* in a run of rejected inputs (warned at its first step) */
    DelayLine delay;
    RisGeometry geometry;
    PhaseLut lut;
    CellModel cell;
    double *distTx, *gainTx, *sinTx, *phi, *gamma, *gammaOfBin;
    CellTerms terms;
    double *buffer;        /* owns the cells, the per-cell arrays, the LUT and gammaOfBin */
    size_t bufferLength;
    bool isConfigured;
} ModelData;

size_t cellCount(const ModelData *d);
void attachBuffers(ModelData *d);
struct ModelInstance;

/* the input V, allocated on first use (NULL: out of memory, logged) */
double *inputVoltages(struct ModelInstance *comp);

#endif /* CONFIG_H */
