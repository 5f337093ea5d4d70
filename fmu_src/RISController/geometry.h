#ifndef GEOMETRY_H
#define GEOMETRY_H

/* RIS geometry: an M x N uniform planar array, period lambda / 2 (docs/physics.md section 1). */

#include <stddef.h>

typedef struct {
    size_t M;
    size_t N;
    double wavelength;  /* m */
    double k0;          /* rad/m */
    double period;      /* m */
    double *cells;      /* M * N centres (x, y, z) in m, flat index m * N + n */
} RisGeometry;

const char *checkOrientation(const double normal[3], const double axisM[3],
                             const double axisN[3]);
void geometryInit(RisGeometry *geometry, size_t M, size_t N, double frequency,
                  const double axisM[3], const double axisN[3]);
double cellDistance(const double cell[3], const double point[3]);
void cellDistances(const RisGeometry *geometry, const double point[3], double distances[]);
/* The controller keeps its cell centres as three planes, x[0..count), y[0..count) and
   z[0..count), the same numbers: its cell loop then reads them with plain vector loads, where
   (x, y, z) per cell costs shuffles. scratch: 2 count doubles. */
void cellsToPlanes(double cells[], size_t count, double scratch[]);

#endif /* GEOMETRY_H */
