#ifndef BEAMFORMER_H
#define BEAMFORMER_H

/* Beamforming phases, eq. (ang_ref_opt) of the paper (docs/physics.md section 4). */

#include "geometry.h"

void beamformerPhases(const RisGeometry *geometry, const double distTx[], const double rRx[3],
                      double phi[]);

#endif /* BEAMFORMER_H */
