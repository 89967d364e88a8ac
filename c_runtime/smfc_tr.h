/*
 * smfc_tr.h -- interval type-2 centre-of-sets type reducers, float arithmetic (book eq.
 * 3.20-3.89; the fixed-point twin is smfc_tr_q.h, same API shape).
 *
 * Rule i: consequent interval [c_lo[i], c_hi[i]], firing interval [f_lo[i], f_hi[i]].
 * smfc_tr_reduce_f writes the type-reduced interval [*y_l, *y_r] of method m (smfc_enums.h)
 * and returns
 *   SMFC_TR_OK       (0)  normal result;
 *   SMFC_TR_NO_FIRE  (1)  every f_hi is 0: *y_l = no_fire_l, *y_r = no_fire_r;
 *   SMFC_TR_INVALID (-1)  n == 0, a NULL pointer (work for the sorting methods), a non-finite
 *                         value, c_lo > c_hi, a negative firing or f_lo > f_hi, an unknown
 *                         method, q outside [0, 1] for BMM: the outputs are the no_fire values.
 * The methods: km (3.26-3.35), ekm (3.36-3.42), iasc (Duran et al. 2008), eiasc (Wu & Nie
 * 2011, book 3.3.3.11), sortfree (Khanesar et al. 2017, 3.51-3.60), nt (Nie-Tan 3.77 on the
 * consequent midpoints: *y_l = *y_r), bmm (3.61 on the midpoints, weight q in [0, 1]:
 * *y_l = *y_r; q is ignored by the other methods), first_order (3.83, 3.89), wm (Wu-Mendel
 * uncertainty bounds: the midpoint of the bounds on y_l and of those on y_r).
 *
 * Operation for operation the same as smfc_fmi/fuzzy/reducers.py (float64 builds agree bit for
 * bit). No allocation, no globals, inputs are never written; every loop is bounded:
 *   km <= N+2 switch-point evaluations, ekm <= 2N+4 steps, iasc/eiasc <= N steps,
 *   sortfree <= N+2 sweeps.
 *
 * Workspace: the iterative methods copy the rules into `work` (never sorting or writing the
 * caller's arrays): SMFC_TR_WORK_F(n) elements of smfc_tr_slot_f, i.e. 2n (SMFC_TR_WORK(n) in
 * float builds). km, ekm, iasc and eiasc keep the sorted y_l end in the first half and the
 * sorted y_r end in the second (each half is the other's scratch while sorting); sortfree
 * keeps its rules in the first half and their current weights in the second. Its contents on
 * entry do not matter. The closed forms (nt, bmm, first_order, wm, and smfc_tr_wm_bounds_f)
 * ignore it (it may be NULL). n must not exceed UINT_MAX.
 */
#ifndef SMFC_TR_H
#define SMFC_TR_H

#include <stddef.h>

#include "smfc_runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

/* one workspace element: a rule's consequent (negated for y_r), firings, and lam: the rule index
 * (sorting methods) or the sortfree selector */
typedef struct {
    smfc_real x;
    smfc_real f_lo;
    smfc_real f_hi;
    unsigned lam;
} smfc_tr_slot_f;

/* smfc_tr_slot_f elements of workspace the float reducers need for n rules */
#define SMFC_TR_WORK_F(n) (2u * (size_t)(n))
#if !defined(SMFC_NUMERIC_FIXED)
/* workspace elements of the configured arithmetic's reducer (smfc_tr_q.h in fixed builds) */
#define SMFC_TR_WORK(n) SMFC_TR_WORK_F(n)
#endif

/* SMFC_TR_OK, SMFC_TR_NO_FIRE or SMFC_TR_INVALID for the inputs alone (see above) */
int smfc_tr_check_f(const smfc_real *c_lo, const smfc_real *c_hi, const smfc_real *f_lo,
                    const smfc_real *f_hi, size_t n);

/* type-reduced interval [*y_l, *y_r] of n rules with method m (q: the BMM weight) */
int smfc_tr_reduce_f(smfc_tr_method m, const smfc_real *c_lo, const smfc_real *c_hi,
                     const smfc_real *f_lo, const smfc_real *f_hi, size_t n, smfc_real q,
                     smfc_real no_fire_l, smfc_real no_fire_r, smfc_tr_slot_f *work,
                     smfc_real *y_l, smfc_real *y_r);

/* smfc_tr_reduce_f with the orders of the two ends decided at generation (constant
 * consequents): order[0..n) lists the rules by ascending c_lo, order[n..2n) by ascending -c_hi,
 * ties in rule order each (the order the sorts give). km, ekm, iasc and eiasc then load the
 * ends in that order instead of sorting them (same slots, same result bit for bit); sortfree
 * runs the ordered EIASC (the same end points to rounding; float32 steps, smfc_fmi/catalog.py
 * FLOAT32_ORDERED_REDUCERS); order NULL or another method: smfc_tr_reduce_f. With the orders, only the firings are checked (as
 * smfc_tr_check_f checks them): the caller guarantees the consequents finite with
 * c_lo <= c_hi, as the generator validates its constants (smfc_fmi/backends/base.py). */
int smfc_tr_reduce_ordered_f(smfc_tr_method m, const smfc_real *c_lo, const smfc_real *c_hi,
                             const smfc_real *f_lo, const smfc_real *f_hi, size_t n,
                             const unsigned short *order, smfc_real q, smfc_real no_fire_l,
                             smfc_real no_fire_r, smfc_tr_slot_f *work, smfc_real *y_l,
                             smfc_real *y_r);

/* consequents read at run time (controller states): order[0..2n) as smfc_tr_reduce_ordered_f
 * takes it, re-sorted by insertion from its contents (the previous step's orders, kept by the
 * caller; anything but two permutations of 0..n-1 restarts from rule order, so the orders
 * change the cost, never the result). SMFC_TR_OK, or SMFC_TR_INVALID (order untouched) when a
 * consequent is not finite, c_lo > c_hi, n is 0 or above 65535, or a pointer is NULL: then
 * reduce without orders (smfc_tr_reduce_f refuses the same consequents). work:
 * SMFC_TR_WORK_F(n) slots (scratch). */
int smfc_tr_warm_orders_f(const smfc_real *c_lo, const smfc_real *c_hi, size_t n,
                          unsigned short *order, smfc_tr_slot_f *work);

/* the four Wu-Mendel bounds {y_l lower, y_l upper, y_r lower, y_r upper} */
int smfc_tr_wm_bounds_f(const smfc_real *c_lo, const smfc_real *c_hi, const smfc_real *f_lo,
                        const smfc_real *f_hi, size_t n, smfc_real no_fire_l,
                        smfc_real no_fire_r, smfc_real bounds[4]);

#ifdef __cplusplus
}
#endif

#endif /* SMFC_TR_H */
