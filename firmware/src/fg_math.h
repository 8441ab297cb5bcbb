/* fg_math.h - scalar helpers shared by the firmware modules.
 *
 * They are static inline: every step calls them many times per vehicle, and across translation units the compiler
 * could not inline an ordinary function. Each gives exactly the double its library formulation gives (the
 * comments say why where a library call is skipped). */
#ifndef FG_MATH_H
#define FG_MATH_H

#include <math.h>

#define FG_PI 3.14159265358979323846

/* fmax(a, b), calling the library only where its answer is its own choice: a NaN argument, or two zeros (fmax may
 * return either sign). Elsewhere fmax returns the larger of two different numbers, or the one double two equal
 * non-zero numbers are, which the comparisons give without the call. Once a > b has failed, a >= b holds only
 * for a == b with neither a NaN, and then fabs(a) > 0.0 is a != 0.0: comparisons the compiler branches on at
 * once, where == and != also need a test for an unordered pair. */
static inline double fg_fmax(double a, double b)
{
    if (a > b) {
        return a;
    }
    if (a < b || (a >= b && fabs(a) > 0.0)) {
        return b;
    }
    return fmax(a, b);
}

/* fmin(a, b), likewise (fg_fmax). */
static inline double fg_fmin(double a, double b)
{
    if (a < b) {
        return a;
    }
    if (a > b || (a <= b && fabs(a) > 0.0)) {
        return b;
    }
    return fmin(a, b);
}

/* min(max(x, lo), hi). A NaN x gives lo (fmax returns its non-NaN argument). */
static inline double fg_clamp(double x, double lo, double hi)
{
    if (x > lo && x < hi) {
        return x; /* what fmax(x, lo), then fmin(x, hi), return for an x strictly inside */
    }
    return fg_fmin(fg_fmax(x, lo), hi);
}

/* Angle wrapped to [-pi, pi), rad. fmod(x, 2 pi) is x itself when |x| < 2 pi (C99 7.12.10.1: x - n 2 pi with the
 * sign of x and a magnitude below 2 pi, so n = 0), so the call is made only outside that range. */
static inline double fg_wrap_angle(double angle)
{
    const double shifted = angle + FG_PI;
    double wrapped = fabs(shifted) < 2.0 * FG_PI ? shifted : fmod(shifted, 2.0 * FG_PI);
    if (wrapped < 0.0) {
        wrapped += 2.0 * FG_PI;
    }
    return wrapped - FG_PI;
}

/* 1 if every one of the n values is finite and |value| <= bound, else 0. Every value is compared (a NaN fails
 * its comparison), without a branch per value: the controller checks each vehicle state so every tick. */
static inline int fg_all_within(const double *values, int n, double bound)
{
    int within = 1;
    int i;
    for (i = 0; i < n; ++i) {
        within &= fabs(values[i]) <= bound;
    }
    return within;
}

/* Euclidean norm of a 3-vector. */
static inline double fg_norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* Scale the n-vector v in place so that its norm is at most limit; 1 if it was scaled.
 *
 * The square root is skipped where sum < limit * limit * (1 - 2^-51). A double below that bound is below the exact
 * limit^2: the shrink exceeds the rounding of limit * limit, and where rounding swallows it (a subnormal square)
 * the bound is the rounded limit^2 itself, with no double between it and the exact one. The correctly rounded
 * root of such a sum is at most limit, so the comparison below would return early too. A NaN fails both
 * comparisons and goes on to the root. */
static inline int fg_limit_norm(double *v, int n, double limit)
{
    double sum = 0.0;
    double norm;
    int i;
    for (i = 0; i < n; ++i) {
        sum += v[i] * v[i];
    }
    if (limit > 0.0 && sum < limit * limit * (1.0 - 0x1p-51)) {
        return 0;
    }
    norm = sqrt(sum);
    if (norm <= limit) {
        return 0;
    }
    for (i = 0; i < n; ++i) {
        v[i] *= limit / norm;
    }
    return 1;
}

#endif /* FG_MATH_H */
