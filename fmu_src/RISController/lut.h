#ifndef LUT_H
#define LUT_H

/* Phase-to-voltage look-up table, L uniform bins over [-pi, pi) (docs/physics.md section 3). */

#include <stddef.h>

#define LUT_HEADER "phase_rad,voltage_V"

typedef struct {
    size_t L;
    double *voltages;  /* V, one per bin */
} PhaseLut;

void lutVoltages(const PhaseLut *lut, const double phi[], double V[], size_t count);
int lutRead(const char *path, double voltages[], size_t capacity, size_t *L, char *message,
            size_t messageSize);

#endif /* LUT_H */
