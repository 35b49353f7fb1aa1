/*
 * eva_libm.c - for Frama-C EVA only (make prove, test/verify/prove.sh): the
 * three libm functions the firmware calls that Frama-C 25's libc declares
 * without a specification (fmaxf, fminf, lroundf), and frexpf, whose
 * specification leaves the exponent unbounded.  Without them EVA assumes any
 * float (NaN and infinities included) or any integer, which floods every
 * later computation with alarms; here they are written as C11 Annex F
 * defines them (F.10.9.2, F.10.9.3: a NaN argument yields the other one;
 * F.10.6.7: half-way cases away from zero; F.10.3.4 and 7.12.6.4: x =
 * m 2^e with m in [0.5, 1), 0 for 0), so that EVA computes with their real
 * results.  The firmware links the toolchain's libm, never this file.
 */
#include <math.h>

float fmaxf(float x, float y)
{
    if (isnan(x)) {
        return y;
    }
    if (isnan(y)) {
        return x;
    }
    return (x >= y) ? x : y;
}

float fminf(float x, float y)
{
    if (isnan(x)) {
        return y;
    }
    if (isnan(y)) {
        return x;
    }
    return (x <= y) ? x : y;
}

/* The rounded value out of long's range is a domain error (C11 7.12.9.7):
 * EVA's float-to-integer conversion alarm reports it if it can happen. */
long lroundf(float x)
{
    return (long)roundf(x);
}

/* Halving and doubling are exact in binary32 (subnormals included): the loops
 * find e with |x| = m 2^e, m in [0.5, 1), in at most 128 and 149 steps. */
float frexpf(float x, int *exp)
{
    if ((x == 0.0f) || !isfinite(x)) {
        *exp = 0;
        return x;
    }
    float m = fabsf(x);
    int e = 0;
    /*@ loop unroll 160; */
    while (m >= 1.0f) {
        m *= 0.5f;
        e++;
    }
    /*@ loop unroll 160; */
    while (m < 0.5f) {
        m *= 2.0f;
        e--;
    }
    *exp = e;
    return (x < 0.0f) ? -m : m;
}
