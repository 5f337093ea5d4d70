#include <math.h>
#include <string.h>

#include "constants.h"
#include "geometry.h"

static double dot(const double a[3], const double b[3]) {
    return (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
}

static int isUnit(const double a[3]) {
    return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2])
           && fabs(sqrt(dot(a, a)) - 1.0) <= ORTHONORMAL_TOLERANCE;
}

const char *checkOrientation(const double normal[3], const double axisM[3],
                             const double axisN[3]) {
    if (!isUnit(normal)) {
        return "ris_normal must be a finite unit vector";
    }
    if (!isUnit(axisM)) {
        return "ris_axis_m must be a finite unit vector";
    }
    if (!isUnit(axisN)) {
        return "ris_axis_n must be a finite unit vector";
    }
    if (fabs(dot(normal, axisM)) > ORTHONORMAL_TOLERANCE) {
        return "ris_normal and ris_axis_m must be orthogonal";
    }
    if (fabs(dot(normal, axisN)) > ORTHONORMAL_TOLERANCE) {
        return "ris_normal and ris_axis_n must be orthogonal";
    }
    if (fabs(dot(axisM, axisN)) > ORTHONORMAL_TOLERANCE) {
        return "ris_axis_m and ris_axis_n must be orthogonal";
    }
    return NULL;
}

void geometryInit(RisGeometry *geometry, size_t M, size_t N, double frequency,
                  const double axisM[3], const double axisN[3]) {
    geometry->M = M;
    geometry->N = N;
    geometry->wavelength = C0 / frequency;
    geometry->period = geometry->wavelength / 2.0;
    geometry->k0 = TWO_PI / geometry->wavelength;
    for (size_t m = 0; m < M; m++) {
        double sM = ((double)m - (double)(M - 1) / 2.0) * geometry->period;
        for (size_t n = 0; n < N; n++) {
            double sN = ((double)n - (double)(N - 1) / 2.0) * geometry->period;
            double *cell = geometry->cells + 3 * (m * N + n);
            for (size_t i = 0; i < 3; i++) {
                cell[i] = sM * axisM[i] + sN * axisN[i];
            }
        }
    }
}

double cellDistance(const double cell[3], const double point[3]) {
    double d0 = point[0] - cell[0];
    double d1 = point[1] - cell[1];
    double d2 = point[2] - cell[2];
    return sqrt((d0 * d0 + d1 * d1) + d2 * d2);
}

void cellDistances(const RisGeometry *geometry, const double point[3], double distances[]) {
    size_t count = geometry->M * geometry->N;
    for (size_t i = 0; i < count; i++) {
        distances[i] = cellDistance(geometry->cells + 3 * i, point);
    }
}

/* in place, i <= 3 i: cells[i] = x_i never overwrites a coordinate still to be read */
void cellsToPlanes(double cells[], size_t count, double scratch[]) {
    for (size_t i = 0; i < count; i++) {
        scratch[i] = cells[3 * i + 1];
        scratch[count + i] = cells[3 * i + 2];
        cells[i] = cells[3 * i];
    }
    memcpy(cells + count, scratch, 2 * count * sizeof(double));
}
