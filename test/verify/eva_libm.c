/*
 * eva_libm.c - for Frama-C EVA only (make prove, test/verify/prove.sh): the
 * three libm functions the firmware calls that Frama-C 25's libc declares
 * without a specification (fmaxf, fminf, lroundf).  Without one EVA assumes
 * any float (NaN and infinities included) or any long, which floods every
 * later computation with alarms; here they are written as C11 Annex F
 * defines them (F.10.9.2, F.10.9.3: a NaN argument yields the other one;
 * F.10.6.7: half-way cases away from zero), so that EVA computes with their
 * real results.  The firmware links the toolchain's libm, never this file.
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
