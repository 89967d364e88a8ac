/*
 * smfc_mam_q.h -- rule bases with MATLAB's rule semantics (weights, NOT antecedents, OR rules)
 * and Mamdani inference in fixed point (numeric "q16.16"; the float engine is smfc_mam.h, same
 * API shape). Same formulas and order as smfc_fmi/reference/fuzzy.py, in integers:
 *
 *  - grades, firings, weights, output grades and aggregated samples are Q2.30 in [0, 2^30];
 *    products are rounded to nearest; the generator refuses the sum aggregation (its sums
 *    exceed 1), which would saturate at 1 here;
 *  - the defuzzified sample position num / den is an exact 64-bit ratio of index sums and
 *    y = lo + dx num / den is rounded once, with dx (31 significant bits, dx_sh fraction bits
 *    more than the output format) the only other error: <= 1/2 LSB + (N - 1) |dx error|;
 *  - IT2: the samples x_k are the type reducer's consequents in the output format (the
 *    generator keeps n_samples max|x| < 2^31, exact reducer sums: smfc_tr_q.h).
 */
#ifndef SMFC_MAM_Q_H
#define SMFC_MAM_Q_H

#include <stddef.h>
#include <stdint.h>

#include "smfc_fzx_q.h"

#ifdef __cplusplus
extern "C" {
#endif

/* the rule semantics beyond weight-1 AND rules: { is_or, weights, snorm } */
typedef struct {
    const unsigned char *is_or; /* n_rules, 1 = OR rule (snorm), 0 = AND (tnorm); NULL: all AND */
    const smfc_q *weights;      /* n_rules weights, Q2.30 in [0, 2^30]; NULL: all 1 */
    smfc_snorm snorm;
} smfc_rules_q;

/* firings f[n_rules] (Q2.30) of the rules ante; see smfc_fire_f (smfc_mam.h) */
void smfc_fire_q(const signed char *ante, unsigned n_rules, unsigned n_inputs,
                 const unsigned *offset, const smfc_q *g, const smfc_q *g_not, smfc_tnorm tnorm,
                 const smfc_rules_q *rules, smfc_q *f);

/*
 * A Mamdani system in fixed point. Table initialiser:
 * { n_inputs, inputs, n_rules, antecedents, consequents, tnorm, { is_or, weights, snorm },
 *   implication, aggregation, n_samples, out_lo, out_hi, lo, dx, dx_sh, points, defuzz,
 *   reducer, q, no_fire, agg_shift }
 */
typedef struct {
    unsigned n_inputs;
    const smfc_it2_input_q *inputs;   /* each MF in its input's format (smfc_fuzzy_q.h) */
    unsigned n_rules;
    const signed char *antecedents;   /* n_rules x n_inputs (see smfc_fire_f) */
    const unsigned char *consequents; /* n_rules output MF indices */
    smfc_tnorm tnorm;
    smfc_rules_q rules;
    smfc_implication implication;
    smfc_aggregation aggregation;
    unsigned n_samples;               /* N >= 2 */
    const smfc_q *out_lo;             /* n_out_mfs x N lower output grades, Q2.30 */
    const smfc_q *out_hi;             /* upper (type-1: out_lo) */
    smfc_q lo;                        /* output format */
    smfc_q dx;                        /* dx_sh fraction bits more than the output format */
    unsigned dx_sh;
    const smfc_q *points;             /* IT2: the samples x_k, output format (type-1: NULL) */
    smfc_defuzz defuzz;
    smfc_tr_method reducer;
    smfc_q q;                         /* BMM weight, Q2.30 */
    smfc_q no_fire;                   /* output format */
    unsigned agg_shift;               /* sum aggregation: terms scaled by 2^-agg_shift, else 0 */
} smfc_mam_system_q;

/* caller buffers (see smfc_mam_work_f): { g_lo, g_hi, f_lo, f_hi, mu_lo, mu_hi, work } */
typedef struct {
    smfc_q *g_lo;
    smfc_q *g_hi;
    smfc_q *f_lo;
    smfc_q *f_hi;
    smfc_q *mu_lo;
    smfc_q *mu_hi;
    smfc_tr_slot_q *work;
} smfc_mam_work_q;

/* type-1 Mamdani (see smfc_mam_eval_f): 0 or SMFC_FLAG_NO_FIRE with y = no_fire */
unsigned smfc_mam_eval_q(const smfc_mam_system_q *fs, const smfc_q *x,
                         const smfc_mam_work_q *w, smfc_q *y);

/* interval type-2 Mamdani (see smfc_it2_mam_eval_f) */
unsigned smfc_it2_mam_eval_q(const smfc_mam_system_q *fs, const smfc_q *x,
                             const smfc_mam_work_q *w, smfc_q *y, smfc_q *y_l, smfc_q *y_r);

/*
 * TSK systems with the rule semantics (see smfc_mam.h): smfc_t1r_eval_q and smfc_it2r_eval_q
 * are smfc_t1_eval_q and smfc_it2_eval_q with the firings of smfc_fire_q.
 */
unsigned smfc_t1r_eval_q(const smfc_t1_system_q *fs, const smfc_rules_q *rules,
                        const smfc_tsk_q *tsk, const smfc_q *x, smfc_q *g, smfc_q *f, smfc_q *y);
unsigned smfc_it2r_eval_q(const smfc_it2_system_q *fs, const smfc_rules_q *rules,
                         const smfc_q *x, const smfc_it2_work_q *w, smfc_q *y, smfc_q *y_l,
                         smfc_q *y_r);

#ifdef __cplusplus
}
#endif

#endif /* SMFC_MAM_Q_H */
