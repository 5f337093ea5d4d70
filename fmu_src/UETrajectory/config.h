#ifndef CONFIG_H
#define CONFIG_H

/* UETrajectory: the UE's true position played from a time table (docs/plant-fmus.md). */

#include <stdbool.h>
#include <stddef.h>

#define MODEL_IDENTIFIER UETrajectory
#define INSTANTIATION_TOKEN "{3c6f1a52-8e0d-4b7e-9a41-5d2f7c90b1e3}"

#define TRAJECTORY_FILE_NAME "trajectory.csv"   /* in the FMU's resources folder */
#define DEFAULT_LEAD 0.0                        /* s */

typedef unsigned int ValueReference;

/* FMI 3 addresses an array by its first value reference; FMI 2 uses one per element */
enum {
    vr_time = 0,
    vr_lead = 1,
    vr_trajectory_file = 2,
    vr_p = 3
};

typedef struct {
    char *trajectory_file;
    double lead;
    double p[3];
    double *rows;           /* the table, TABLE_COLUMNS doubles per row */
    size_t rowCount;
    bool warnedBefore;      /* t + lead was before the first row (warned once) */
    bool warnedAfter;       /* ... after the last row */
    bool isConfigured;
} ModelData;

#endif /* CONFIG_H */
