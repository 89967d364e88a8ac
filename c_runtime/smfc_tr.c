/*
 * smfc_tr.c -- interval type-2 centre-of-sets type reducers; see smfc_tr.h.
 *
 * Each reducer is written once for y_l as a function of (x, f_lo, f_hi); y_r is the same
 * function on x = -c_hi, negated (y_r(c) = -y_l(-c); negation is exact). The step order
 * mirrors smfc_fmi/fuzzy/reducers.py, whose docstrings give the algorithms and the degenerate
 * cases; every sum runs over the same terms in the same order as there, so the float64 results
 * are the reference's bit for bit.
 *
 * Sorting (km, ekm, iasc, eiasc). The reference sorts each end with the stable
 * sorted(range(n), key=x): ascending x, ties in rule order. That is the strict total order of
 * the pairs (x, rule index) (`before`; slot.lam holds the rule index while sorting), so every
 * sort below gives exactly the reference's slots whatever order it starts from.
 *   y_l end (x = c_lo) in work[0..n): up to TR_SMALL rules, each rule is inserted as it is
 *     loaded (insertion sort); above, bucket_sort: one bucket per rule by linear interpolation
 *     between min x and max x, rules distributed in rule order, then an insertion pass that only
 *     has to order slots within a bucket (merge_sort when every x is equal or the bucket scale
 *     overflows).
 *   y_r end (x = -c_hi) in work[n..2n): built from the sorted y_l end in reverse, which for
 *     crisp consequents (c_lo = c_hi, the common case) is already the y_r order up to the order
 *     of ties and for intervals of similar width nearly so, and insertion sorted as it is built;
 *     past TR_MOVES slot moves (unrelated orders) the rules are sorted afresh as for y_l.
 * Every loop is bounded by n (insertion sorts by n^2 / 2 moves). Then one pass per sum, as in
 * the reference (polish_k evaluates y(k) and both of its difference sums in one pass).
 */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF /* no fused a*b+c (gcc ignores the pragma: -ffp-contract=off) */
#endif
#include "smfc_tr.h"

/* running sums (ekm, sortfree) are recomputed once their denominator falls below this share of
 * its peak since the last fresh evaluation (2^-10; bounds the cancellation to ~1e3 ulp) */
#define SMFC_TR_SHRINK SMFC_R(0.0009765625)

/* an end is sorted by insertion sort alone up to this many rules, else by bucket_sort */
#define TR_SMALL 32u
/* run length of the merge sort */
#define TR_RUN 12u
/* slot moves the y_r insertion sort accepts for its first i slots (of n) before the rules are
 * sorted afresh (a move costs more, and a misplaced slot is likely to move further, for large n) */
#define TR_MOVES(i, n) ((n) > 2u * TR_SMALL ? (i) / 2u + 16u : 2u * (i) + 16u)

/* ---- the (x, rule) order and the sorts ---- */

/* 1 if slot a sorts before slot b: a smaller x, or the same x and a smaller rule index */
static int before(const smfc_tr_slot_f *a, const smfc_tr_slot_f *b)
{
    return (a->x < b->x) || (!(b->x < a->x) && a->lam < b->lam);
}

/* `before` without branches (for the merge, whose outcomes are unpredictable) */
static size_t before_bf(const smfc_tr_slot_f *a, const smfc_tr_slot_f *b)
{
    return (size_t)(a->x < b->x) | ((size_t)!(b->x < a->x) & (size_t)(a->lam < b->lam));
}

/* insertion sort of r[0..n) by `before` */
static void insertion_sort(smfc_tr_slot_f *r, size_t n)
{
    size_t i;
    for (i = 1u; i < n; i++) {
        if (before(&r[i], &r[i - 1u])) {
            smfc_tr_slot_f v = r[i];
            size_t j = i;
            do {
                r[j] = r[j - 1u];
                j--;
            } while (j > 0 && before(&v, &r[j - 1u]));
            r[j] = v;
        }
    }
}

/* sort r[0..n) by `before`: insertion-sorted runs of TR_RUN, merged bottom-up through tmp[0..n) */
static void merge_sort(smfc_tr_slot_f *r, smfc_tr_slot_f *tmp, size_t n)
{
    size_t lo, i, width;
    smfc_tr_slot_f *src = r, *dst = tmp, *t;
    for (lo = 0; lo < n; lo += TR_RUN) {
        insertion_sort(r + lo, (n - lo > TR_RUN) ? TR_RUN : n - lo);
    }
    for (width = TR_RUN; width < n; width *= 2u) {
        for (lo = 0; lo < n; lo += 2u * width) {
            size_t mid = (n - lo > width) ? lo + width : n;
            size_t hi = (n - mid > width) ? mid + width : n;
            size_t a = lo, b = mid, o = lo;
            while (a < mid && b < hi) {
                size_t tb = before_bf(&src[b], &src[a]);
                dst[o++] = src[tb ? b : a];
                b += tb;
                a += 1u - tb;
            }
            while (a < mid) {
                dst[o++] = src[a++];
            }
            while (b < hi) {
                dst[o++] = src[b++];
            }
        }
        t = src;
        src = dst;
        dst = t;
    }
    if (src != r) {
        for (i = 0; i < n; i++) {
            r[i] = src[i];
        }
    }
}

/* r[0..n) = the rules (x = c or -c, f_lo, f_hi, rule index) sorted by `before`, by a bucket
 * pass then insertion sort: rule i goes to bucket floor((x_i - min x) * (n - 1) / (max x - min x)),
 * a non-decreasing function of x, in rule order, so only slots within a bucket can be out of
 * order. Returns 0 (r unspecified) when the range of x is 0 or not usable; tmp[0..n).lam
 * holds the bucket counts. */
static int bucket_sort(const smfc_real *c, int neg, const smfc_real *f_lo, const smfc_real *f_hi,
                       size_t n, smfc_tr_slot_f *r, smfc_tr_slot_f *tmp)
{
    size_t i, b, pos = 0;
    smfc_real lo = neg ? -c[0] : c[0], hi = lo, range, scale, top;
    for (i = 1u; i < n; i++) {
        smfc_real x = neg ? -c[i] : c[i];
        lo = x < lo ? x : lo;
        hi = x > hi ? x : hi;
    }
    range = hi - lo;
    top = (smfc_real)(n - 1u);
    scale = top / range;
    if (!(range > SMFC_R(0.0)) || !(scale > SMFC_R(0.0)) || !(scale * range <= top * SMFC_R(2.0))) {
        return 0; /* every x equal, range overflowed, or scale overflowed */
    }
    for (b = 0; b < n; b++) {
        tmp[b].lam = 0u;
    }
    for (i = 0; i < n; i++) {
        smfc_real t = ((neg ? -c[i] : c[i]) - lo) * scale;
        b = t < top ? (size_t)t : n - 1u;
        tmp[b].lam++;
    }
    for (b = 0; b < n; b++) { /* counts -> first position of each bucket */
        size_t k = tmp[b].lam;
        tmp[b].lam = (unsigned)pos;
        pos += k;
    }
    for (i = 0; i < n; i++) {
        smfc_real x = neg ? -c[i] : c[i], t = (x - lo) * scale;
        smfc_tr_slot_f *q;
        b = t < top ? (size_t)t : n - 1u;
        q = &r[tmp[b].lam++];
        q->x = x;
        q->f_lo = f_lo[i];
        q->f_hi = f_hi[i];
        q->lam = (unsigned)i;
    }
    insertion_sort(r, n);
    return 1;
}

/* r[0..n) = the rules (x = c or -c, f_lo, f_hi, rule index) in rule order, sorted by `before`
 * with bucket_sort, or merge_sort when that does not apply; tmp[0..n) scratch */
static void sort_rules(const smfc_real *c, int neg, const smfc_real *f_lo, const smfc_real *f_hi,
                       size_t n, smfc_tr_slot_f *r, smfc_tr_slot_f *tmp)
{
    size_t i;
    if (bucket_sort(c, neg, f_lo, f_hi, n, r, tmp)) {
        return;
    }
    for (i = 0; i < n; i++) {
        r[i].x = neg ? -c[i] : c[i];
        r[i].f_lo = f_lo[i];
        r[i].f_hi = f_hi[i];
        r[i].lam = (unsigned)i;
    }
    merge_sort(r, tmp, n);
}

/* r[0..n) = the y_l end: (x = c_lo, f_lo, f_hi, rule index) sorted; tmp[0..n) scratch */
static void sort_left(const smfc_real *c_lo, const smfc_real *f_lo, const smfc_real *f_hi,
                      size_t n, smfc_tr_slot_f *r, smfc_tr_slot_f *tmp)
{
    size_t i;
    if (n > TR_SMALL) {
        sort_rules(c_lo, 0, f_lo, f_hi, n, r, tmp);
        return;
    }
    for (i = 0; i < n; i++) { /* insert each rule as it is loaded (rule order: stable = `before`) */
        smfc_real x = c_lo[i];
        size_t j = i;
        while (j > 0 && x < r[j - 1u].x) {
            r[j] = r[j - 1u];
            j--;
        }
        r[j].x = x;
        r[j].f_lo = f_lo[i];
        r[j].f_hi = f_hi[i];
        r[j].lam = (unsigned)i;
    }
}

/* r[0..n) = the y_r end (x = -c_hi) sorted: built from the sorted y_l end l[0..n) in reverse and
 * insertion sorted as it is built. Once the first i slots needed more than TR_MOVES(i, n) slot
 * moves (the orders are too different for insertion sort), the rules are sorted afresh by
 * sort_rules, l being the scratch. */
static void sort_right(const smfc_real *c_hi, const smfc_real *f_lo, const smfc_real *f_hi,
                       smfc_tr_slot_f *l, smfc_tr_slot_f *r, size_t n)
{
    size_t i, moves = 0;
    for (i = 0; i < n; i++) {
        smfc_tr_slot_f v = l[n - 1u - i];
        size_t j = i;
        v.x = -c_hi[v.lam];
        if (j > 0 && before(&v, &r[j - 1u])) {
            do {
                r[j] = r[j - 1u];
                j--;
            } while (j > 0 && before(&v, &r[j - 1u]));
            moves += i - j;
            if (moves > TR_MOVES(i, n)) {
                sort_rules(c_hi, 1, f_lo, f_hi, n, r, l);
                return;
            }
        }
        r[j] = v;
    }
}

/* number of sorted x that are < y (the switch point k of 3.28; a tie takes f_lo); n >= 1 */
static size_t count_lt(const smfc_tr_slot_f *r, size_t n, smfc_real y)
{
    size_t base = 0, len = n;
    while (len > 1u) { /* r[0..base) < y; the answer is in [base, base + len] */
        size_t half = len / 2u;
        base = (r[base + half].x < y) ? base + half : base;
        len -= half;
    }
    return base + (size_t)(r[base].x < y);
}

/* numerator and denominator of y(k) (3.24): f_hi for the k smallest x, f_lo for the rest */
static void sums_k(const smfc_tr_slot_f *r, size_t n, size_t k, smfc_real *a, smfc_real *b)
{
    smfc_real sa = SMFC_R(0.0), sb = SMFC_R(0.0);
    size_t j, m = k < n ? k : n;
    for (j = 0; j < m; j++) {
        sa += r[j].x * r[j].f_hi;
        sb += r[j].f_hi;
    }
    for (; j < n; j++) {
        sa += r[j].x * r[j].f_lo;
        sb += r[j].f_lo;
    }
    *a = sa;
    *b = sb;
}

/* in one pass: a, b of y(k) and d[0], d[1] = sum_i w_i (x_j - x_i) over the selection of y(k)
 * for j = k and j = k - 1 (the sign of x_j - y(k) without forming y(k); 0 where j is out of
 * range) */
static void polish_sums(const smfc_tr_slot_f *r, size_t n, size_t k, smfc_real *a, smfc_real *b,
                        smfc_real d[2])
{
    smfc_real sa = SMFC_R(0.0), sb = SMFC_R(0.0), d0 = SMFC_R(0.0), d1 = SMFC_R(0.0);
    smfc_real x0 = k < n ? r[k].x : SMFC_R(0.0), x1 = k > 0 ? r[k - 1u].x : SMFC_R(0.0);
    size_t j, m = k < n ? k : n;
    for (j = 0; j < m; j++) {
        smfc_real x = r[j].x, w = r[j].f_hi;
        sa += x * w;
        sb += w;
        d0 += w * (x0 - x);
        d1 += w * (x1 - x);
    }
    for (; j < n; j++) {
        smfc_real x = r[j].x, w = r[j].f_lo;
        sa += x * w;
        sb += w;
        d0 += w * (x0 - x);
        d1 += w * (x1 - x);
    }
    *a = sa;
    *b = sb;
    d[0] = d0;
    d[1] = d1;
}

/* y(k) after moving k until x_{k-1} < y(k) <= x_k holds in difference form (at most N+1 moves;
 * a rounded y(k) rounds onto x_j when rule j outweighs the deciding rules by more than 1/eps) */
static smfc_real polish_k(const smfc_tr_slot_f *r, size_t n, size_t k)
{
    size_t it;
    smfc_real a, b, d[2];
    for (it = 0; it < n + 1u; it++) {
        polish_sums(r, n, k, &a, &b, d);
        if (k < n && d[0] < SMFC_R(0.0)) {
            k++;
            continue;
        }
        if (k > 0 && d[1] >= SMFC_R(0.0)) {
            smfc_real a1, b1;
            sums_k(r, n, k - 1u, &a1, &b1);
            if (b1 > SMFC_R(0.0)) {
                k--;
                continue;
            }
        }
        return a / b; /* a, b are y(k)'s */
    }
    sums_k(r, n, k, &a, &b);
    return a / b;
}

/* ---- iterative methods on a sorted end (y_l form) ---- */

static smfc_real km_sorted(const smfc_tr_slot_f *r, size_t n)
{
    size_t j, it, k, kp = n + 1u, ky = n + 1u; /* n+1: none */
    smfc_real a = SMFC_R(0.0), b = SMFC_R(0.0), y, yn;
    for (j = 0; j < n; j++) {
        smfc_real w = r[j].f_lo + r[j].f_hi;
        a += r[j].x * w;
        b += w;
    }
    y = a / b; /* b >= some f_hi > 0 */
    for (it = 0; it < n + 2u; it++) {
        k = count_lt(r, n, y);
        if (k == kp) {
            break;
        }
        kp = k;
        sums_k(r, n, k, &a, &b);
        if (b == SMFC_R(0.0)) {
            break;
        }
        yn = a / b;
        if (!(yn < y)) {
            if (ky > n) {
                ky = k;
            }
            break;
        }
        y = yn;
        ky = k;
    }
    if (ky > n) { /* y0 rounded onto the smallest fired x: that rule alone at f_hi */
        for (j = 0; j < n && !(r[j].f_hi > SMFC_R(0.0)); j++) {
        }
        ky = j + 1u;
    }
    return polish_k(r, n, ky);
}

static smfc_real ekm_sorted(const smfc_tr_slot_f *r, size_t n, size_t k0)
{
    size_t it, k = k0, kn;
    smfc_real a, b, peak;
    int fresh = 1;
    sums_k(r, n, k, &a, &b);
    if (!(b > SMFC_R(0.0))) { /* empty start selection: all upper firings */
        k = n;
        sums_k(r, n, k, &a, &b);
    }
    peak = b;
    for (it = 0; it < 2u * n + 4u; it++) {
        size_t lo, hi, j;
        smfc_real da = SMFC_R(0.0), db = SMFC_R(0.0), an, bn;
        kn = count_lt(r, n, a / b);
        if (kn == k) {
            if (fresh) {
                break;
            }
            sums_k(r, n, k, &a, &b);
            fresh = 1;
            peak = b;
            continue;
        }
        lo = kn > k ? k : kn;
        hi = kn > k ? kn : k;
        for (j = lo; j < hi; j++) {
            smfc_real dw = r[j].f_hi - r[j].f_lo;
            da += r[j].x * dw;
            db += dw;
        }
        if (kn > k) { /* (3.40)-(3.41) */
            an = a + da;
            bn = b + db;
        } else {
            an = a - da;
            bn = b - db;
        }
        if (bn > peak * SMFC_TR_SHRINK) {
            k = kn;
            a = an;
            b = bn;
            fresh = 0;
            if (b > peak) {
                peak = b;
            }
            continue;
        }
        sums_k(r, n, kn, &an, &bn); /* cancellation: recompute */
        if (!(bn > SMFC_R(0.0))) {  /* the move empties the selection: y(k) is the minimum */
            break;
        }
        k = kn;
        a = an;
        b = bn;
        fresh = 1;
        peak = bn;
    }
    return polish_k(r, n, k);
}

/* sum(x f_lo) and sum(f_lo) in sorted order */
static void lower_sums(const smfc_tr_slot_f *r, size_t n, smfc_real *a, smfc_real *b)
{
    smfc_real sa = SMFC_R(0.0), sb = SMFC_R(0.0);
    size_t j;
    for (j = 0; j < n; j++) {
        sa += r[j].x * r[j].f_lo;
        sb += r[j].f_lo;
    }
    *a = sa;
    *b = sb;
}

static smfc_real iasc_sorted(const smfc_tr_slot_f *r, size_t n)
{
    size_t j;
    smfc_real a, b, y;
    int have = 0;
    lower_sums(r, n, &a, &b);
    y = r[n - 1u].x;
    for (j = 0; j < n; j++) {
        smfc_real dw = r[j].f_hi - r[j].f_lo, xi = r[j].x;
        if (have && dw > SMFC_R(0.0) && xi > y) { /* a/b would increase */
            break;
        }
        a += xi * dw;
        b += dw;
        if (b > SMFC_R(0.0)) {
            y = a / b;
            have = 1;
        }
    }
    return y;
}


/* ---- sortfree (no sorting: the slots stay in rule order) ---- */

/* selector codes (slot.lam): lambda = 0, 1/2, 1. The current weight of rule j (f_lo, f_hi or
 * their mean) is kept in w[j].x, w = work + n. */
#define SF_LO 0u
#define SF_HALF 1u
#define SF_UP 2u

static void sf_sums(const smfc_tr_slot_f *r, const smfc_tr_slot_f *w, size_t n, smfc_real *num,
                    smfc_real *den)
{
    smfc_real a = SMFC_R(0.0), b = SMFC_R(0.0);
    size_t j;
    for (j = 0; j < n; j++) {
        a += r[j].x * w[j].x;
        b += w[j].x;
    }
    *num = a;
    *den = b;
}

/* move the smallest x not at f_hi below the estimate, or the largest x at f_hi at or above it,
 * across (difference form; at most N+1 moves; a move leaving no weight is refused). Returns 1
 * with the sums of the final selectors in num, den when the last pass saw them, else 0. */
static int sf_polish(smfc_tr_slot_f *r, smfc_tr_slot_f *w, size_t n, smfc_real *num,
                     smfc_real *den)
{
    size_t it, j, ju, jl;
    for (it = 0; it < n + 1u; it++) {
        smfc_real xl, xu, dl = SMFC_R(0.0), du = SMFC_R(0.0), a = SMFC_R(0.0), b = SMFC_R(0.0);
        ju = n;
        jl = n;
        for (j = 0; j < n; j++) {
            if (r[j].f_hi > r[j].f_lo) {
                if (r[j].lam == SF_UP) {
                    if (ju == n || r[j].x > r[ju].x) {
                        ju = j;
                    }
                } else if (jl == n || r[j].x < r[jl].x) {
                    jl = j;
                }
            }
        }
        xl = jl < n ? r[jl].x : SMFC_R(0.0);
        xu = ju < n ? r[ju].x : SMFC_R(0.0);
        for (j = 0; j < n; j++) { /* both difference sums and the sums, as separate chains */
            smfc_real wj = w[j].x, xj = r[j].x;
            dl += wj * (xl - xj);
            du += wj * (xu - xj);
            a += xj * wj;
            b += wj;
        }
        if (jl < n && dl < SMFC_R(0.0)) {
            r[jl].lam = SF_UP;
            w[jl].x = r[jl].f_hi;
        } else if (ju < n && du >= SMFC_R(0.0)) {
            smfc_real a1, b1;
            r[ju].lam = SF_LO;
            w[ju].x = r[ju].f_lo;
            sf_sums(r, w, n, &a1, &b1);
            if (!(b1 > SMFC_R(0.0))) {
                r[ju].lam = SF_UP;
                w[ju].x = r[ju].f_hi;
                *num = a;
                *den = b;
                return 1;
            }
        } else {
            *num = a;
            *den = b;
            return 1;
        }
    }
    return 0;
}

static smfc_real sortfree_left(const smfc_real *c, int neg, const smfc_real *f_lo,
                               const smfc_real *f_hi, size_t n, smfc_tr_slot_f *r)
{
    smfc_tr_slot_f *w = r + n;
    size_t j, sweep;
    smfc_real num = SMFC_R(0.0), den = SMFC_R(0.0);
    for (j = 0; j < n; j++) {
        r[j].x = neg ? -c[j] : c[j];
        r[j].f_lo = f_lo[j];
        r[j].f_hi = f_hi[j];
        r[j].lam = SF_HALF;
        w[j].x = (f_lo[j] + f_hi[j]) * SMFC_R(0.5);
    }
    for (sweep = 0; sweep < n + 2u; sweep++) {
        int valid, flipped = 0;
        smfc_real y, peak;
        sf_sums(r, w, n, &num, &den); /* step III */
        peak = den;
        valid = den > SMFC_R(0.0);
        y = valid ? num / den : SMFC_R(0.0);
        for (j = 0; j < n; j++) { /* step V */
            smfc_real xj = r[j].x, dw, nn, dn, wold, wnew;
            unsigned old = r[j].lam, nw = (!valid || xj < y) ? SF_UP : SF_LO;
            if (nw == old) {
                continue;
            }
            wold = w[j].x;
            wnew = nw == SF_UP ? r[j].f_hi : r[j].f_lo;
            r[j].lam = nw;
            w[j].x = wnew;
            dw = wnew - wold;
            nn = num + xj * dw;
            dn = den + dw;
            if (!(dn > peak * SMFC_TR_SHRINK)) {
                sf_sums(r, w, n, &nn, &dn);
                if (!(dn > SMFC_R(0.0))) { /* j carried the only weight: keep it */
                    r[j].lam = old;
                    w[j].x = wold;
                    continue;
                }
                peak = dn;
            }
            flipped = 1;
            num = nn;
            den = dn;
            if (den > peak) {
                peak = den;
            }
            valid = 1;
            y = num / den;
        }
        if (!flipped) {
            break;
        }
    }
    if (!sf_polish(r, w, n, &num, &den)) {
        sf_sums(r, w, n, &num, &den);
    }
    if (!(den > SMFC_R(0.0))) {
        for (j = 0; j < n; j++) {
            r[j].lam = SF_UP;
            w[j].x = r[j].f_hi;
        }
        sf_sums(r, w, n, &num, &den);
    }
    return num / den; /* (3.58) */
}

/* ---- closed forms ---- */

static smfc_real first_order_left(const smfc_real *c, int neg, const smfc_real *f_lo,
                                  const smfc_real *f_hi, size_t n)
{
    size_t j;
    smfc_real sa = SMFC_R(0.0), sb = SMFC_R(0.0), mean, num = SMFC_R(0.0), den = SMFC_R(0.0);
    for (j = 0; j < n; j++) {
        smfc_real xj = neg ? -c[j] : c[j];
        sa += f_hi[j] * xj;
        sb += f_hi[j];
    }
    mean = sa / sb;
    for (j = 0; j < n; j++) {
        smfc_real xj = neg ? -c[j] : c[j], m = xj - mean, u;
        if (m > SMFC_R(0.0)) {
            u = SMFC_R(2.0) * f_lo[j];
        } else if (m < SMFC_R(0.0)) {
            u = SMFC_R(2.0) * f_hi[j];
        } else {
            u = f_lo[j] + f_hi[j];
        }
        num += u * xj;
        den += u;
    }
    return den > SMFC_R(0.0) ? num / den : mean;
}

#define SMFC_TR_VALUE smfc_real
#define SMFC_TR_SLOT smfc_tr_slot_f
#include "smfc_tr_shared.h"

/* sum(x f_lo) and sum(f_lo) in sorted order (lower_sums), then the upward sweep */
SMFC_BODY smfc_real eiasc_on(const eiasc_end *e, size_t n)
{
    size_t j;
    smfc_real a = SMFC_R(0.0), b = SMFC_R(0.0), y;
    for (j = 0; j < n; j++) {
        a += end_x(e, j) * end_lo(e, j);
        b += end_lo(e, j);
    }
    y = end_x(e, n - 1u);
    for (j = 0; j < n; j++) {
        smfc_real dw = end_hi(e, j) - end_lo(e, j);
        a += end_x(e, j) * dw;
        b += dw;
        if (b > SMFC_R(0.0)) {
            y = a / b;
            if (j + 1u == n || y <= end_x(e, j + 1u)) {
                break;
            }
        }
    }
    return y;
}

static void wm_left(const smfc_real *c, int neg, const smfc_real *f_lo, const smfc_real *f_hi,
                    size_t n, smfc_real *lower, smfc_real *upper)
{
    size_t j;
    smfc_real x1, xm, s_lo = SMFC_R(0.0), s_hi = SMFC_R(0.0);
    smfc_real a0 = SMFC_R(0.0), am = SMFC_R(0.0), d = SMFC_R(0.0), p = SMFC_R(0.0);
    smfc_real q = SMFC_R(0.0), y0, yn, up, pq, corr;
    fired_extent(c, neg, f_hi, n, &x1, &xm);
    for (j = 0; j < n; j++) {
        smfc_real xj = neg ? -c[j] : c[j];
        s_lo += f_lo[j];
        s_hi += f_hi[j];
        a0 += f_lo[j] * xj;
        am += f_hi[j] * xj;
        d += f_hi[j] - f_lo[j];
    }
    if (s_lo == SMFC_R(0.0)) {
        *lower = x1;
        *upper = x1;
        return;
    }
    y0 = a0 / s_lo;
    yn = am / s_hi;
    up = y0 < yn ? y0 : yn;
    for (j = 0; j < n; j++) {
        smfc_real xj = neg ? -c[j] : c[j];
        p += f_lo[j] * (xj - x1);
        q += f_hi[j] * (xm - xj);
    }
    pq = p + q;
    corr = pq > SMFC_R(0.0) ? (d / s_hi) * (p / s_lo) * (q / pq) : SMFC_R(0.0);
    *lower = up - corr;
    *upper = up;
}

/* ---- public functions ---- */

/* the bodies of the methods stay out of line so that smfc_tr_reduce_f's frame is the
 * dispatcher's alone: a call pays the stack of the method it runs, not of all nine */
#if defined(__GNUC__)
#define TR_OUTLINE __attribute__((noinline))
#else
#define TR_OUTLINE
#endif

/* smfc_tr_check_f, and (cons 0: c_lo, c_hi unread) its firings' part alone for the ordered
 * path, whose constant consequents the generator validated (smfc_fmi/backends/base.py
 * consequent_order) */
SMFC_BODY int check_inputs(const smfc_real *c_lo, const smfc_real *c_hi, const smfc_real *f_lo,
                           const smfc_real *f_hi, size_t n, int cons)
{
    size_t i;
    int bad = 0, fired = 0;
    if (n == 0 || (cons && (c_lo == NULL || c_hi == NULL)) || f_lo == NULL || f_hi == NULL) {
        return SMFC_TR_INVALID;
    }
    for (i = 0; i < n; i++) { /* no early exit; integer compares of the bits */
        /* firings, their bits with -0.0 read as 0.0: as unsigned integers, valid firings
         * (finite, >= 0, f_lo <= f_hi) are exactly 0 <= lo <= hi < the exponent mask (a
         * negative value has the top bit, NaN and inf the whole exponent); f_hi > 0: hi != 0 */
        const smfc_key_f ul = smfc_real_bits_f(f_lo[i]), uh = smfc_real_bits_f(f_hi[i]);
        const smfc_key_f lo = ul == SMFC_KEY_ZERO ? 0u : ul, hi = uh == SMFC_KEY_ZERO ? 0u : uh;
        bad |= (lo > hi) | (hi >= SMFC_KEY_EXP);
        fired |= hi != 0u;
        if (cons) { /* consequents: finite, c_lo <= c_hi (their order keys) */
            const smfc_key_f cl = smfc_order_key_f(c_lo[i], &bad);
            bad |= cl > smfc_order_key_f(c_hi[i], &bad);
        }
    }
    if (bad) {
        return SMFC_TR_INVALID;
    }
    return fired ? SMFC_TR_OK : SMFC_TR_NO_FIRE;
}

int smfc_tr_check_f(const smfc_real *c_lo, const smfc_real *c_hi, const smfc_real *f_lo,
                    const smfc_real *f_hi, size_t n)
{
    return check_inputs(c_lo, c_hi, f_lo, f_hi, n, 1);
}

static int check_firings(const smfc_real *f_lo, const smfc_real *f_hi, size_t n)
{
    return check_inputs(NULL, NULL, f_lo, f_hi, n, 0);
}

static int check_consequents(const smfc_real *c_lo, const smfc_real *c_hi, size_t n)
{
    size_t i;
    smfc_real nf = SMFC_R(0.0);
    int bad = c_lo == NULL || c_hi == NULL;
    for (i = 0; !bad && i < n; i++) {
        nf += (c_lo[i] - c_lo[i]) + (c_hi[i] - c_hi[i]); /* 0, or NaN if one is not finite */
        bad |= c_lo[i] > c_hi[i];
    }
    return bad || !(nf == SMFC_R(0.0)) ? SMFC_TR_INVALID : SMFC_TR_OK;
}

int smfc_tr_warm_orders_f(const smfc_real *c_lo, const smfc_real *c_hi, size_t n,
                          unsigned short *order, smfc_tr_slot_f *work)
{
    return warm_orders(c_lo, c_hi, n, order, work);
}

/* validate; on anything but OK write the no_fire values */
static int begin(const smfc_real *c_lo, const smfc_real *c_hi, const smfc_real *f_lo,
                 const smfc_real *f_hi, size_t n, smfc_real no_fire_l, smfc_real no_fire_r,
                 int need_work, const smfc_tr_slot_f *work, smfc_real *y_l, smfc_real *y_r)
{
    int rc;
    if (y_l == NULL || y_r == NULL) {
        return SMFC_TR_INVALID;
    }
    rc = smfc_tr_check_f(c_lo, c_hi, f_lo, f_hi, n);
    if (rc == SMFC_TR_OK && need_work && work == NULL) {
        rc = SMFC_TR_INVALID;
    }
    if (rc != SMFC_TR_OK) {
        *y_l = no_fire_l;
        *y_r = no_fire_r;
    }
    return rc;
}

/* each method on valid inputs, writing *y_l, *y_r and returning SMFC_TR_OK (called last by
 * smfc_tr_reduce_f, so that the dispatcher's frame is gone while the method runs) */

/* km, ekm, iasc, eiasc: y_l on the sorted c_lo end, y_r on the sorted -c_hi end */
TR_OUTLINE static int sorted_sides(smfc_tr_method m, const smfc_real *c_lo, const smfc_real *c_hi,
                                   const smfc_real *f_lo, const smfc_real *f_hi, size_t n,
                                   smfc_tr_slot_f *work, smfc_real *y_l, smfc_real *y_r)
{
    smfc_real yl, yr;
    sort_left(c_lo, f_lo, f_hi, n, work, work + n);
    yl = on_sorted(m, work, n, 0);
    sort_right(c_hi, f_lo, f_hi, work, work + n, n);
    yr = -on_sorted(m, work + n, n, 1);
    *y_l = yl;
    *y_r = yr;
    return SMFC_TR_OK;
}

TR_OUTLINE static int sortfree_sides(const smfc_real *c_lo, const smfc_real *c_hi,
                                     const smfc_real *f_lo, const smfc_real *f_hi, size_t n,
                                     smfc_tr_slot_f *work, smfc_real *y_l, smfc_real *y_r)
{
    const smfc_real yl = sortfree_left(c_lo, 0, f_lo, f_hi, n, work);
    const smfc_real yr = -sortfree_left(c_hi, 1, f_lo, f_hi, n, work);
    *y_l = yl;
    *y_r = yr;
    return SMFC_TR_OK;
}

/* Nie-Tan (3.77) on the consequent midpoints */
TR_OUTLINE static int nt_sides(const smfc_real *c_lo, const smfc_real *c_hi,
                               const smfc_real *f_lo, const smfc_real *f_hi, size_t n,
                               smfc_real *y_l, smfc_real *y_r)
{
    smfc_real num = SMFC_R(0.0), den = SMFC_R(0.0), y;
    size_t j;
    for (j = 0; j < n; j++) {
        smfc_real cm = SMFC_R(0.5) * (c_lo[j] + c_hi[j]);
        smfc_real w = f_lo[j] + f_hi[j];
        num += cm * w;
        den += w;
    }
    y = num / den;
    *y_l = y;
    *y_r = y;
    return SMFC_TR_OK;
}

/* BMM (3.61) on the consequent midpoints, weight q */
TR_OUTLINE static int bmm_sides(const smfc_real *c_lo, const smfc_real *c_hi,
                                const smfc_real *f_lo, const smfc_real *f_hi, size_t n,
                                smfc_real q, smfc_real *y_l, smfc_real *y_r)
{
    smfc_real nl = SMFC_R(0.0), dl = SMFC_R(0.0), nh = SMFC_R(0.0), dh = SMFC_R(0.0), yh, y;
    size_t j;
    for (j = 0; j < n; j++) {
        smfc_real cm = SMFC_R(0.5) * (c_lo[j] + c_hi[j]);
        nl += cm * f_lo[j];
        dl += f_lo[j];
        nh += cm * f_hi[j];
        dh += f_hi[j];
    }
    yh = nh / dh;
    y = dl > SMFC_R(0.0) ? q * (nl / dl) + (SMFC_R(1.0) - q) * yh : yh;
    *y_l = y;
    *y_r = y;
    return SMFC_TR_OK;
}

/* first-order approximation of KM (3.83, 3.89) */
TR_OUTLINE static int first_order_sides(const smfc_real *c_lo, const smfc_real *c_hi,
                                        const smfc_real *f_lo, const smfc_real *f_hi, size_t n,
                                        smfc_real *y_l, smfc_real *y_r)
{
    const smfc_real yl = first_order_left(c_lo, 0, f_lo, f_hi, n);
    const smfc_real yr = -first_order_left(c_hi, 1, f_lo, f_hi, n);
    *y_l = yl;
    *y_r = yr;
    return SMFC_TR_OK;
}

int smfc_tr_wm_bounds_f(const smfc_real *c_lo, const smfc_real *c_hi, const smfc_real *f_lo,
                        const smfc_real *f_hi, size_t n, smfc_real no_fire_l,
                        smfc_real no_fire_r, smfc_real bounds[4])
{
    smfc_real yl, yr;
    int rc;
    if (bounds == NULL) {
        return SMFC_TR_INVALID;
    }
    rc = begin(c_lo, c_hi, f_lo, f_hi, n, no_fire_l, no_fire_r, 0, NULL, &yl, &yr);
    if (rc != SMFC_TR_OK) {
        wm_no_fire(bounds, yl, yr);
        return rc;
    }
    wm_sides(c_lo, c_hi, f_lo, f_hi, n, bounds);
    return SMFC_TR_OK;
}

/* Wu-Mendel: the midpoints of the bounds on y_l and on y_r */
TR_OUTLINE static int wm_mid(const smfc_real *c_lo, const smfc_real *c_hi, const smfc_real *f_lo,
                             const smfc_real *f_hi, size_t n, smfc_real *y_l, smfc_real *y_r)
{
    smfc_real b[4];
    wm_sides(c_lo, c_hi, f_lo, f_hi, n, b);
    *y_l = SMFC_R(0.5) * (b[0] + b[1]);
    *y_r = SMFC_R(0.5) * (b[2] + b[3]);
    return SMFC_TR_OK;
}

int smfc_tr_reduce_f(smfc_tr_method m, const smfc_real *c_lo, const smfc_real *c_hi,
                     const smfc_real *f_lo, const smfc_real *f_hi, size_t n, smfc_real q,
                     smfc_real no_fire_l, smfc_real no_fire_r, smfc_tr_slot_f *work,
                     smfc_real *y_l, smfc_real *y_r)
{
    const int sorting = (unsigned)m <= (unsigned)SMFC_TR_SORTFREE;
    int rc = begin(c_lo, c_hi, f_lo, f_hi, n, no_fire_l, no_fire_r, sorting, work, y_l, y_r);
    if (rc == SMFC_TR_OK && ((unsigned)m > (unsigned)SMFC_TR_WM ||
                             (m == SMFC_TR_BMM && !(q >= SMFC_R(0.0) && q <= SMFC_R(1.0))))) {
        *y_l = no_fire_l;
        *y_r = no_fire_r;
        rc = SMFC_TR_INVALID;
    }
    if (rc != SMFC_TR_OK) {
        return rc;
    }
    switch (m) {
    case SMFC_TR_SORTFREE:
        return sortfree_sides(c_lo, c_hi, f_lo, f_hi, n, work, y_l, y_r);
    case SMFC_TR_NT:
        return nt_sides(c_lo, c_hi, f_lo, f_hi, n, y_l, y_r);
    case SMFC_TR_BMM:
        return bmm_sides(c_lo, c_hi, f_lo, f_hi, n, q, y_l, y_r);
    case SMFC_TR_FIRST_ORDER:
        return first_order_sides(c_lo, c_hi, f_lo, f_hi, n, y_l, y_r);
    case SMFC_TR_WM:
        return wm_mid(c_lo, c_hi, f_lo, f_hi, n, y_l, y_r);
    default: /* km, ekm, iasc, eiasc: sorted here */
        return sorted_sides(m, c_lo, c_hi, f_lo, f_hi, n, work, y_l, y_r);
    }
}

int smfc_tr_reduce_ordered_f(smfc_tr_method m, const smfc_real *c_lo, const smfc_real *c_hi,
                             const smfc_real *f_lo, const smfc_real *f_hi, size_t n,
                             const unsigned short *order, smfc_real q, smfc_real no_fire_l,
                             smfc_real no_fire_r, smfc_tr_slot_f *work, smfc_real *y_l,
                             smfc_real *y_r)
{
    if (order == NULL || (unsigned)m > (unsigned)SMFC_TR_SORTFREE) {
        return smfc_tr_reduce_f(m, c_lo, c_hi, f_lo, f_hi, n, q, no_fire_l, no_fire_r, work, y_l,
                                y_r);
    }
    return reduce_given(m == SMFC_TR_SORTFREE ? SMFC_TR_EIASC : m, c_lo, c_hi, f_lo, f_hi, n, order, no_fire_l, no_fire_r, work, y_l,
                        y_r);
}
