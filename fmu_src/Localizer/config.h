#ifndef CONFIG_H
#define CONFIG_H

/* Localizer: sample-and-hold of the UE position every T_M with seeded Gaussian noise and
   dropouts (live), or fixes replayed from a table (docs/plant-fmus.md). */

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define MODEL_IDENTIFIER Localizer
#define INSTANTIATION_TOKEN "{9b2e47c1-0f6a-4d38-b5e2-71c4a8d3e609}"

#define LOCALIZER_DEFAULT_T_M 0.1     /* s */
#define LOCALIZER_DEFAULT_T 0.001     /* s: the step grid of the fix times */
#define FIXES_FILE_NAME "fixes.csv"   /* replay with an empty fix_file: in the resources folder */
#define MAX_FIX_INDEX 4503599627370496u  /* 2^52: the most fixes of one run (q stays exact) */

typedef unsigned int ValueReference;

/* FMI 3 addresses an array by its first value reference; FMI 2 uses one per element */
enum {
    vr_time = 0,
    vr_mode = 1,
    vr_T_M = 2,
    vr_T = 3,
    vr_sigma_n = 4,
    vr_seed = 5,
    vr_dropout = 6,
    vr_lag = 7,
    vr_fix_file = 8,
    vr_p = 9,
    vr_y = 12,
    vr_y_time = 15
};

typedef enum {
    LocalizerLive = 1,
    LocalizerReplay = 2
} LocalizerMode;

/* what the outputs hold after the fixes due up to some time */
typedef struct {
    uint64_t next;      /* live: the index q of the first fix not yet due */
    bool hasFix;        /* a fix was taken (else y, y_time hold (0, 0, 0) m and t0) */
    double y[3], y_time;
} FixHold;

typedef struct {
    LocalizerMode mode;
    double T_M, T, sigma_n, dropout, lag;
    uint64_t seed;
    char *fix_file;
    double p[3];
    double t0;               /* the run's start time */
    /* the outputs of the communication point before the current one, and of the current one
       (recomputed from `committed` at every evaluation, so they follow the inputs as set) */
    FixHold committed, current;
    double currentTime;
    bool hasCurrent;
    double *rows;            /* replay: the fix table, TABLE_COLUMNS doubles per row */
    size_t rowCount;
    bool isConfigured;
} ModelData;

#endif /* CONFIG_H */
