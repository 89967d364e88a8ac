/*
 * smfc_fix_host.h -- double <-> fixed-point conversion at the host boundary (SIL, drivers).
 * Never part of a target build (it uses double). Same rule as smfc_fmi/codegen/numeric.py
 * q_raw: raw = floor(x 2^f + 1/2), saturated to +-(2^31 - 1), NaN -> 0. Exact: x 2^f is a
 * power-of-two scaling, done in double.
 */
#ifndef SMFC_FIX_HOST_H
#define SMFC_FIX_HOST_H

#include <math.h>
#include <stdint.h>

#include "smfc_fix.h"

#ifdef __cplusplus
extern "C" {
#endif

static inline smfc_q smfc_from_double_q(double x, unsigned f)
{
    const double y = x * (double)((int64_t)1 << f);
    if (y != y) {
        return 0;
    }
    if (y >= (double)INT32_MAX) {
        return INT32_MAX;
    }
    if (y <= -(double)INT32_MAX) {
        return -INT32_MAX;
    }
    return (smfc_q)floor(y + 0.5);
}

static inline double smfc_to_double_q(smfc_q r, unsigned f)
{
    return (double)r / (double)((int64_t)1 << f);
}

#ifdef __cplusplus
}
#endif

#endif /* SMFC_FIX_HOST_H */
