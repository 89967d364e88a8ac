/*
 * smfc_fuzzy_q.h -- fixed-point type-1 membership functions and weighted-average fuzzy systems
 * (numeric "q16.16"; the float engine is smfc_fuzzy.h, same API shape). Same formulas, same
 * rule order and the same no_fire policy as smfc_fmi/reference/fuzzy.py, in integers:
 *
 *  - an input arrives in its system input's format (fx fraction bits, chosen by
 *    smfc_fmi/codegen/numeric.py to cover the variable's range and every MF breakpoint);
 *  - grades and firings are Q2.30 (1.0 = 2^30), products rounded to nearest;
 *  - sum(f c) and sum(f) are exact 64-bit sums (the generator picks the consequent format so
 *    that n_rules * 2^30 * max|c| < 2^63), y = sum(f c) / sum(f) rounded to nearest;
 *  - sum(f) == 0 (every firing rounded to 0, e.g. far out in the Gaussian tails, which happens
 *    long before it does in float64: exp(-w) < 2^-31) gives no_fire and SMFC_FLAG_NO_FIRE.
 *
 * Coefficients (p[], sh[]) are computed by the generator from the plan's MF coefficients
 * (kinds: smfc_enums.h; the interval type-2 kinds: smfc_fzx_q.h):
 *   TRAP      p = a, d, ka, kd: clip01(min((x-a) ka >> sh0, (d-x) kd >> sh1))
 *   LSHOULDER p = b, k:         clip01((b-x) k >> sh0)
 *   RSHOULDER p = a, k:         clip01((x-a) k >> sh0)
 *   GAUSS     p = m, s:         z = |x-m| s >> sh0 (Q3.29, s = sqrt(k log2 e)),
 *                               grade = 2^-(z^2) (= exp(-(x-m)^2 k)), 0 when z^2 >= 31
 *   SIGMOID   p = m, a:         t = (x-m) a >> sh0 (Q32.32, a = a log2 e), 1 / (1 + 2^-t)
 *   BELL      p = c, C_hi, C_lo, 2b (sh0 = fraction bits of 2b), C = C_hi 2^32 + (uint32)C_lo
 *             = (log2(1/a) - fx) 2^32: l = log2|x-c|_raw + C (= log2 |(x-c)/a|, Q32.32,
 *             smfc_log2u_q), t = 2b l, grade = 1 / (1 + 2^t) by smfc_logistic2_q (no
 *             division); x = c gives 1 (pow(0, 2b) = 0)
 * Differences x - a are exact in 64 bits; for the linear ramps they are clamped to
 * +-(2^31 - 1) before the multiply (the grade is already clipped there: the input format
 * covers every breakpoint twice over); the Gaussian and sigmoid coefficients keep |p[1]| <
 * 2^30 so the unclamped product stays below 2^62.
 * Error of a grade (tests/test_fixed_point.py): <= 2 LSB of Q2.30 plus |slope| 2^(29 - fx)
 * LSB, the breakpoints being rounded to the input's grid like the input itself; the Bell:
 * <= 2 + 2b/8 LSB plus the slope term (log2 to 1.06 LSB of Q32.32, times 2b, through the
 * logistic's slope <= ln2/4).
 *
 * First-order TSK row i (smfc_tsk_q): y_i = c0_i + sum_j a_ij x_j with c0 in the output format
 * (f_y) and a_ij raw with fraction bits chosen per input j so that (a_ij x_j) >> sh[j] lands
 * in f_y + SMFC_TSK_GUARD_Q fraction bits; y_i is rounded once to f_y and saturated.
 */
#ifndef SMFC_FUZZY_Q_H
#define SMFC_FUZZY_Q_H

#include <stddef.h>
#include <stdint.h>

#include "smfc_fix.h"
#include "smfc_runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

/* guard bits of the first-order TSK rule outputs (see above) */
#define SMFC_TSK_GUARD_Q 8u

/* One membership function of any kind (type-1 or interval type-2): coefficients p[] and
 * shifts sh[] as listed above and in smfc_fzx_q.h. Table initialiser:
 * { kind, { p0, p1, p2, p3 }, { sh0, sh1 } } */
typedef struct {
    smfc_mf_kind kind;
    smfc_q p[4];
    uint8_t sh[2];
} smfc_mf_q;

/* the membership functions of one input variable: { mfs, n_mfs } */
typedef struct {
    const smfc_mf_q *mfs;
    unsigned n_mfs;
} smfc_t1_input_q;

/* Table initialiser: { n_inputs, inputs, n_rules, antecedents, consequents, tnorm, no_fire } */
typedef struct {
    unsigned n_inputs;
    const smfc_t1_input_q *inputs;
    unsigned n_rules;
    const signed char *antecedents; /* n_rules x n_inputs, MF index, -1 = any */
    const smfc_q *consequents;      /* output format (NULL with first-order rows) */
    smfc_tnorm tnorm;
    smfc_q no_fire;                 /* in the output format */
} smfc_t1_system_q;

/* first-order TSK consequents of a type-1 system: { rows, sh, lim } */
typedef struct {
    const smfc_q *rows;  /* n_rules x (n_inputs + 1): c0 (f_y), a_1 .. a_p */
    const uint8_t *sh;   /* n_inputs shifts of a_j x_j to f_y + SMFC_TSK_GUARD_Q */
    smfc_q lim;          /* |y_i| <= lim (the generator's bound: keeps sum(f y_i) exact) */
} smfc_tsk_q;

/* 2^-(z^2) = exp(-(x-m)^2 k) in Q2.30 with z = |x - m| s >> sh (Q3.29), s = sqrt(k log2 e) */
smfc_q smfc_gauss_q(smfc_q x, smfc_q m, smfc_q s, unsigned sh);
/* 1 / (1 + |(x - c) / a|^(2b)) in Q2.30, p = c, C_hi, C_lo, 2b (fp fraction bits), see above */
smfc_q smfc_bell_q(smfc_q x, const smfc_q *p, unsigned fp);
/* max(0, 1 - |x - c| k) in Q2.30, (|x - c| k) >> sh in Q2.30 */
smfc_q smfc_tri_q(smfc_q x, smfc_q c, smfc_q k, unsigned sh);

/* Far Gaussian tails: a grade or a firing as a mantissa m (Q2.30) and an exponent e, the value
 * m 2^-e (used by the type-1 and IT2 firings with a shared exponent, smfc_fuzzy_q.c and
 * smfc_fzx_q.c). The Gaussian 2^-(z^2) of smfc_gauss_q without the underflow: m in (2^29,
 * 2^30], e the integer part of z^2 (0 and 0 below 2^-64); a 2^-ea < b 2^-eb (a, b < 2^31);
 * m 2^-e after the common scale 2^scale, rounded to Q2.30 (0 below 2^-31). */
uint32_t smfc_gauss_me_q(smfc_q x, smfc_q m, smfc_q s, unsigned sh, uint32_t *e);
int smfc_less_me_q(uint32_t a, uint32_t ea, uint32_t b, uint32_t eb);
smfc_q smfc_scaled_me_q(uint32_t m, uint32_t e, uint32_t scale);

/* kept out of line: the common path's stack does not carry the far-tail buffers */
#if defined(__GNUC__)
#define SMFC_COLD __attribute__((noinline, cold))
#else
#define SMFC_COLD
#endif

/* grade (Q2.30) of x (the input's format) in one type-1 MF; 0 for an unknown kind */
smfc_q smfc_mf_eval_q(const smfc_mf_q *mf, smfc_q x);

/* the two loops behind smfc_t1_eval_q (call smfc_t1_eval_q): the plain weighted average of the
 * singletons, and the one with first-order rows (tsk may be NULL) and firings (f may be NULL)
 * on the Q2.30 firings; they add the bit SMFC_T1_FAR_Q when sum(f) < 1/2, and smfc_t1_far_q
 * then recomputes the result with a shared exponent (far Gaussian tails, smfc_fuzzy_q.c) */
#define SMFC_T1_FAR_Q 0x100u
unsigned smfc_t1_wavg_q(const smfc_t1_system_q *fs, const smfc_q *x, smfc_q *y);
unsigned smfc_t1_tsk_q(const smfc_t1_system_q *fs, const smfc_tsk_q *tsk, const smfc_q *x,
                       smfc_q *f, smfc_q *y);
unsigned smfc_t1_far_q(const smfc_t1_system_q *fs, const smfc_tsk_q *tsk, const smfc_q *x,
                       smfc_q *f, smfc_q *y);

/* TSK rule r's output: its singleton (tsk NULL), or the first-order row c0 + sum_j a_j x_j in
 * the output format with SMFC_TSK_GUARD_Q guard bits, rounded once and clamped to +-lim */
SMFC_INLINE smfc_q smfc_tsk_rule_output_q(const smfc_t1_system_q *fs, const smfc_tsk_q *tsk,
                                          unsigned r, const smfc_q *x)
{
    const smfc_q *row;
    int64_t acc;
    smfc_q y;
    unsigned j;
    if (tsk == NULL) {
        return fs->consequents[r];
    }
    row = &tsk->rows[r * (fs->n_inputs + 1u)];
    acc = (int64_t)row[0] * ((int64_t)1 << SMFC_TSK_GUARD_Q);
    for (j = 0u; j < fs->n_inputs; ++j) {
        acc += smfc_round_shr_q((int64_t)row[1u + j] * x[j], tsk->sh[j]);
    }
    y = smfc_narrow_q(smfc_round_shr_q(acc, SMFC_TSK_GUARD_Q));
    return y > tsk->lim ? tsk->lim : (y < -tsk->lim ? -tsk->lim : y);
}

/*
 * Evaluate fs at x[] (each in its input's format) into *y (output format): y = sum(f_i y_i) /
 * sum(f_i) (3.20) with the rule outputs of tsk (first-order) when tsk is not NULL, else the
 * singletons fs->consequents; the firings (Q2.30) go to f[n_rules] when f is not NULL.
 * Returns 0, or SMFC_FLAG_NO_FIRE with y = no_fire when sum(f) == 0. Far tails: when the
 * sum of the firings is below 1/2 (every rule in some Gaussian tail), the firings are
 * recomputed with a shared exponent and scaled so that the largest is >= 2^-4: the weighted
 * average, the first-order average and the normalised firings are invariant under a common
 * scale, so inputs far from every centre keep the float64 result instead of rounding every
 * firing to 0 (no_fire); f then holds the scaled firings. (Inline: a call with tsk and f NULL
 * compiles to smfc_t1_wavg_q.)
 */
SMFC_INLINE unsigned smfc_t1_eval_q(const smfc_t1_system_q *fs, const smfc_tsk_q *tsk,
                                    const smfc_q *x, smfc_q *f, smfc_q *y)
{
    const unsigned flags = (tsk == NULL && f == NULL) ? smfc_t1_wavg_q(fs, x, y)
                                                      : smfc_t1_tsk_q(fs, tsk, x, f, y);
    return (flags & SMFC_T1_FAR_Q) != 0u ? smfc_t1_far_q(fs, tsk, x, f, y) : flags;
}

#ifdef __cplusplus
}
#endif

#endif /* SMFC_FUZZY_Q_H */
