/*
 * smfc_runtime.h -- numeric types, version, limits and scalar helpers of the smfc_fmi runtime.
 *
 * Names (one rule for every external name of c_runtime/): smfc_<what>_<arithmetic>, macros in
 * upper case, where the last part names the numbers a function or type works on:
 *   _f    smfc_real, the float type chosen by smfc_config.h (double or float);
 *   _q    smfc_q, a raw fixed-point value (int32_t; its fraction bits are known to the caller);
 *   _f32  float whatever the configuration (smfc_math.h: the float32 implementations that the
 *         _f wrappers use in float32 builds);
 *   none  numeric-neutral: the enumerations of smfc_enums.h, the step flags, the reducer return
 *         codes, SMFC_TR_WORK, the limits below and the two value types themselves.
 * Constants and literals named after a value type carry the type's name instead: SMFC_R(x) (a
 * smfc_real literal), SMFC_Q_MAX, SMFC_Q_MIN, SMFC_Q30_ONE (smfc_fix.h). File-local (static)
 * helpers of the .c files have short names without the smfc_ prefix.
 *
 * The arithmetic is chosen by the generated smfc_config.h, which defines exactly one of
 * SMFC_NUMERIC_FLOAT64 / SMFC_NUMERIC_FLOAT32 / SMFC_NUMERIC_FIXED as 1. Float64 uses the C
 * library (so it matches the float64 reference, which calls the same libm, bit for bit);
 * float32 uses smfc_math.h (bit-exact across targets); fixed point uses smfc_fix.h, and then
 * smfc_real is not defined (fixed-point code uses smfc_q only). Both arithmetics have the same
 * API shape: smfc_mf_eval_f / smfc_mf_eval_q, smfc_t1_eval_f / _q, smfc_it2_eval_f / _q,
 * smfc_tr_reduce_f / _q, ...
 *
 * Every float helper mirrors the float64 reference model (smfc_fmi/reference/model.py)
 * comparison for comparison, and every math call goes through the smfc_<fn>_f wrappers below
 * so a target can substitute its own implementations. No globals, no allocation.
 *
 * Floating-point contraction: every runtime and generated .c file starts with
 * "#pragma STDC FP_CONTRACT OFF" (for the compilers that honour it, such as clang), and the
 * documented build line is  cc -std=c99 -ffp-contract=off *.c -lm  (gcc ignores the pragma;
 * without the flag gcc -std=gnu99 and clang -march=native would fuse a*b+c into an FMA on
 * hosts that have one, and float32 results would no longer equal the target's bits).
 *
 * Generated code checks SMFC_RUNTIME_VERSION with #error: a runtime whose API changed bumps it.
 */
#ifndef SMFC_RUNTIME_H
#define SMFC_RUNTIME_H

/* the version of this runtime's API (smfc_fmi/codegen/runtime_version.py RUNTIME_VERSION) */
#define SMFC_RUNTIME_VERSION 2

#include "smfc_config.h"
#include "smfc_enums.h"

/* SMFC_MAX_INPUTS, SMFC_MAX_MFS_PER_INPUT: smfc_enums.h (the code generator checks them) */
#if SMFC_MAX_MFS_PER_INPUT > 127
#error "SMFC_MAX_MFS_PER_INPUT must be <= 127 (antecedent indices are signed char)"
#endif

/* EKM start switch points (3.36-3.42) of n rules, for both arithmetics: round(n / 2.4) on the
 * ascending c_lo end (y_l), round(n / 1.7) on the ascending c_hi end (y_r) */
#define SMFC_EKM_K0_LEFT(n) ((5u * (n) + 6u) / 12u)
#define SMFC_EKM_K0_RIGHT(n) ((n) - (20u * (n) + 17u) / 34u)

#if (defined(SMFC_NUMERIC_FLOAT64) + defined(SMFC_NUMERIC_FLOAT32) + defined(SMFC_NUMERIC_FIXED)) > 1
#error "smfc_config.h defines more than one of SMFC_NUMERIC_FLOAT64, _FLOAT32, _FIXED"
#elif defined(SMFC_NUMERIC_FLOAT64)
#if SMFC_NUMERIC_FLOAT64 != 1
#error "SMFC_NUMERIC_FLOAT64 must be defined as 1"
#endif
#include <math.h>
#include <stdint.h>
#elif defined(SMFC_NUMERIC_FLOAT32)
#if SMFC_NUMERIC_FLOAT32 != 1
#error "SMFC_NUMERIC_FLOAT32 must be defined as 1"
#endif
#include <math.h>
#include "smfc_math.h"
#elif defined(SMFC_NUMERIC_FIXED)
#if SMFC_NUMERIC_FIXED != 1
#error "SMFC_NUMERIC_FIXED must be defined as 1"
#endif
/* fixed point: smfc_q (smfc_fix.h) is the value type; its fraction bits are per signal */
#include "smfc_fix.h"
#else
#error "smfc_config.h must define SMFC_NUMERIC_FLOAT64, SMFC_NUMERIC_FLOAT32 or SMFC_NUMERIC_FIXED"
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* the body of a runtime function and of its variant taking a table decided at generation: inlined
 * into both, so that the plain function (the table NULL) folds the variant's code away and costs
 * what it did alone (GNU C; elsewhere an ordinary static function) */
#if defined(__GNUC__)
#define SMFC_BODY static inline __attribute__((always_inline))
#else
#define SMFC_BODY static
#endif

#if defined(SMFC_NUMERIC_FLOAT64)
/** The float type of the float runtime (_f functions). */
typedef double smfc_real;
/** A real literal of the configured float type: SMFC_R(1.0) is 1.0 or 1.0f. */
#define SMFC_R(x) x
#elif defined(SMFC_NUMERIC_FLOAT32)
typedef float smfc_real;
#define SMFC_R(x) x##f
#endif

#if !defined(SMFC_NUMERIC_FIXED)
/* sign(x): 1, -1, or 0 at x = 0 (book 2.17); NaN gives 0 like the reference */
static inline smfc_real smfc_sign_f(smfc_real x)
{
    return x > SMFC_R(0.0) ? SMFC_R(1.0) : (x < SMFC_R(0.0) ? SMFC_R(-1.0) : SMFC_R(0.0));
}

/* sat(x) = clip(x, -1, 1) (book 2.37) */
static inline smfc_real smfc_sat_f(smfc_real x)
{
    return x > SMFC_R(1.0) ? SMFC_R(1.0) : (x < SMFC_R(-1.0) ? SMFC_R(-1.0) : x);
}

static inline smfc_real smfc_clip_f(smfc_real x, smfc_real lo, smfc_real hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* a state's next value committed: clip(next, lo, hi); a NaN next value (a law fed by an
 * overflow, inf - inf ...) keeps the old value and sets SMFC_FLAG_NONFINITE in *flags */
static inline smfc_real smfc_commit_f(smfc_real next, smfc_real old, smfc_real lo, smfc_real hi,
                                      unsigned *flags)
{
    if (next != next) {
        *flags |= SMFC_FLAG_NONFINITE;
        return old;
    }
    return smfc_clip_f(next, lo, hi);
}

static inline smfc_real smfc_min_f(smfc_real a, smfc_real b) { return a < b ? a : b; }

static inline smfc_real smfc_max_f(smfc_real a, smfc_real b) { return a > b ? a : b; }

/* math wrappers: the single place that maps to the C library (or a target's own code).
 * float32: the generated code's own functions (smfc_math.h), never libm: newlib and glibc
 * differ in the last bit, and a float32 build must give the same bits on host and target */
#if defined(SMFC_NUMERIC_FLOAT64)
#define SMFC_MATH_FN(f) f
static inline smfc_real smfc_abs_f(smfc_real x) { return fabs(x); }
/* 1 if x is neither NaN nor infinite (type-generic C99 isfinite) */
static inline int smfc_isfinite_f(smfc_real x) { return isfinite(x) ? 1 : 0; }
#else
#define SMFC_MATH_FN(f) smfc_##f##_f32
static inline smfc_real smfc_abs_f(smfc_real x)
{
    return smfc_from_bits_f32(smfc_bits_f32(x) & 0x7FFFFFFFu);
}
/* 1 if x is neither NaN nor infinite (bit test: no libm helper on the target) */
static inline int smfc_isfinite_f(smfc_real x) { return smfc_isfinite_f32(x); }
#endif
static inline smfc_real smfc_sin_f(smfc_real x) { return SMFC_MATH_FN(sin)(x); }
static inline smfc_real smfc_cos_f(smfc_real x) { return SMFC_MATH_FN(cos)(x); }
static inline smfc_real smfc_exp_f(smfc_real x) { return SMFC_MATH_FN(exp)(x); }
static inline smfc_real smfc_tanh_f(smfc_real x) { return SMFC_MATH_FN(tanh)(x); }
static inline smfc_real smfc_sqrt_f(smfc_real x) { return SMFC_MATH_FN(sqrt)(x); }
static inline smfc_real smfc_pow_f(smfc_real x, smfc_real y) { return SMFC_MATH_FN(pow)(x, y); }
static inline smfc_real smfc_log_f(smfc_real x) { return SMFC_MATH_FN(log)(x); }
static inline smfc_real smfc_atan2_f(smfc_real y, smfc_real x) { return SMFC_MATH_FN(atan2)(y, x); }
static inline smfc_real smfc_floor_f(smfc_real x) { return SMFC_MATH_FN(floor)(x); }
#undef SMFC_MATH_FN

/* The bits of smfc_real as an unsigned integer key that orders as the values do: key(a) <
 * key(b) exactly when a < b for non-NaN a, b, key(-0.0) = key(0.0) = SMFC_KEY_ZERO; *nonfinite
 * |= 1 when x is NaN or infinite. Integer compares: on a target without an FPU a float compare
 * is a library call (the type reducers' input checks, c_runtime/smfc_tr.c). */
#if defined(SMFC_NUMERIC_FLOAT64)
typedef uint64_t smfc_key_f;
#define SMFC_KEY_ZERO ((smfc_key_f)1 << 63)
#define SMFC_KEY_EXP ((smfc_key_f)0x7FF << 52)
typedef union {
    double f;
    uint64_t u;
} smfc_pun_f;
static inline smfc_key_f smfc_real_bits_f(smfc_real x)
{
    smfc_pun_f b;
    b.f = x;
    return b.u;
}
#else
typedef uint32_t smfc_key_f;
#define SMFC_KEY_ZERO ((smfc_key_f)0x80000000u)
#define SMFC_KEY_EXP ((smfc_key_f)0x7F800000u)
static inline smfc_key_f smfc_real_bits_f(smfc_real x) { return smfc_bits_f32(x); }
#endif
SMFC_BODY smfc_key_f smfc_order_key_f(smfc_real x, int *nonfinite)
{
    const smfc_key_f u = smfc_real_bits_f(x);
    const smfc_key_f m = u & ~SMFC_KEY_ZERO;
    *nonfinite |= (m & SMFC_KEY_EXP) == SMFC_KEY_EXP;
    return (u & SMFC_KEY_ZERO) != 0u ? SMFC_KEY_ZERO - m : SMFC_KEY_ZERO + m;
}

/* a quiet NaN of smfc_real */
#if defined(SMFC_NUMERIC_FLOAT64)
static inline smfc_real smfc_nan_f(void) { return (smfc_real)NAN; }
#else
static inline smfc_real smfc_nan_f(void) { return smfc_from_bits_f32(0x7FC00000u); }
#endif

/* The expression operators of smfc_fmi/catalog.py OPS beyond the C operators, operation for
 * operation as the float64 reference model evaluates them. */

/* x^a for x >= 0 (C's pow), NaN for x < 0 (the caller raises the domain flag) */
static inline smfc_real smfc_powr_f(smfc_real x, smfc_real a)
{
    return x >= SMFC_R(0.0) ? smfc_pow_f(x, a) : smfc_nan_f();
}

/* x^n, 0 <= n <= 16, by n - 1 products from the left: ((x x) x) ... */
static inline smfc_real smfc_powi_f(smfc_real x, int n)
{
    smfc_real r = n == 0 ? SMFC_R(1.0) : x;
    int i;
    for (i = 1; i < n; ++i) {
        r = r * x;
    }
    return r;
}

/* |x|^a sign(x), 0 at x = 0: the odd power of terminal surfaces (2.95, 6.120) */
static inline smfc_real smfc_spow_f(smfc_real x, smfc_real a)
{
    smfc_real r;
    if (x == SMFC_R(0.0)) {
        return SMFC_R(0.0);
    }
    r = smfc_powr_f(smfc_abs_f(x), a);
    return x < SMFC_R(0.0) ? -r : r;
}

/* the nearest integer, ties away from zero: floor(|x|) + (|x| - floor(|x|) >= 1/2) */
static inline smfc_real smfc_round_f(smfc_real x)
{
    const smfc_real a = smfc_abs_f(x);
    const smfc_real f = smfc_floor_f(a);
    const smfc_real r = a - f >= SMFC_R(0.5) ? f + SMFC_R(1.0) : f;
    return x < SMFC_R(0.0) ? -r : r;
}

/* step round(x / step): a quantiser of resolution step (7.1-7.2) */
static inline smfc_real smfc_quantise_f(smfc_real x, smfc_real step)
{
    return step * smfc_round_f(x / step);
}

/* comparisons: 1 or 0 */
static inline smfc_real smfc_lt_f(smfc_real a, smfc_real b) { return a < b ? SMFC_R(1.0) : SMFC_R(0.0); }
static inline smfc_real smfc_le_f(smfc_real a, smfc_real b) { return a <= b ? SMFC_R(1.0) : SMFC_R(0.0); }
static inline smfc_real smfc_gt_f(smfc_real a, smfc_real b) { return a > b ? SMFC_R(1.0) : SMFC_R(0.0); }
static inline smfc_real smfc_ge_f(smfc_real a, smfc_real b) { return a >= b ? SMFC_R(1.0) : SMFC_R(0.0); }
static inline smfc_real smfc_eq_f(smfc_real a, smfc_real b) { return a == b ? SMFC_R(1.0) : SMFC_R(0.0); }
static inline smfc_real smfc_ne_f(smfc_real a, smfc_real b) { return a != b ? SMFC_R(1.0) : SMFC_R(0.0); }

/* where(c, a, b) = a if c != 0 else b (NaN counts as != 0, as in the reference) */
static inline smfc_real smfc_where_f(smfc_real c, smfc_real a, smfc_real b)
{
    return c != SMFC_R(0.0) ? a : b;
}

/* the domain checks of the catalogue (DOMAINS): SMFC_FLAG_DOMAIN outside (NaN included), else 0 */
static inline unsigned smfc_dom_pos_f(smfc_real x) { return x > SMFC_R(0.0) ? 0u : SMFC_FLAG_DOMAIN; }
static inline unsigned smfc_dom_nonneg_f(smfc_real x) { return x >= SMFC_R(0.0) ? 0u : SMFC_FLAG_DOMAIN; }
#endif /* !SMFC_NUMERIC_FIXED */

#ifdef __cplusplus
}
#endif

#endif /* SMFC_RUNTIME_H */
