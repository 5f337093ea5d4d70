#ifndef CELL_H
#define CELL_H

/* RIS cell model Gamma(V): SMV1705 varactor (series R_s - L_s - C(V), C_p in parallel) across
   the patch array and the grounded slab, at normal incidence. The twin of physics/cell.py
   (docs/physics.md section 2), with the cell parameters of constants.h. */

typedef struct {
    double re, im;
} Complex;

typedef struct {
    double omega;        /* rad/s */
    Complex yPatch;      /* 1 / Z_patch, S */
    Complex ySlab;       /* 1 / Z_slab, S */
} CellModel;

/* the voltage-independent part for a cell designed for the frequency (Hz): period lambda / 2 */
void cellModelInit(CellModel *cell, double frequency);
/* Gamma = (Z_cell - eta0) / (Z_cell + eta0) at the reverse voltage V (>= 0) */
Complex cellReflection(const CellModel *cell, double voltage);
/* 0.5 B((q + 1) / 2, 1 / 2) = int_0^{pi/2} cos^q x dx, the BS pattern's normalisation */
double cosinePowerIntegral(double q);

#endif /* CELL_H */
