#ifndef ADAPTIVE_H
#define ADAPTIVE_H

/* A bank of independent CV and CA filters weighted by how well each predicted the recent fixes
   (controller/adaptive.py): w_i ~ prior_i exp(s_i), s_i <- forget s_i + log L_i per fix, the
   estimate sum_i w_i x_i. kf-cv and kf-ca are banks of one filter (weight 1). */

#include <stdbool.h>
#include <stddef.h>

#include "constants.h"
#include "kalman_filter.h"

typedef struct {
    size_t n;
    MotionFilter filter[BANK_SIZE];
    double logPrior[BANK_SIZE];
    double score[BANK_SIZE];
    double w[BANK_SIZE];
    double forget;
} FilterBank;

/* the filters' models and densities are set; prior NULL: equal weights */
void bankInit(FilterBank *bank, const double *prior, double forget);
void bankPriorWeights(size_t n, double anchor, double anchorCv, double prior[]);
void bankStart(FilterBank *bank, const double y[3], double r, double vVar, double aVar);
void bankStep(FilterBank *bank, double h, const double y[3], double r);
void bankState(const FilterBank *bank, double x[9]);
void bankPositionVariance(const FilterBank *bank, double dt, const double mean[3],
                          double variance[3]);
bool bankIsFinite(const FilterBank *bank);

#endif /* ADAPTIVE_H */
