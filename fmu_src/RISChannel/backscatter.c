#include <math.h>

#include "backscatter.h"
#include "constants.h"

static double dot(const double a[3], const double b[3]) {
    return (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
}

static double sinFromCos(double c) {
    double s2 = 1.0 - c * c;
    return sqrt(s2 > 0.0 ? s2 : 0.0);
}

/* numpy's sinc(y) = sin(pi y) / (pi y), 1 at 0 */
static double sinc(double y) {
    return y == 0.0 ? 1.0 : sin(PI * y) / (PI * y);
}

bool transmitTermsInit(const RisGeometry *geometry, const double rTx[3], const double normal[3],
                       double q, double distTx[], double gainTx[], double sinTx[]) {
    const size_t count = geometry->M * geometry->N;
    const double norm = cosinePowerIntegral(q), txLength = sqrt(dot(rTx, rTx));
    bool finite = isfinite(norm) && norm > 0.0;

    cellDistances(geometry, rTx, distTx);
    for (size_t i = 0; i < count; i++) {
        const double *c = geometry->cells + 3 * i;
        double rt[3] = {rTx[0] - c[0], rTx[1] - c[1], rTx[2] - c[2]};
        double cosTx = dot(rt, rTx) / (distTx[i] * txLength);
        double clipped = cosTx < 0.0 ? 0.0 : cosTx > 1.0 ? 1.0 : cosTx;
        double cosT = fabs(dot(rt, normal)) / distTx[i];
        gainTx[i] = pow(clipped, q) / norm * cosT * cosT;
        sinTx[i] = sinFromCos(cosT);
        finite = finite && isfinite(cosTx) && isfinite(gainTx[i]) && isfinite(sinTx[i]);
    }
    return finite;
}

double cellTermsAt(const TransmitTerms *tx, const double normal[3], const double p[3],
                   PowerModel power, const CellTerms *terms, size_t *nearest) {
    const RisGeometry *g = tx->geometry;
    const size_t count = g->M * g->N;
    const double sigmaScale = 4.0 * PI * pow(g->period, 4) / (g->wavelength * g->wavelength);
    const double halfK0D = g->k0 * g->period / 2.0;
    double smallest = INFINITY;

    *nearest = 0;
    for (size_t i = 0; i < count; i++) {
        const double *c = g->cells + 3 * i;
        double rr[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
        double dr = sqrt(dot(rr, rr));
        double cosRx = rr[2] / dr, sin2Rx = 1.0 - cosRx * cosRx;
        double cosHalf = cos(PI / 2.0 * cosRx);
        /* the dipole's axis is a null: G_r = 0 where sin theta_rx = 0 */
        double gainRx = sin2Rx > 0.0 ? G_R_DIPOLE * (cosHalf * cosHalf) / sin2Rx : 0.0;
        double sinR = sinFromCos(fabs(dot(rr, normal)) / dr);
        double s = sinc(halfK0D * (sinR - tx->sinTx[i]) / PI);
        double gain = tx->gainTx[i] * gainRx * (sigmaScale * (s * s));
        double pathLength = tx->distTx[i] * dr;
        double path = g->k0 * (tx->distTx[i] + dr);
        terms->term[i] = power == PowerCoherent ? sqrt(gain) / pathLength
                                                : gain / (pathLength * pathLength);
        terms->path[i] = path;
        terms->phasorRe[i] = cos(path);
        terms->phasorIm[i] = -sin(path);
        if (!(dr >= smallest)) {      /* also catches a NaN distance */
            smallest = dr;
            *nearest = i;
        }
    }
    return smallest;
}

Complex cellSum(const CellTerms *terms, size_t count, PowerModel power, const double gamma[],
                const double phi[]) {
    Complex sum = {0.0, 0.0};
    for (size_t i = 0; i < count; i++) {
        double re, im;
        if (gamma) {
            double gr = gamma[2 * i], gi = gamma[2 * i + 1];
            re = gr * terms->phasorRe[i] - gi * terms->phasorIm[i];
            im = gr * terms->phasorIm[i] + gi * terms->phasorRe[i];
        } else {
            double angle = phi[i] - terms->path[i];
            re = cos(angle);
            im = sin(angle);
        }
        if (power == PowerPaper) {    /* g^2: a cell's phase error counts twice */
            double sq = re * re - im * im;
            im = 2.0 * re * im;
            re = sq;
        }
        sum.re += terms->term[i] * re;
        sum.im += terms->term[i] * im;
    }
    return sum;
}

double receivedPower(Complex sum, PowerModel power, double pTx, double wavelength) {
    const double lambda2 = wavelength * wavelength, fourPi = 4.0 * PI;
    double magnitude = hypot(sum.re, sum.im);
    if (power == PowerCoherent) {
        return pTx * lambda2 / (fourPi * fourPi * fourPi) * (magnitude * magnitude);
    }
    return pTx * lambda2 / (fourPi * fourPi) * magnitude;
}

double dbm(double watts) {
    return 10.0 * log10(watts) + 30.0;
}
