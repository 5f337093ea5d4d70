#include <math.h>

#include "beamformer.h"
#include "constants.h"
#include "phase.h"

/* phi = mod(k0 (|r_tx - c| + |r_rx - c|) + pi, 2 pi) - pi, in the reference's order. The
   vectorisable exact remainder holds below MOD_LIMIT; beyond it (or for non-finite
   positions) the C library's fmod gives the same numbers, one cell at a time. */
RIS_CLONES void beamformerPhases(const RisGeometry *geometry, const double distTx[],
                                 const double rRx[3], double phi[]) {
    size_t count = geometry->M * geometry->N;
    const double *cells = geometry->cells;
    const double k0 = geometry->k0, x0 = rRx[0], x1 = rRx[1], x2 = rRx[2];
    int outside = 0;
    for (size_t i = 0; i < count; i++) {
        double d0 = x0 - cells[3 * i], d1 = x1 - cells[3 * i + 1], d2 = x2 - cells[3 * i + 2];
        double x = k0 * (distTx[i] + sqrt((d0 * d0 + d1 * d1) + d2 * d2)) + PI;
        outside |= !(x < MOD_LIMIT);
        phi[i] = risModTwoPi(x) - PI;
    }
    if (outside) {
        for (size_t i = 0; i < count; i++) {
            double distRx = cellDistance(cells + 3 * i, rRx);
            phi[i] = fmod(k0 * (distTx[i] + distRx) + PI, TWO_PI) - PI;
        }
    }
}
