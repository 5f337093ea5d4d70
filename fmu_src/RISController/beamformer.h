#ifndef BEAMFORMER_H
#define BEAMFORMER_H

/* Beamforming phases, eq. (ang_ref_opt) of the paper (docs/physics.md section 4). */

#include "geometry.h"
#include "lut.h"

void beamformerPhases(const RisGeometry *geometry, const double distTx[], const double rRx[3],
                      double phi[]);
/* the controller's V: the LUT voltages of those phases, geometry->cells stored as planes;
   returns the number of cells whose remainder took the C library's fmod (x >= MOD_LIMIT) */
size_t beamformerVoltages(const RisGeometry *geometry, const double distTx[],
                          const double rRx[3], const PhaseLut *lut, double V[]);

#endif /* BEAMFORMER_H */
