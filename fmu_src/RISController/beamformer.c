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

/* The controller's step, beamformerPhases followed by lutVoltages for cell centres stored as
   planes (cellsToPlanes), with the same numbers. It runs in blocks of cells in short passes
   (arguments, phases, bins, voltages) rather than one loop: on the machines measured (Zen 2)
   the out-of-order window holds too few iterations of the whole chain (square root, remainder,
   bin) to keep the square-root unit busy, and the passes stay in L1. */
#define VOLTAGE_BLOCK 256

/* x = k0 (|r_tx - c| + |r_rx - c|) + pi for n cells, in the reference's order */
RIS_CLONES static void blockArguments(const double *restrict cx, const double *restrict cy,
                                      const double *restrict cz, const double *restrict distTx,
                                      size_t n, double k0, const double rRx[3],
                                      double *restrict x) {
    const double x0 = rRx[0], x1 = rRx[1], x2 = rRx[2];
    for (size_t i = 0; i < n; i++) {
        double d0 = x0 - cx[i], d1 = x1 - cy[i], d2 = x2 - cz[i];
        x[i] = k0 * (distTx[i] + sqrt((d0 * d0 + d1 * d1) + d2 * d2)) + PI;
    }
}

/* phi = mod(x, 2 pi) - pi; 1 if some x is not below MOD_LIMIT (the caller redoes those cells) */
RIS_CLONES static int blockPhases(const double *restrict x, size_t n, double *restrict phi) {
    int outside = 0;
    for (size_t i = 0; i < n; i++) {
        outside |= !(x[i] < MOD_LIMIT);
        phi[i] = risModTwoPi(x[i]) - PI;
    }
    return outside;
}

size_t beamformerVoltages(const RisGeometry *geometry, const double distTx[],
                          const double rRx[3], const PhaseLut *lut, double V[]) {
    const size_t count = geometry->M * geometry->N;
    const double *cx = geometry->cells, *cy = cx + count, *cz = cy + count;
    double x[VOLTAGE_BLOCK], phi[VOLTAGE_BLOCK];
    size_t fallback = 0;
    for (size_t start = 0; start < count; start += VOLTAGE_BLOCK) {
        size_t n = count - start < VOLTAGE_BLOCK ? count - start : VOLTAGE_BLOCK;
        blockArguments(cx + start, cy + start, cz + start, distTx + start, n, geometry->k0, rRx,
                       x);
        if (blockPhases(x, n, phi)) {
            for (size_t i = 0; i < n; i++) {        /* below MOD_LIMIT both are the same */
                if (!(x[i] < MOD_LIMIT)) {
                    phi[i] = fmod(x[i], TWO_PI) - PI;
                    fallback++;
                }
            }
        }
        lutVoltages(lut, phi, V + start, n);
    }
    return fallback;
}
