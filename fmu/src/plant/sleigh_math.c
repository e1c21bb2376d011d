/* Portable sin and cos; see sleigh_math.h. */
#include "sleigh_math.h"

#include <math.h>

#include "sleigh_glibc.h"

/* pi/2 = PIO2_A + PIO2_B + PIO2_C, the first two of 30 significant bits, so
 * that n * PIO2_A and n * PIO2_B are exact for |n| < 2^23. */
static const double PIO2_A = 1.5707963276654482;
static const double PIO2_B = -8.705515692000731e-10;
static const double PIO2_C = -3.50343439808993e-19;
static const double TWO_OVER_PI = 0.6366197723675814;
static const double REDUCTION_LIMIT = 4194304.0; /* 2^22 */

/* Taylor coefficients (-1)^k / (2k+1)! and (-1)^k / (2k)!, k = 1..9. */
static const double SIN_TAYLOR[9] = {
    -0.16666666666666666,    0.008333333333333333,  -0.0001984126984126984,
    2.7557319223985893e-06,  -2.505210838544172e-08, 1.6059043836821613e-10,
    -7.647163731819816e-13,  2.8114572543455206e-15, -8.22063524662433e-18};
static const double COS_TAYLOR[9] = {
    -0.5,                    0.041666666666666664,   -0.001388888888888889,
    2.48015873015873e-05,    -2.755731922398589e-07, 2.08767569878681e-09,
    -1.1470745597729725e-11, 4.779477332387385e-14,  -1.5619206968586225e-16};

/* sin and cos of |r| <= pi/4 (a little more after rounding n). */
static void kernel(double r, double *s, double *c)
{
    const double z = r * r;
    double ps = SIN_TAYLOR[8], pc = COS_TAYLOR[8];
    int k;
    for (k = 7; k >= 0; --k) {
        ps = SIN_TAYLOR[k] + z * ps;
        pc = COS_TAYLOR[k] + z * pc;
    }
    *s = r + r * z * ps;
    *c = 1.0 + z * pc;
}

void sleigh_sincos(double x, double *s, double *c)
{
    double n, r, ks, kc;
    long quadrant;
    if (!isfinite(x)) {
        *s = *c = x - x; /* NaN */
        return;
    }
    if (!(fabs(x) < REDUCTION_LIMIT)) {
        *s = sin(x);
        *c = cos(x);
        return;
    }
    n = floor(x * TWO_OVER_PI + 0.5);
    r = ((x - n * PIO2_A) - n * PIO2_B) - n * PIO2_C;
    kernel(r, &ks, &kc);
    quadrant = (long)n & 3;
    switch (quadrant) {
    case 0: *s = ks; *c = kc; break;
    case 1: *s = kc; *c = -ks; break;
    case 2: *s = -ks; *c = -kc; break;
    default: *s = -kc; *c = ks; break;
    }
}

double sleigh_sin(double x)
{
    double s, c;
    sleigh_sincos(x, &s, &c);
    return s;
}

double sleigh_cos(double x)
{
    double s, c;
    sleigh_sincos(x, &s, &c);
    return c;
}

/* ln 2 = LN2_HI + LN2_LO, LN2_HI of 30 significant bits (k LN2_HI exact). */
static const double LN2_HI = 0.6931471806019545;
static const double LN2_LO = -4.2009150726810846e-11;
static const double INV_LN2 = 1.4426950408889634;
static const double SQRT_HALF = 0.70710678118654752;
static const double EXP_LIMIT = 700.0;

/* log(x), x > 0 finite: x = m 2^k, m in [sqrt(1/2), sqrt(2)),
 * log m = 2 atanh(s), s = (m - 1) / (m + 1), |s| < 0.172. */
static double portable_log(double x)
{
    int k;
    double m = frexp(x, &k), s, z, sum;
    int j;
    if (m < SQRT_HALF) {
        m *= 2.0;
        --k;
    }
    s = (m - 1.0) / (m + 1.0);
    z = s * s;
    sum = 1.0 / 23.0;
    for (j = 21; j >= 3; j -= 2) sum = 1.0 / (double)j + z * sum;
    return k * LN2_HI + (2.0 * s + 2.0 * s * z * sum + k * LN2_LO);
}

/* exp(z), |z| < EXP_LIMIT: z = k ln 2 + r, |r| <= ln 2 / 2, Taylor to r^17. */
static double portable_exp(double z)
{
    const double k = floor(z * INV_LN2 + 0.5);
    const double r = (z - k * LN2_HI) - k * LN2_LO;
    double sum = 1.0;
    int j;
    for (j = 17; j >= 1; --j) sum = 1.0 + r * sum / (double)j;
    return ldexp(sum, (int)k);
}

double sleigh_pow(double x, double y)
{
    double z;
    if (!(x > 0.0) || !isfinite(x) || !isfinite(y)) return pow(x, y);
    z = y * portable_log(x);
    if (!(fabs(z) < EXP_LIMIT)) return pow(x, y);
    return portable_exp(z);
}
