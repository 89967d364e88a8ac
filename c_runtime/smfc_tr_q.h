/*
 * smfc_tr_q.h -- interval type-2 centre-of-sets type reducers in fixed point (numeric
 * "q16.16"; the float reducers are smfc_tr.h). Same algorithms, same step order, same bounded
 * loops and the same no_fire policy as smfc_fmi/fuzzy/reducers.py, in exact integers:
 *
 *  - consequents c_lo, c_hi are int32 raw values in one format (the system output format,
 *    f fraction bits); firings f_lo, f_hi are Q2.30 in [0, 2^30];
 *  - every sum sum(w x), sum(w) is an exact int64 (the caller's format keeps
 *    max|c| * n < 2^31, checked: otherwise SMFC_TR_INVALID), so the running sums of EKM and
 *    sorting-free never cancel and are never recomputed (the float code's SHRINK guard has
 *    nothing to guard);
 *  - a comparison "x_j < y" with y = num / den is made exactly as x_j * den < num (no
 *    division, no rounded estimate: the polish passes of the float code find nothing to move;
 *    km's and ekm's are kept, as the exact optimality checks they are, sort-free's is not:
 *    its sweeps provably end at their fixed point);
 *  - one rounding at the end: y_l = num / den rounded to nearest (ties away from zero), so
 *    every exact method (km, ekm, iasc, eiasc, sortfree) returns the exact type-reduced end of
 *    its integer inputs within 1/2 LSB -- and all five return the same raw value;
 *  - nt: 1/2 LSB; bmm: q y_lo + (1 - q) y_hi from rounded parts, <= 1 LSB; first_order:
 *    1/2 LSB of its exact value; wm: the bounds from rounded ratios, <= 2 LSB.
 *
 * Return codes (smfc_enums.h) as smfc_tr.h: SMFC_TR_OK, SMFC_TR_NO_FIRE (every f_hi is 0: the
 * no_fire values), SMFC_TR_INVALID (n == 0 or > SMFC_TR_MAX_RULES_Q, NULL, c_lo > c_hi, a firing
 * outside [0, 2^30] or f_lo > f_hi, max|c| n >= 2^31, q outside [0, 2^30]: the no_fire values).
 * No allocation, no globals, the inputs are never written; loops: km <= N+2 switch points,
 * ekm <= 2N+4 steps, iasc/eiasc <= N steps, sortfree <= N+2 sweeps, km/ekm polish <= N+1 moves,
 * insertion sort <= N^2/2 moves. Workspace: SMFC_TR_WORK_Q(n) = n smfc_tr_slot_q elements
 * (SMFC_TR_WORK(n) in fixed builds; NULL for nt, bmm, first_order, wm).
 */
#ifndef SMFC_TR_Q_H
#define SMFC_TR_Q_H

#include <stddef.h>
#include <stdint.h>

#include "smfc_fix.h"
#include "smfc_runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

/* rules of one reducer call (keeps every sum of weights below 2^43) */
#define SMFC_TR_MAX_RULES_Q 4096u

/* one workspace element: a rule's consequent (negated for y_r), firings, index / selector */
typedef struct {
    smfc_q x;
    smfc_q f_lo;
    smfc_q f_hi;
    uint32_t lam;
} smfc_tr_slot_q;

/* smfc_tr_slot_q elements of workspace the fixed-point reducers need for n rules */
#define SMFC_TR_WORK_Q(n) ((size_t)(n))
#if defined(SMFC_NUMERIC_FIXED)
/* workspace elements of the configured arithmetic's reducer (smfc_tr.h in float builds) */
#define SMFC_TR_WORK(n) SMFC_TR_WORK_Q(n)
#endif

/* type-reduced interval [*y_l, *y_r] of n rules with method m (q: the BMM weight, Q2.30) */
int smfc_tr_reduce_q(smfc_tr_method m, const smfc_q *c_lo, const smfc_q *c_hi,
                     const smfc_q *f_lo, const smfc_q *f_hi, size_t n, smfc_q q,
                     smfc_q no_fire_l, smfc_q no_fire_r, smfc_tr_slot_q *work, smfc_q *y_l,
                     smfc_q *y_r);

/* smfc_tr_reduce_q with the orders of the two ends decided at generation (smfc_tr.h:
 * smfc_tr_reduce_ordered_f; the orders of the Q values; the caller guarantees c_lo <= c_hi
 * and max|c| n < 2^31, which only the firings' check then skips; sortfree takes the orders
 * too and runs the ordered EIASC, whose raw result is the same: see above) */
int smfc_tr_reduce_ordered_q(smfc_tr_method m, const smfc_q *c_lo, const smfc_q *c_hi,
                             const smfc_q *f_lo, const smfc_q *f_hi, size_t n,
                             const unsigned short *order, smfc_q q, smfc_q no_fire_l,
                             smfc_q no_fire_r, smfc_tr_slot_q *work, smfc_q *y_l, smfc_q *y_r);

/* smfc_tr_reduce_ordered_q on firings valid by construction, unchecked: 0 <= f_lo <= f_hi <=
 * 2^30 and one f_hi > 0, as the IT2 engine and the steps specialised at generation produce
 * them (smfc_fzx_q.c); km, ekm, iasc, eiasc or sortfree with order not NULL (else
 * SMFC_TR_INVALID and the no_fire values); NULL buffers, n = 0 or n > SMFC_TR_MAX_RULES_Q:
 * refused by the checked path */
int smfc_tr_reduce_fired_q(smfc_tr_method m, const smfc_q *c_lo, const smfc_q *c_hi,
                           const smfc_q *f_lo, const smfc_q *f_hi, size_t n,
                           const unsigned short *order, smfc_q q, smfc_q no_fire_l,
                           smfc_q no_fire_r, smfc_tr_slot_q *work, smfc_q *y_l, smfc_q *y_r);

/* smfc_tr.h: smfc_tr_warm_orders_f for run-time Q consequents (INVALID also when
 * max|c| n >= 2^31); work: SMFC_TR_WORK_Q(n) slots (scratch) */
int smfc_tr_warm_orders_q(const smfc_q *c_lo, const smfc_q *c_hi, size_t n,
                          unsigned short *order, smfc_tr_slot_q *work);

/* the four Wu-Mendel bounds {y_l lower, y_l upper, y_r lower, y_r upper} */
int smfc_tr_wm_bounds_q(const smfc_q *c_lo, const smfc_q *c_hi, const smfc_q *f_lo,
                        const smfc_q *f_hi, size_t n, smfc_q no_fire_l, smfc_q no_fire_r,
                        smfc_q bounds[4]);

#ifdef __cplusplus
}
#endif

#endif /* SMFC_TR_Q_H */
