#ifndef BACKSCATTER_H
#define BACKSCATTER_H

/* BS-RIS-UE backscatter power (Appendix A of the paper; docs/physics.md section 7): the twin
   of plant/backscatter.py's Channel, term for term and in its order of operations. */

#include <stdbool.h>
#include <stddef.h>

#include "cell.h"
#include "geometry.h"

typedef enum {
    PowerCoherent = 1,   /* Pt lambda^2 / (4 pi)^3 |sum amp g|^2, the bistatic radar equation */
    PowerPaper = 2       /* Pt lambda^2 / (4 pi)^2 |sum weight g^2|, eq. (Pr) as printed */
} PowerModel;

/* the per-cell transmit side (fixed for a run): BS distance, G_t cos^2(theta_t), sin(theta_t) */
typedef struct {
    const RisGeometry *geometry;
    const double *distTx, *gainTx, *sinTx;
} TransmitTerms;

/* the receive side of one UE position: amp (coherent) or weight (paper) per cell and the path
   phasor exp(-j k0 (|r^t| + |r^r|)) */
typedef struct {
    double *term, *path, *phasorRe, *phasorIm;
} CellTerms;

/* fills distTx, gainTx and sinTx; false if any is not finite (r_tx at a cell or at 0) */
bool transmitTermsInit(const RisGeometry *geometry, const double rTx[3], const double normal[3],
                       double q, double distTx[], double gainTx[], double sinTx[]);
/* the terms at the UE position p; returns the smallest cell distance, m (its cell in *nearest) */
double cellTermsAt(const TransmitTerms *tx, const double normal[3], const double p[3],
                   PowerModel power, const CellTerms *terms, size_t *nearest);
/* the cell sum for g = Gamma exp(-j path): Gamma per cell in gamma[] (re, im interleaved), or
   exp(j phi) of the phases phi[] (ideal reflection) when gamma is NULL */
Complex cellSum(const CellTerms *terms, size_t count, PowerModel power, const double gamma[],
                const double phi[]);
/* received power (W) from the cell sum */
double receivedPower(Complex sum, PowerModel power, double pTx, double wavelength);
double dbm(double watts);

#endif /* BACKSCATTER_H */
