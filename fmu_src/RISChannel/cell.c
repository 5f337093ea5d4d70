#include <math.h>

#include "cell.h"
#include "constants.h"

static Complex complexOf(double re, double im) {
    Complex z = {re, im};
    return z;
}

static Complex add(Complex a, Complex b) {
    return complexOf(a.re + b.re, a.im + b.im);
}

static Complex mul(Complex a, Complex b) {
    return complexOf(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re);
}

static Complex divide(Complex a, Complex b) {
    double d = b.re * b.re + b.im * b.im;
    return complexOf((a.re * b.re + a.im * b.im) / d, (a.im * b.re - a.re * b.im) / d);
}

static Complex inverse(Complex z) {
    return divide(complexOf(1.0, 0.0), z);
}

/* the principal square root (Re >= 0) */
static Complex squareRoot(Complex z) {
    double r = hypot(z.re, z.im);
    return complexOf(sqrt((r + z.re) / 2.0), copysign(sqrt((r - z.re) / 2.0), z.im));
}

/* tan(a + jb) = (sin 2a + j sinh 2b) / (cos 2a + cosh 2b) */
static Complex tangent(Complex z) {
    double d = cos(2.0 * z.re) + cosh(2.0 * z.im);
    return complexOf(sin(2.0 * z.re) / d, sinh(2.0 * z.im) / d);
}

void cellModelInit(CellModel *cell, double frequency) {
    const Complex epsR = {EPS_R_RE, EPS_R_IM};
    const double w = TWO_PI * frequency, period = C0 / frequency / 2.0, k0 = w / C0;
    /* patch array with the ground-proximity correction C_corr < 0 */
    Complex epsEff = complexOf((epsR.re + 1.0) / 2.0, epsR.im / 2.0);
    double patchScale = 2.0 * period * EPS0 / PI * log(1.0 / sin(PI * GAP / (2.0 * period)));
    double cCorr = (2.0 * EPS0 * period / PI) * log(1.0 - exp(-4.0 * PI * SUBSTRATE / period));
    Complex cPatch = complexOf(patchScale * epsEff.re - cCorr, patchScale * epsEff.im);
    /* grounded slab: Z = j (eta0 / n) tan(k0 n d), n = sqrt(eps_r) */
    Complex n = squareRoot(epsR);
    Complex zSlab = mul(divide(complexOf(0.0, ETA0), n),
                        tangent(complexOf(k0 * n.re * SUBSTRATE, k0 * n.im * SUBSTRATE)));

    cell->omega = w;
    cell->yPatch = mul(complexOf(0.0, w), cPatch);      /* 1 / Z_patch = j w C */
    cell->ySlab = inverse(zSlab);
}

Complex cellReflection(const CellModel *cell, double voltage) {
    const double w = cell->omega;
    double capacitance = CJ0 * pow(1.0 + voltage / VJ, -GRADING);
    /* series branch R_s + j w L_s + 1 / (j w C), then C_p in parallel */
    Complex branch = complexOf(R_S, w * L_S - 1.0 / (w * capacitance));
    Complex yVaractor = add(inverse(branch), complexOf(0.0, w * C_P));
    Complex zCell = inverse(add(add(yVaractor, cell->yPatch), cell->ySlab));
    return divide(complexOf(zCell.re - ETA0, zCell.im), complexOf(zCell.re + ETA0, zCell.im));
}

/* ln Gamma(a) - ln Gamma(a + 1/2) from Stirling's series, for a >= 20: the large parts cancel
   analytically (log1p), so the error stays at a few ulp where lgamma's difference would lose
   digits as a grows. */
static double logGammaRatio(double a) {
    static const double c[] = {1.0 / 12.0, -1.0 / 360.0, 1.0 / 1260.0, -1.0 / 1680.0,
                               1.0 / 1188.0, -691.0 / 360360.0, 1.0 / 156.0};
    double b = a + 0.5, series = 0.0;
    for (int k = 6; k >= 0; k--) {
        int power = 2 * k + 1;
        series += c[k] * (pow(a, -power) - pow(b, -power));
    }
    return (0.5 - a * log1p(0.5 / a)) - 0.5 * log(a) + series;
}

double cosinePowerIntegral(double q) {
    double a = (q + 1.0) / 2.0;
    double ratio = a < 20.0 ? tgamma(a) / tgamma(a + 0.5) : exp(logGammaRatio(a));
    return 0.5 * sqrt(PI) * ratio;
}
