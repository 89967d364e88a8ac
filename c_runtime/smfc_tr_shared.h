/*
 * smfc_tr_shared.h -- the parts of the type reducers that are the same in both arithmetics:
 * the dispatch of the four sorting methods (KM, EKM, IASC, EIASC) on one sorted end, and the
 * extent of the fired consequents (Wu-Mendel), and the sorting methods on ends whose order was
 * decided at generation (constant consequents: no sort in the step, no check of them). Private to smfc_tr.c and smfc_tr_q.c: each
 * defines SMFC_TR_VALUE (its number type) and SMFC_TR_SLOT (its slot type), km_sorted,
 * ekm_sorted, iasc_sorted, wm_left and check_firings, then includes this file once, then
 * defines eiasc_on (EIASC on one end, read through eiasc_end).
 */
#if !defined(SMFC_TR_VALUE) || !defined(SMFC_TR_SLOT)
#error "define SMFC_TR_VALUE and SMFC_TR_SLOT before including smfc_tr_shared.h"
#endif

#include <stdint.h>

/* what the including file defines (static): the four methods on one sorted end, and the
 * Wu-Mendel bounds [lower, upper] of y_l on x = c (x = -c when neg) */
static SMFC_TR_VALUE km_sorted(const SMFC_TR_SLOT *r, size_t n);
static SMFC_TR_VALUE ekm_sorted(const SMFC_TR_SLOT *r, size_t n, size_t k0);
static SMFC_TR_VALUE iasc_sorted(const SMFC_TR_SLOT *r, size_t n);
static void wm_left(const SMFC_TR_VALUE *c, int neg, const SMFC_TR_VALUE *f_lo,
                    const SMFC_TR_VALUE *f_hi, size_t n, SMFC_TR_VALUE *lower,
                    SMFC_TR_VALUE *upper);
/* one sorted end as EIASC reads it: the slots r, or (r NULL) the rules ord[0..n) of the
 * consequents c (x = -c when neg) and firings f_lo, f_hi, read where they are (the ordered
 * path: the values the loaded slots would hold, without the copy) */
typedef struct {
    const SMFC_TR_SLOT *r;
    const SMFC_TR_VALUE *c;
    const SMFC_TR_VALUE *f_lo;
    const SMFC_TR_VALUE *f_hi;
    const unsigned short *ord;
    int neg;
} eiasc_end;

SMFC_BODY SMFC_TR_VALUE end_x(const eiasc_end *e, size_t j)
{
    return e->r != NULL ? e->r[j].x : (e->neg ? -e->c[e->ord[j]] : e->c[e->ord[j]]);
}

SMFC_BODY SMFC_TR_VALUE end_lo(const eiasc_end *e, size_t j)
{
    return e->r != NULL ? e->r[j].f_lo : e->f_lo[e->ord[j]];
}

SMFC_BODY SMFC_TR_VALUE end_hi(const eiasc_end *e, size_t j)
{
    return e->r != NULL ? e->r[j].f_hi : e->f_hi[e->ord[j]];
}

/* EIASC on one end (the including file defines it after this file) */
static SMFC_TR_VALUE eiasc_on(const eiasc_end *e, size_t n);

static SMFC_TR_VALUE eiasc_sorted(const SMFC_TR_SLOT *r, size_t n)
{
    const eiasc_end e = { r, NULL, NULL, NULL, NULL, 0 };
    return eiasc_on(&e, n);
}

/* EIASC on the end whose rules ord[0..n) are in order, read in place (inlined: x = c or -c is
 * decided at each of the two calls) */
SMFC_BODY SMFC_TR_VALUE eiasc_given(const SMFC_TR_VALUE *c, int neg, const SMFC_TR_VALUE *f_lo,
                                    const SMFC_TR_VALUE *f_hi, const unsigned short *ord, size_t n)
{
    const eiasc_end e = { NULL, c, f_lo, f_hi, ord, neg };
    return eiasc_on(&e, n);
}
/* and the firings' part of the input check: OK, NO_FIRE or INVALID for f_lo, f_hi, n alone */
static int check_firings(const SMFC_TR_VALUE *f_lo, const SMFC_TR_VALUE *f_hi, size_t n);
/* and the consequents' part: OK or INVALID for c_lo, c_hi, n alone */
static int check_consequents(const SMFC_TR_VALUE *c_lo, const SMFC_TR_VALUE *c_hi, size_t n);

/* km, ekm, iasc or eiasc on one sorted end of valid inputs (right: the -c_hi end; EKM starts
 * there from its own k0, (3.36-3.42)) */
static SMFC_TR_VALUE on_sorted(smfc_tr_method m, const SMFC_TR_SLOT *r, size_t n, int right)
{
    switch (m) {
    case SMFC_TR_KM:
        return km_sorted(r, n);
    case SMFC_TR_EKM:
        return ekm_sorted(r, n, right ? SMFC_EKM_K0_RIGHT(n) : SMFC_EKM_K0_LEFT(n));
    case SMFC_TR_IASC:
        return iasc_sorted(r, n);
    default:
        return eiasc_sorted(r, n);
    }
}

/* smallest and largest x of the rules with f_hi > 0 (x = c, or -c on the y_r end); both 0
 * when none fires */
static void fired_extent(const SMFC_TR_VALUE *c, int neg, const SMFC_TR_VALUE *f_hi, size_t n,
                         SMFC_TR_VALUE *x1, SMFC_TR_VALUE *xm)
{
    SMFC_TR_VALUE lo = 0, hi = 0;
    int first = 1;
    size_t j;
    for (j = 0; j < n; j++) {
        const SMFC_TR_VALUE xj = neg ? -c[j] : c[j];
        if (f_hi[j] > 0) {
            lo = first || xj < lo ? xj : lo;
            hi = first || xj > hi ? xj : hi;
            first = 0;
        }
    }
    *x1 = lo;
    *xm = hi;
}

/* the four Wu-Mendel (2002) uncertainty bounds of valid inputs: [lower, upper] of y_l, then of y_r
 * (y_r = -y_l(-c_hi), so its bounds swap) */
static void wm_sides(const SMFC_TR_VALUE *c_lo, const SMFC_TR_VALUE *c_hi,
                     const SMFC_TR_VALUE *f_lo, const SMFC_TR_VALUE *f_hi, size_t n,
                     SMFC_TR_VALUE bounds[4])
{
    SMFC_TR_VALUE r_lo, r_hi;
    wm_left(c_lo, 0, f_lo, f_hi, n, &bounds[0], &bounds[1]);
    wm_left(c_hi, 1, f_lo, f_hi, n, &r_lo, &r_hi);
    bounds[2] = -r_hi;
    bounds[3] = -r_lo;
}

/* the bounds reported for inputs that are invalid or do not fire */
static void wm_no_fire(SMFC_TR_VALUE bounds[4], SMFC_TR_VALUE no_fire_l, SMFC_TR_VALUE no_fire_r)
{
    bounds[0] = no_fire_l;
    bounds[1] = no_fire_l;
    bounds[2] = no_fire_r;
    bounds[3] = no_fire_r;
}

/* r[0..n) = the rules in the order ord[0..n) (x = c, or -c when neg): one end loaded in the
 * order the generator sorted it to (ascending x, ties in rule order: the order the sorts of
 * the including file produce, so the slots are theirs exactly; lam, the rule index the sorts
 * break ties by, is not read by the four methods and is left unset) */
static void load_ordered(const SMFC_TR_VALUE *c, int neg, const SMFC_TR_VALUE *f_lo,
                         const SMFC_TR_VALUE *f_hi, const unsigned short *ord, size_t n,
                         SMFC_TR_SLOT *r)
{
    size_t j;
    for (j = 0; j < n; j++) {
        const unsigned i = ord[j];
        r[j].x = neg ? -c[i] : c[i];
        r[j].f_lo = f_lo[i];
        r[j].f_hi = f_hi[i];
    }
}

/* km, ekm, iasc or eiasc (m) on valid inputs whose two orders are given: order[0..n) sorts the
 * y_l end (x = c_lo), order[n..2n) the y_r end (x = -c_hi); work[0..n) holds one end at a time */
static void ordered_sides(smfc_tr_method m, const SMFC_TR_VALUE *c_lo, const SMFC_TR_VALUE *c_hi,
                          const SMFC_TR_VALUE *f_lo, const SMFC_TR_VALUE *f_hi,
                          const unsigned short *order, size_t n, SMFC_TR_SLOT *work,
                          SMFC_TR_VALUE *y_l, SMFC_TR_VALUE *y_r)
{
    SMFC_TR_VALUE yl;
    if (m == SMFC_TR_EIASC) { /* reads the firings in place through the orders: no copy */
        yl = eiasc_given(c_lo, 0, f_lo, f_hi, order, n);
        *y_r = -eiasc_given(c_hi, 1, f_lo, f_hi, order + n, n);
        *y_l = yl;
        return;
    }
    load_ordered(c_lo, 0, f_lo, f_hi, order, n, work);
    yl = on_sorted(m, work, n, 0);
    load_ordered(c_hi, 1, f_lo, f_hi, order + n, n, work);
    *y_r = -on_sorted(m, work, n, 1);
    *y_l = yl;
}

/* smfc_tr_reduce_ordered_*: km, ekm, iasc or eiasc (m) with the two orders given, on constant
 * consequents the generator validated (smfc_fmi/backends/base.py consequent_order): only the
 * firings are checked in the step; on anything but OK the no_fire values */
static int reduce_given(smfc_tr_method m, const SMFC_TR_VALUE *c_lo, const SMFC_TR_VALUE *c_hi,
                        const SMFC_TR_VALUE *f_lo, const SMFC_TR_VALUE *f_hi, size_t n,
                        const unsigned short *order, SMFC_TR_VALUE no_fire_l,
                        SMFC_TR_VALUE no_fire_r, SMFC_TR_SLOT *work, SMFC_TR_VALUE *y_l,
                        SMFC_TR_VALUE *y_r)
{
    int rc;
    if (y_l == NULL || y_r == NULL) {
        return SMFC_TR_INVALID;
    }
    rc = check_firings(f_lo, f_hi, n);
    if (rc == SMFC_TR_OK && (c_lo == NULL || c_hi == NULL || work == NULL)) {
        rc = SMFC_TR_INVALID;
    }
    if (rc != SMFC_TR_OK) {
        *y_l = no_fire_l;
        *y_r = no_fire_r;
        return rc;
    }
    ordered_sides(m, c_lo, c_hi, f_lo, f_hi, order, n, work, y_l, y_r);
    return SMFC_TR_OK;
}

/* 1 when order[0..2n) holds two permutations of 0..n-1: n <= 32 one pass of bit masks (n
 * values below n that set all n bits are each there once), else marks in work[0..n).lam */
static int orders_valid(const unsigned short *order, size_t n, SMFC_TR_SLOT *work)
{
    size_t h, j;
    if (n <= 32u) {
        const uint32_t all = n == 32u ? 0xFFFFFFFFu : ((uint32_t)1 << n) - 1u;
        uint32_t lo = 0u, hi = 0u;
        unsigned bad = 0u;
        for (j = 0; j < n; j++) {
            bad |= (unsigned)(order[j] >= n) | (unsigned)(order[n + j] >= n);
            lo |= (uint32_t)1 << (order[j] & 31u);
            hi |= (uint32_t)1 << (order[n + j] & 31u);
        }
        return bad == 0u && lo == all && hi == all;
    }
    for (h = 0; h < 2u; h++) {
        for (j = 0; j < n; j++) {
            work[j].lam = 0u;
        }
        for (j = 0; j < n; j++) {
            const size_t r = order[h * n + j];
            if (r >= n || work[r].lam != 0u) {
                return 0;
            }
            work[r].lam = 1u;
        }
    }
    return 1;
}

/* ord[0..n) insertion-sorted by ascending (x, rule), x = c[rule] (-c[rule] when neg): the
 * order the sorts of the including file give, reached from the previous step's order in
 * about n comparisons when few consequents crossed since */
static void insert_sorted(const SMFC_TR_VALUE *c, int neg, unsigned short *ord, size_t n)
{
    size_t j;
    for (j = 1; j < n; j++) {
        const unsigned short r = ord[j];
        const SMFC_TR_VALUE x = neg ? -c[r] : c[r];
        size_t k = j;
        while (k > 0) {
            const unsigned short p = ord[k - 1u];
            const SMFC_TR_VALUE xp = neg ? -c[p] : c[p];
            if (xp < x || (xp == x && p < r)) {
                break;
            }
            ord[k] = p;
            k--;
        }
        ord[k] = r;
    }
}

/* smfc_tr_warm_orders_*: the two orders of run-time consequents (controller states) for
 * smfc_tr_reduce_ordered_*, re-sorted from the previous step's (the instance keeps them):
 * INVALID (orders untouched) when the consequents fail the reducer's check, so that the
 * caller reduces without orders and gets the reducer's refusal; orders that are not two
 * permutations (a restored instance) restart from rule order: the result never depends on
 * the orders' previous contents, only its cost */
static int warm_orders(const SMFC_TR_VALUE *c_lo, const SMFC_TR_VALUE *c_hi, size_t n,
                       unsigned short *order, SMFC_TR_SLOT *work)
{
    size_t j;
    if (order == NULL || work == NULL || n == 0 || n > 65535u ||
        check_consequents(c_lo, c_hi, n) != SMFC_TR_OK) {
        return SMFC_TR_INVALID;
    }
    if (!orders_valid(order, n, work)) {
        for (j = 0; j < n; j++) {
            order[j] = (unsigned short)j;
            order[n + j] = (unsigned short)j;
        }
    }
    insert_sorted(c_lo, 0, order, n);
    insert_sorted(c_hi, 1, order + n, n);
    return SMFC_TR_OK;
}

#undef SMFC_TR_VALUE
#undef SMFC_TR_SLOT
