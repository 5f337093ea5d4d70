#ifndef LUT_H
#define LUT_H

/* Phase-to-voltage look-up table, L uniform bins over [-pi, pi) (docs/physics.md section 3). */

#include <stddef.h>

/* The file format (docs/fmu.md, "The LUT file"), the same in controller/lut.py: */
#define LUT_HEADER "phase_rad,voltage_V"
#define LUT_MAX_LINE 4096           /* bytes of a line, without its LF or CR LF */
#define LUT_MAX_FILE_SIZE 67108864  /* bytes (64 MiB, physics/datafiles.py's read_text limit) */

typedef struct {
    size_t L;
    double *voltages;  /* V, one per bin */
} PhaseLut;

void lutVoltages(const PhaseLut *lut, const double phi[], double V[], size_t count);
int lutRead(const char *path, double voltages[], size_t capacity, size_t *L, char *message,
            size_t messageSize);

#endif /* LUT_H */
