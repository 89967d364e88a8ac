/*
 * smfc_fuzzy.h -- type-1 membership functions and weighted-average fuzzy systems over
 * constant tables, float arithmetic (book eq. 3.6-3.9, 3.20, 4.8-4.9; the fixed-point engine
 * is smfc_fuzzy_q.h, same API shape).
 *
 * Operation for operation the same as smfc_fmi/reference/fuzzy.py, so the float64 build
 * equals the reference model bit for bit. No allocation: the grades of one evaluation live in
 * a stack buffer of SMFC_MAX_INPUTS x SMFC_MAX_MFS_PER_INPUT reals (smfc_runtime.h; the
 * renderer refuses larger systems; a build may raise the limits with -D).
 */
#ifndef SMFC_FUZZY_H
#define SMFC_FUZZY_H

#include <stddef.h>

#include "smfc_runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * One type-1 membership function: a kind of smfc_enums.h (SMFC_MF_TRAP .. SMFC_MF_SIGMOID)
 * and its coefficients p[] as lowered by smfc_fmi/describe/mf.py (unused ones are 0):
 *   SMFC_MF_TRAP      p = a, d, ka, kd: clip01(min((x-a) ka, (d-x) kd))      (3.9)
 *   SMFC_MF_LSHOULDER p = b, k:         clip01((b-x) k)
 *   SMFC_MF_RSHOULDER p = a, k:         clip01((x-a) k)
 *   SMFC_MF_GAUSS     p = m, k:         exp(-(x-m)^2 k)                      (3.7, 6.203)
 *   SMFC_MF_BELL      p = c, ia, 2b:    1 / (1 + |(x-c) ia|^(2b))            (3.8)
 *   SMFC_MF_SIGMOID   p = a, m:         1 / (1 + exp(-(a (x-m))))            (3.6)
 * Table initialiser: { kind, { p0, p1, p2, p3 } }.
 */
typedef struct {
    smfc_mf_kind kind;
    smfc_real p[4];
} smfc_mf_f;

/* the membership functions of one input variable: { mfs, n_mfs } */
typedef struct {
    const smfc_mf_f *mfs;
    unsigned n_mfs;
} smfc_t1_input_f;

/* y = sum_i f_i c_i / sum_i f_i, f_i = t-norm of rule i's antecedent grades (3.20, 4.8-4.9).
 * Table initialiser: { n_inputs, inputs, n_rules, antecedents, consequents, tnorm, no_fire } */
typedef struct {
    unsigned n_inputs;
    const smfc_t1_input_f *inputs;  /* n_inputs */
    unsigned n_rules;
    const signed char *antecedents; /* n_rules x n_inputs, row-major; MF index, -1 = any */
    const smfc_real *consequents;   /* n_rules singletons (NULL with first-order rows) */
    smfc_tnorm tnorm;
    smfc_real no_fire;              /* the output when every firing is 0 (or NaN) */
} smfc_t1_system_f;

/* first-order TSK consequents of a type-1 system: { rows } (smfc_tsk_q is its fixed-point twin) */
typedef struct {
    const smfc_real *rows; /* n_rules x (n_inputs + 1): [c0, a_1, .., a_p] per rule */
} smfc_tsk_f;

/* grade of x in one membership function (0 for an unknown kind) */
smfc_real smfc_mf_eval_f(const smfc_mf_f *mf, smfc_real x);

/* ---- each kind on its own: what smfc_mf_eval_f switches to, and what a step specialised at
 * generation calls directly (the kind known then; the coefficients read from the constant
 * table, which the compiler folds) ---- */

static inline smfc_real smfc_clip01_f(smfc_real y)
{
    if (y > SMFC_R(1.0)) {
        y = SMFC_R(1.0);
    }
    if (y < SMFC_R(0.0)) {
        y = SMFC_R(0.0);
    }
    return y;
}

/* (3.9) clip01(min((x-a) ka, (d-x) kd)) */
static inline smfc_real smfc_mf_trap_f(const smfc_mf_f *mf, smfc_real x)
{
    const smfc_real u = (x - mf->p[0]) * mf->p[2];
    const smfc_real v = (mf->p[1] - x) * mf->p[3];
    return smfc_clip01_f(u < v ? u : v);
}

static inline smfc_real smfc_mf_lshoulder_f(const smfc_mf_f *mf, smfc_real x)
{
    return smfc_clip01_f((mf->p[0] - x) * mf->p[1]);
}

static inline smfc_real smfc_mf_rshoulder_f(const smfc_mf_f *mf, smfc_real x)
{
    return smfc_clip01_f((x - mf->p[0]) * mf->p[1]);
}

/* (3.7, 6.203) exp(-(x-m)^2 k) */
static inline smfc_real smfc_mf_gauss_f(const smfc_mf_f *mf, smfc_real x)
{
    const smfc_real d = x - mf->p[0];
    return smfc_exp_f(-(d * d) * mf->p[1]);
}

/* (3.8) 1 / (1 + |(x-c) ia|^(2b)) */
static inline smfc_real smfc_mf_bell_f(const smfc_mf_f *mf, smfc_real x)
{
    return SMFC_R(1.0) /
           (SMFC_R(1.0) + smfc_pow_f(smfc_abs_f((x - mf->p[0]) * mf->p[1]), mf->p[2]));
}

/* (3.6) 1 / (1 + exp(-(a (x-m)))) */
static inline smfc_real smfc_mf_sigmoid_f(const smfc_mf_f *mf, smfc_real x)
{
    return SMFC_R(1.0) / (SMFC_R(1.0) + smfc_exp_f(-(mf->p[0] * (x - mf->p[1]))));
}

/* the minimum t-norm's step f <- min(f, g) as the engines take it (a NaN g leaves f) */
static inline smfc_real smfc_tnorm_min_f(smfc_real f, smfc_real g)
{
    return g < f ? g : f;
}

/*
 * Evaluate fs at x[0..n_inputs-1] into *y: y = sum(f_i y_i) / sum(f_i) (3.20) with the rule
 * outputs y_i = rows[i][0] + sum_j rows[i][1 + j] x_j (first-order TSK) when tsk is not NULL,
 * else the singletons fs->consequents; the firings go to f[n_rules] when f is not NULL (for
 * the normalised firings of smfc_normalise_f). Returns 0, or SMFC_FLAG_NO_FIRE when no rule
 * fired (then *y = fs->no_fire); tables larger than the buffer limits also give
 * SMFC_FLAG_NO_FIRE.
 */
unsigned smfc_t1_eval_f(const smfc_t1_system_f *fs, const smfc_tsk_f *tsk, const smfc_real *x,
                        smfc_real *f, smfc_real *y);

#ifdef __cplusplus
}
#endif

#endif /* SMFC_FUZZY_H */
