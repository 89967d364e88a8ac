/*
 * smfc_fzx.h -- fuzzy systems beyond the zero-order type-1 weighted average (smfc_fuzzy.h),
 * float arithmetic: normalised firings (the fuzzy basis functions h_i of the adaptive laws)
 * and interval type-2 TSK systems with a centre-of-sets type reducer (smfc_tr.h). First-order
 * TSK consequents and the firings of a type-1 system: smfc_t1_eval_f (smfc_fuzzy.h). The
 * fixed-point twin is smfc_fzx_q.h (same API shape).
 *
 * Operation for operation the same as smfc_fmi/reference/fuzzy.py. No allocation and no
 * globals: every buffer is the caller's (the generated controller sizes them from the plan).
 */
#ifndef SMFC_FZX_H
#define SMFC_FZX_H

#include <stddef.h>

#include "smfc_fuzzy.h"
#include "smfc_tr.h"

#ifdef __cplusplus
extern "C" {
#endif

/* h_i = f_i / sum(f) with the sum taken in rule order; every h_i = 0 when sum(f) is not > 0 */
void smfc_normalise_f(const smfc_real *f, unsigned n, smfc_real *h);

/* ---- interval type-2 ------------------------------------------------------------------- */

/*
 * One IT2 membership function: the kind and the coefficients p0..p3 in mf (a type-1 kind is
 * the type-1 MF mf, the interval [mu, mu]), p4, p5 in p_ext (the elliptic MF only, else 0):
 *   SMFC_MF_IT2_GMEAN   p = m1, m2, mid, k: Gaussian with uncertain mean (3.15-3.16)
 *   SMFC_MF_IT2_GSIGMA  p = m, k_lo, k_hi: Gaussian with uncertain spread
 *   SMFC_MF_IT2_TWIDTH  p = c, 1/d1, 1/d2: triangle 1-|x-c|/d, uncertain width (3.17)
 *   SMFC_MF_IT2_TCENTRE p = c1, c2, mid, 1/d: triangle with uncertain centre (3.17)
 *   SMFC_MF_IT2_ELLIP   p = c, 1/d, a1, 1/a1, a2, 1/a2: elliptic (3.18)
 * Table initialiser: { { kind, { p0, p1, p2, p3 } }, { p4, p5 } }.
 */
typedef struct {
    smfc_mf_f mf;
    smfc_real p_ext[2];
} smfc_it2_mf_f;

/* the membership functions of one input variable: { mfs, n_mfs } */
typedef struct {
    const smfc_it2_mf_f *mfs;
    unsigned n_mfs;
} smfc_it2_input_f;

/* Table initialiser: { n_inputs, inputs, n_rules, antecedents, c_lo, c_hi, tnorm, reducer, q,
 * no_fire } */
typedef struct {
    unsigned n_inputs;
    const smfc_it2_input_f *inputs; /* n_inputs */
    unsigned n_rules;
    const signed char *antecedents; /* n_rules x n_inputs, MF index per input, -1 = any */
    const smfc_real *c_lo;          /* n_rules lower consequents */
    const smfc_real *c_hi;          /* n_rules upper consequents (c_lo <= c_hi) */
    smfc_tnorm tnorm;
    smfc_tr_method reducer;
    smfc_real q;                    /* BMM weight */
    smfc_real no_fire;              /* y, y_l and y_r when no upper firing is > 0 */
} smfc_it2_system_f;

/* caller buffers: g_lo/g_hi hold sum over inputs of n_mfs grades, f_lo/f_hi n_rules firings,
 * work SMFC_TR_WORK_F(n_rules) smfc_tr_slot_f elements (SMFC_TR_WORK in float builds):
 * { g_lo, g_hi, f_lo, f_hi, work } */
typedef struct {
    smfc_real *g_lo;
    smfc_real *g_hi;
    smfc_real *f_lo;
    smfc_real *f_hi;
    smfc_tr_slot_f *work;
} smfc_it2_work_f;

/* [lower, upper] grade of x (lower <= upper) */
void smfc_it2_mf_eval_f(const smfc_it2_mf_f *mf, smfc_real x, smfc_real *lo, smfc_real *hi);

/* ---- each IT2 kind on its own (what smfc_it2_mf_eval_f switches to; a step specialised at
 * generation calls them directly) ---- */

static inline smfc_real smfc_pos_f(smfc_real v) { return v > SMFC_R(0.0) ? v : SMFC_R(0.0); }

/* (3.15-3.16) lower: the m2-Gaussian left of mid, the m1-Gaussian right of it; upper: 1 on
 * [m1, m2] */
static inline void smfc_mf_it2_gmean_f(const smfc_it2_mf_f *mf, smfc_real x, smfc_real *lo,
                                       smfc_real *hi)
{
    const smfc_real *p = mf->mf.p;
    const smfc_real d_lo = x <= p[2] ? x - p[1] : x - p[0];
    *lo = smfc_exp_f(-(d_lo * d_lo) * p[3]);
    if (x < p[0]) {
        const smfc_real d = x - p[0];
        *hi = smfc_exp_f(-(d * d) * p[3]);
    } else if (x > p[1]) {
        const smfc_real d = x - p[1];
        *hi = smfc_exp_f(-(d * d) * p[3]);
    } else {
        *hi = SMFC_R(1.0);
    }
}

static inline void smfc_mf_it2_gsigma_f(const smfc_it2_mf_f *mf, smfc_real x, smfc_real *lo,
                                        smfc_real *hi)
{
    const smfc_real d = x - mf->mf.p[0];
    const smfc_real dd = d * d;
    *lo = smfc_exp_f(-dd * mf->mf.p[1]);
    *hi = smfc_exp_f(-dd * mf->mf.p[2]);
}

/* (3.17) 1 - |x - c| / d, d uncertain */
static inline void smfc_mf_it2_twidth_f(const smfc_it2_mf_f *mf, smfc_real x, smfc_real *lo,
                                        smfc_real *hi)
{
    const smfc_real a = smfc_abs_f(x - mf->mf.p[0]);
    *lo = smfc_pos_f(SMFC_R(1.0) - a * mf->mf.p[1]);
    *hi = smfc_pos_f(SMFC_R(1.0) - a * mf->mf.p[2]);
}

/* (3.17) 1 - |x - c| / d, c uncertain */
static inline void smfc_mf_it2_tcentre_f(const smfc_it2_mf_f *mf, smfc_real x, smfc_real *lo,
                                         smfc_real *hi)
{
    const smfc_real *p = mf->mf.p;
    *lo = smfc_pos_f(SMFC_R(1.0) - smfc_abs_f(x <= p[2] ? x - p[1] : x - p[0]) * p[3]);
    if (x < p[0]) {
        *hi = smfc_pos_f(SMFC_R(1.0) - smfc_abs_f(x - p[0]) * p[3]);
    } else if (x > p[1]) {
        *hi = smfc_pos_f(SMFC_R(1.0) - smfc_abs_f(x - p[1]) * p[3]);
    } else {
        *hi = SMFC_R(1.0);
    }
}

/* (3.18) elliptic */
static inline void smfc_mf_it2_ellip_f(const smfc_it2_mf_f *mf, smfc_real x, smfc_real *lo,
                                       smfc_real *hi)
{
    const smfc_real *p = mf->mf.p;
    const smfc_real r = smfc_abs_f(x - p[0]) * p[1];
    if (!(r < SMFC_R(1.0))) {
        *lo = SMFC_R(0.0);
        *hi = SMFC_R(0.0);
        return;
    }
    *lo = smfc_pow_f(SMFC_R(1.0) - smfc_pow_f(r, mf->p_ext[0]), mf->p_ext[1]);
    *hi = smfc_pow_f(SMFC_R(1.0) - smfc_pow_f(r, p[2]), p[3]);
}

/*
 * Firing intervals (t-norm of the lower grades, of the upper grades: 6.203), type reduction
 * [y_l, y_r] with fs->reducer (smfc_tr_reduce_f) and y = 0.5 (y_l + y_r). When a firing is
 * not finite or no upper firing is > 0, y = y_l = y_r = no_fire and SMFC_FLAG_NO_FIRE is
 * returned. The firings stay in w->f_lo, w->f_hi for smfc_normalise_f (6.204).
 */
unsigned smfc_it2_eval_f(const smfc_it2_system_f *fs, const smfc_real *x,
                         const smfc_it2_work_f *w, smfc_real *y, smfc_real *y_l, smfc_real *y_r);

/* the second half of smfc_it2o_eval_f for a step that computed the firings itself (specialised
 * at generation): f_lo, f_hi n_rules firings, work SMFC_TR_WORK_F(n_rules) slots */
unsigned smfc_it2_reduce_f(const smfc_it2_system_f *fs, const unsigned short *order,
                           const smfc_real *f_lo, const smfc_real *f_hi, smfc_tr_slot_f *work,
                           smfc_real *y, smfc_real *y_l, smfc_real *y_r);

/* smfc_it2_eval_f with the consequent orders of the sorting reducers decided at generation:
 * order[0..2n) as smfc_tr_reduce_ordered_f takes it (NULL: sorted in the step) */
unsigned smfc_it2o_eval_f(const smfc_it2_system_f *fs, const unsigned short *order,
                          const smfc_real *x, const smfc_it2_work_f *w, smfc_real *y,
                          smfc_real *y_l, smfc_real *y_r);

#ifdef __cplusplus
}
#endif

#endif /* SMFC_FZX_H */
