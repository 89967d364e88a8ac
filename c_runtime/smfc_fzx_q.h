/*
 * smfc_fzx_q.h -- fixed-point fuzzy systems beyond the zero-order type-1 weighted average
 * (numeric "q16.16"; the float engine is smfc_fzx.h, same API shape): normalised firings
 * (h_i, h_lo_i, h_hi_i) and interval type-2 systems with the fixed-point type
 * reducers of smfc_tr_q.h. Same formulas, rule order and no_fire policy as
 * smfc_fmi/reference/fuzzy.py, in integers (formats from smfc_fmi/codegen/numeric.py):
 *
 *  - grades, firings and normalised firings are Q2.30; t-norms as smfc_fuzzy_q.h (product
 *    rounded to nearest, or minimum);
 *  - the elliptic MF (SMFC_MF_IT2_ELLIP, p = c, d, a1, a2 with c and d on the input's grid,
 *    sh = fraction bits of a1, a2): r = |x - c| / d, -log2 r = log2 d - log2 |x - c| (two
 *    smfc_log2u_q), w = 1 - 2^(a log2 r) (Q2.30, within 1.5 LSB), grade w^(1/a) = 2^((1/a)
 *    log2 w) with 1/a from smfc_recip31_q (no division); r >= 1 gives [0, 0], x = c [1, 1].
 *    Error (tests/test_fixed_point_it2.py): 2 LSB plus the 1.5 LSB of w carried through
 *    w^(1/a) (measured: <= 1.75 LSB for a <= 1, <= 2.5 LSB for r <= 0.99; for a > 1 the
 *    slope is infinite at r = 1, where the grade is exact for a w within 1.5 LSB);
 *  - IT2 grades: [lower, upper] with lower <= upper enforced (lower = min(lower, upper): the
 *    two roundings of the two Gaussians cannot cross), so every firing interval is valid;
 *  - an IT2 system's consequents c_lo, c_hi are in its output format (max|c| n < 2^31, so
 *    every reducer sum is exact), y = (y_l + y_r) / 2 rounded half up;
 *  - far Gaussian tails: when the largest upper firing is below 1/2, the firings are
 *    recomputed with a shared exponent (smfc_fzx_q.c): each Gaussian grade a Q2.30 mantissa
 *    and a power of two down to 2^-64, products and minima on (mantissa, exponent), every
 *    firing divided by the smallest upper exponent's power of two before the Q2.30 rounding
 *    (the reducers and the normalised firings are invariant under that common scale), so
 *    inputs far from every centre keep the float64 y_l, y_r to a few LSB instead of losing
 *    every lower firing; g_lo/g_hi then hold the grade mantissas;
 *  - no upper firing > 0 (every Gaussian grade of some input below 2^-64, or a zero grade of
 *    another kind) gives y = y_l = y_r = no_fire and SMFC_FLAG_NO_FIRE.
 *
 * IT2 membership functions are smfc_mf_q tables (smfc_it2_mf_q) of the kinds
 *   SMFC_MF_IT2_GMEAN   p = m1, m2, mid, s (sh0): Gaussian with uncertain mean
 *   SMFC_MF_IT2_GSIGMA  p = m, s_lo, s_hi (sh0, sh1): uncertain spread
 *   SMFC_MF_IT2_TWIDTH  p = c, k_lo, k_hi (sh0, sh1): 1 - |x-c| k, uncertain width
 *   SMFC_MF_IT2_TCENTRE p = c1, c2, mid, k (sh0): triangle with uncertain centre
 *   SMFC_MF_IT2_ELLIP   p = c, d, a1, a2 (sh0, sh1): elliptic, a1 upper, a2 lower
 * or of a type-1 kind (smfc_fuzzy_q.h), the interval [mu, mu].
 */
#ifndef SMFC_FZX_Q_H
#define SMFC_FZX_Q_H

#include "smfc_fuzzy_q.h"
#include "smfc_tr_q.h"

#ifdef __cplusplus
extern "C" {
#endif

/* an IT2 membership function and input in fixed point: the smfc_fuzzy_q.h tables (smfc_mf_q
 * holds every kind) */
typedef smfc_mf_q smfc_it2_mf_q;
typedef smfc_t1_input_q smfc_it2_input_q;

/* h_i = f_i / sum(f) in Q2.30 (each rounded to nearest); every h_i = 0 when sum(f) == 0 */
void smfc_normalise_q(const smfc_q *f, unsigned n, smfc_q *h);

/* Table initialiser: { n_inputs, inputs, n_rules, antecedents, c_lo, c_hi, tnorm, reducer, q,
 * no_fire } */
typedef struct {
    unsigned n_inputs;
    const smfc_it2_input_q *inputs; /* MFs of kind SMFC_MF_IT2_* or type-1 ([mu, mu]) */
    unsigned n_rules;
    const signed char *antecedents; /* n_rules x n_inputs, MF index, -1 = any */
    const smfc_q *c_lo;             /* output format */
    const smfc_q *c_hi;
    smfc_tnorm tnorm;
    smfc_tr_method reducer;
    smfc_q q;                       /* BMM weight, Q2.30 */
    smfc_q no_fire;                 /* output format */
} smfc_it2_system_q;

/* caller buffers: g_lo/g_hi sum over inputs of n_mfs (grade mantissas), f_lo/f_hi n_rules
 * (the scaled firings, Q2.30), work SMFC_TR_WORK_Q(n_rules) smfc_tr_slot_q elements
 * (SMFC_TR_WORK in fixed builds; never NULL: it also holds the firing exponents):
 * { g_lo, g_hi, f_lo, f_hi, work } */
typedef struct {
    smfc_q *g_lo;
    smfc_q *g_hi;
    smfc_q *f_lo;
    smfc_q *f_hi;
    smfc_tr_slot_q *work;
} smfc_it2_work_q;

/* [lower, upper] grade (Q2.30) of x (the input's format), lower <= upper */
void smfc_it2_mf_eval_q(const smfc_it2_mf_q *mf, smfc_q x, smfc_q *lo, smfc_q *hi);

/* ---- the t-norms of two Q2.30 firings and each IT2 kind on its own (what the engine and
 * smfc_it2_mf_eval_q use; a step specialised at generation calls them directly) ---- */

/* a g rounded to nearest (a, g in [0, 1] Q2.30) */
SMFC_INLINE smfc_q smfc_fire_prod_q(smfc_q a, smfc_q g)
{
    return (smfc_q)(uint32_t)(((uint64_t)(uint32_t)a * (uint32_t)g + 0x20000000u) >> 30u);
}

SMFC_INLINE smfc_q smfc_fire_min_q(smfc_q a, smfc_q g) { return g < a ? g : a; }

/* [l, h] with lower <= upper enforced (the two roundings of two Gaussians cannot cross) */
SMFC_INLINE void smfc_it2_set_q(smfc_q l, smfc_q h, smfc_q *lo, smfc_q *hi)
{
    *lo = l < h ? l : h;
    *hi = h;
}

/* (3.15-3.16) lower: the m2-Gaussian left of mid, the m1-Gaussian right; upper: 1 on [m1, m2] */
SMFC_INLINE void smfc_mf_it2_gmean_q(const smfc_it2_mf_q *mf, smfc_q x, smfc_q *lo, smfc_q *hi)
{
    const smfc_q *p = mf->p;
    const smfc_q l = smfc_gauss_q(x, x <= p[2] ? p[1] : p[0], p[3], mf->sh[0]);
    const smfc_q h = x < p[0] || x > p[1] ? smfc_gauss_q(x, x < p[0] ? p[0] : p[1], p[3], mf->sh[0])
                                          : SMFC_Q30_ONE; /* the nearer mean; 1 between */
    smfc_it2_set_q(l, h, lo, hi);
}

SMFC_INLINE void smfc_mf_it2_gsigma_q(const smfc_it2_mf_q *mf, smfc_q x, smfc_q *lo, smfc_q *hi)
{
    smfc_it2_set_q(smfc_gauss_q(x, mf->p[0], mf->p[1], mf->sh[0]),
                   smfc_gauss_q(x, mf->p[0], mf->p[2], mf->sh[1]), lo, hi);
}

/* (3.17) 1 - |x - c| / d, d uncertain */
SMFC_INLINE void smfc_mf_it2_twidth_q(const smfc_it2_mf_q *mf, smfc_q x, smfc_q *lo, smfc_q *hi)
{
    smfc_it2_set_q(smfc_tri_q(x, mf->p[0], mf->p[1], mf->sh[0]),
                   smfc_tri_q(x, mf->p[0], mf->p[2], mf->sh[1]), lo, hi);
}

/* (3.17) 1 - |x - c| / d, c uncertain */
SMFC_INLINE void smfc_mf_it2_tcentre_q(const smfc_it2_mf_q *mf, smfc_q x, smfc_q *lo, smfc_q *hi)
{
    const smfc_q *p = mf->p;
    const smfc_q l = smfc_tri_q(x, x <= p[2] ? p[1] : p[0], p[3], mf->sh[0]);
    const smfc_q h = x < p[0] ? smfc_tri_q(x, p[0], p[3], mf->sh[0])
                              : (x > p[1] ? smfc_tri_q(x, p[1], p[3], mf->sh[0]) : SMFC_Q30_ONE);
    smfc_it2_set_q(l, h, lo, hi);
}

/* the end of an IT2 evaluation whose firings f_lo, f_hi (w) a specialised step computed as the
 * engine does, top the largest upper firing: the far-tail firings when top < 1/2 (they
 * overwrite w's grades and firings), then the type reduction as smfc_it2o_eval_q (order NULL:
 * the reducer sorts) */
unsigned smfc_it2_reduce_q(const smfc_it2_system_q *fs, const unsigned short *order,
                           const smfc_q *x, smfc_q top, const smfc_it2_work_q *w, smfc_q *y,
                           smfc_q *y_l, smfc_q *y_r);

/* smfc_it2_reduce_q with the orders given (not NULL): it calls the ordered reducer alone, so a
 * target image of a step with constant consequents links none of the sorting or closed-form
 * reducers (flash) */
unsigned smfc_it2_reduce_ordered_q(const smfc_it2_system_q *fs, const unsigned short *order,
                                   const smfc_q *x, smfc_q top, const smfc_it2_work_q *w,
                                   smfc_q *y, smfc_q *y_l, smfc_q *y_r);

/* firing intervals, type reduction, y = (y_l + y_r) / 2; 0 or SMFC_FLAG_NO_FIRE */
unsigned smfc_it2_eval_q(const smfc_it2_system_q *fs, const smfc_q *x,
                         const smfc_it2_work_q *w, smfc_q *y, smfc_q *y_l, smfc_q *y_r);

/* smfc_it2_eval_q with the consequent orders of the sorting reducers decided at generation
 * (smfc_tr_reduce_ordered_q; NULL: sorted in the step) */
unsigned smfc_it2o_eval_q(const smfc_it2_system_q *fs, const unsigned short *order,
                          const smfc_q *x, const smfc_it2_work_q *w, smfc_q *y, smfc_q *y_l,
                          smfc_q *y_r);

#ifdef __cplusplus
}
#endif

#endif /* SMFC_FZX_Q_H */
