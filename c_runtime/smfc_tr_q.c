/*
 * smfc_tr_q.c -- fixed-point type reducers; see smfc_tr_q.h.
 *
 * As in smfc_tr.c every reducer is written once for y_l as a function of (x, f_lo, f_hi);
 * y_r is the same function on x = -c_hi, negated (exact: |c| < 2^31). Weights are the Q2.30
 * firings themselves (km, ekm, iasc, eiasc, first_order, wm) or, for the sorting-free
 * selectors lambda = 0, 1/2, 1, the doubled weights 2 f_lo, f_lo + f_hi, 2 f_hi (a ratio
 * num / den is scale free). Bounds used below: |x| <= X with X n < 2^31 (checked), w <= 2^31,
 * so |sum(w x)| < 2^62, |x * den| < 2^62 and den < 2^43.
 */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF /* integer code; the pragma for uniformity (gcc ignores it) */
#endif
#include "smfc_tr_q.h"

#define SF_LO 0u   /* s = -1: f_lo */
#define SF_HALF 1u /* s = 0: (f_lo + f_hi) / 2 */
#define SF_UP 2u   /* s = +1: f_hi */

/* ---- exact helpers ---- */

/* num / den rounded to nearest, ties away from zero, den > 0, |num| < 2^63 (one out-of-line
 * copy for the many call sites below) */
static int64_t qdiv64(int64_t num, int64_t den)
{
    return smfc_rdiv_q(num, den);
}

static smfc_q qdiv(int64_t num, int64_t den)
{
    return smfc_narrow_q(qdiv64(num, den));
}

/* 1 when x < num / den (den > 0), exactly */
static int lt(smfc_q x, int64_t num, int64_t den)
{
    return (int64_t)x * den < num;
}

/* num / den in Q2.30 for 0 <= num <= den, den > 0 (operands scaled below 2^33 first:
 * relative error < 2^-32) */
static int64_t ratio30(int64_t num, int64_t den)
{
    uint64_t n = (uint64_t)num;
    uint64_t d = (uint64_t)den;
    while (d >= ((uint64_t)1 << 33u)) {
        n >>= 1u;
        d >>= 1u;
    }
    if (d == 0u) {
        return 0;
    }
    return (int64_t)(((n << 30u) + d / 2u) / d);
}

/* ---- sorting (km, ekm, iasc, eiasc): ascending x, ties in rule order ---- */

static int before(const smfc_tr_slot_q *a, const smfc_tr_slot_q *b)
{
    return (a->x < b->x) || (a->x == b->x && a->lam < b->lam);
}

/* r[0..n) = (x, f_lo, f_hi, rule) sorted by `before` (insertion sort, <= n^2/2 moves) */
static void load_sorted(const smfc_q *c, int neg, const smfc_q *f_lo, const smfc_q *f_hi,
                        size_t n, smfc_tr_slot_q *r)
{
    size_t i;
    for (i = 0; i < n; i++) {
        smfc_tr_slot_q v;
        size_t j = i;
        v.x = neg ? -c[i] : c[i];
        v.f_lo = f_lo[i];
        v.f_hi = f_hi[i];
        v.lam = (uint32_t)i;
        while (j > 0 && before(&v, &r[j - 1u])) {
            r[j] = r[j - 1u];
            j--;
        }
        r[j] = v;
    }
}

/* number of sorted x below num / den (the switch point k of 3.28; a tie takes f_lo) */
static size_t count_lt(const smfc_tr_slot_q *r, size_t n, int64_t num, int64_t den)
{
    size_t lo = 0, hi = n; /* r[0..lo) < y, r[hi..n) >= y */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2u;
        if (lt(r[mid].x, num, den)) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return lo;
}

/* numerator and denominator of y(k) (3.24): f_hi for the k smallest x, f_lo for the rest */
static void sums_k(const smfc_tr_slot_q *r, size_t n, size_t k, int64_t *a, int64_t *b)
{
    int64_t sa = 0, sb = 0;
    size_t j;
    for (j = 0; j < n; j++) {
        const int64_t w = j < k ? r[j].f_hi : r[j].f_lo;
        sa += w * r[j].x;
        sb += w;
    }
    *a = sa;
    *b = sb;
}

/* y(k) after moving k until x_{k-1} < y(k) <= x_k (exact; at most N+1 moves) */
static smfc_q polish_k(const smfc_tr_slot_q *r, size_t n, size_t k)
{
    size_t it;
    int64_t a, b;
    for (it = 0; it < n + 1u; it++) {
        sums_k(r, n, k, &a, &b);
        if (k < n && lt(r[k].x, a, b)) {
            k++;
            continue;
        }
        if (k > 0 && !lt(r[k - 1u].x, a, b)) {
            int64_t a1, b1;
            sums_k(r, n, k - 1u, &a1, &b1);
            if (b1 > 0) {
                k--;
                continue;
            }
        }
        break;
    }
    sums_k(r, n, k, &a, &b);
    return qdiv(a, b);
}

static smfc_q km_sorted(const smfc_tr_slot_q *r, size_t n)
{
    size_t j, it, k, kp = n + 1u, ky = n + 1u;
    int64_t a = 0, b = 0, an, bn;
    for (j = 0; j < n; j++) {
        const int64_t w = (int64_t)r[j].f_lo + r[j].f_hi;
        a += w * r[j].x;
        b += w;
    }
    for (it = 0; it < n + 2u; it++) {
        k = count_lt(r, n, a, b);
        if (k == kp) {
            break;
        }
        kp = k;
        sums_k(r, n, k, &an, &bn);
        if (bn == 0) {
            break;
        }
        a = an;
        b = bn;
        ky = k;
    }
    if (ky > n) { /* every x below y0 unfired: the smallest fired x alone at f_hi */
        for (j = 0; j < n && !(r[j].f_hi > 0); j++) {
        }
        ky = j + 1u;
    }
    return polish_k(r, n, ky);
}

static smfc_q ekm_sorted(const smfc_tr_slot_q *r, size_t n, size_t k0)
{
    size_t it, k = k0;
    int64_t a, b;
    sums_k(r, n, k, &a, &b);
    if (!(b > 0)) { /* empty start selection: all upper firings */
        k = n;
        sums_k(r, n, k, &a, &b);
    }
    for (it = 0; it < 2u * n + 4u; it++) {
        const size_t kn = count_lt(r, n, a, b);
        size_t lo, hi, j;
        int64_t da = 0, db = 0, an, bn;
        if (kn == k) {
            break;
        }
        lo = kn > k ? k : kn;
        hi = kn > k ? kn : k;
        for (j = lo; j < hi; j++) {
            const int64_t dw = (int64_t)r[j].f_hi - r[j].f_lo;
            da += dw * r[j].x;
            db += dw;
        }
        an = kn > k ? a + da : a - da; /* (3.40)-(3.41), exact */
        bn = kn > k ? b + db : b - db;
        if (!(bn > 0)) {
            break;
        }
        k = kn;
        a = an;
        b = bn;
    }
    return polish_k(r, n, k);
}

static smfc_q iasc_sorted(const smfc_tr_slot_q *r, size_t n)
{
    size_t j;
    int64_t a = 0, b = 0, ya = r[n - 1u].x, yb = 1;
    int have = 0;
    for (j = 0; j < n; j++) {
        a += (int64_t)r[j].f_lo * r[j].x;
        b += r[j].f_lo;
    }
    for (j = 0; j < n; j++) {
        const int64_t dw = (int64_t)r[j].f_hi - r[j].f_lo;
        if (have && dw > 0 && (int64_t)r[j].x * yb > ya) { /* x_j > y: a/b would increase */
            break;
        }
        a += dw * r[j].x;
        b += dw;
        if (b > 0) {
            ya = a;
            yb = b;
            have = 1;
        }
    }
    return qdiv(ya, yb);
}


/* ---- sorting-free (3.51-3.58) ----
 * Selector lambda_j = (1 + s_j) / 2 with s_j in {-1, 0, +1} (lower, half, upper firing); with
 * the doubled weights W_j = f_lo + f_hi + s_j h_j, h_j = f_hi - f_lo, a flip from s to s' adds
 * (s' - s) h_j to den and (s' - s) h_j x_j to num. The slot keeps x, f_lo, h (in f_hi) and
 * s + 1 (in lam). */

static smfc_q sortfree_left(const smfc_q *c, int neg, const smfc_q *f_lo,
                            const smfc_q *f_hi, size_t n, smfc_tr_slot_q *r)
{
    size_t j, sweep;
    int64_t num = 0, den = 0;
    for (j = 0; j < n; j++) {
        const int64_t w = (int64_t)f_lo[j] + f_hi[j]; /* <= 2^31 */
        r[j].x = neg ? -c[j] : c[j];
        r[j].f_lo = f_lo[j];
        r[j].f_hi = f_hi[j] - f_lo[j];
        r[j].lam = SF_HALF;
        num += w * r[j].x;
        den += w;
    }
    for (sweep = 0; sweep < n + 2u; sweep++) {
        int flipped = 0;
        /* den > 0 throughout (a fired rule; flips leaving no weight are refused), and the
         * running sums are exact: step III's fresh sums equal them */
        for (j = 0; j < n; j++) { /* step V */
            const uint32_t nw = lt(r[j].x, num, den) ? SF_UP : SF_LO;
            int64_t dw;
            if (nw == r[j].lam) {
                continue;
            }
            dw = (int64_t)((int)nw - (int)r[j].lam) * r[j].f_hi;
            if (!(den + dw > 0)) { /* j carried the only weight: keep it */
                continue;
            }
            r[j].lam = nw;
            num += dw * r[j].x;
            den += dw;
            flipped = 1;
        }
        if (!flipped) {
            break;
        }
    }
    /* the sweeps ended at their fixed point: the exact estimate never rises (a flip adds
     * weight below it or removes weight at or above it), so after the first sweep only
     * f_hi -> f_lo flips remain, at most one per rule, and one of the N + 2 sweeps flips
     * nothing. Every rule with x < y is at f_hi, every other one is not (or carries the only
     * weight): the float code's polish has nothing to move here. */
    return qdiv(num, den); /* (3.58) */
}

/* ---- closed forms ---- */

static smfc_q first_order_left(const smfc_q *c, int neg, const smfc_q *f_lo,
                               const smfc_q *f_hi, size_t n)
{
    size_t j;
    int64_t sa = 0, sb = 0, num = 0, den = 0;
    for (j = 0; j < n; j++) {
        sa += (int64_t)f_hi[j] * (neg ? -c[j] : c[j]);
        sb += f_hi[j];
    }
    for (j = 0; j < n; j++) { /* m_j = x_j - mean by its sign: x_j sb - sa */
        const smfc_q xj = neg ? -c[j] : c[j];
        const int64_t m = (int64_t)xj * sb - sa;
        const int64_t u = m > 0 ? 2 * (int64_t)f_lo[j]
                                : (m < 0 ? 2 * (int64_t)f_hi[j] : (int64_t)f_lo[j] + f_hi[j]);
        num += u * xj;
        den += u;
    }
    return den > 0 ? qdiv(num, den) : qdiv(sa, sb);
}

#define SMFC_TR_VALUE smfc_q
#define SMFC_TR_SLOT smfc_tr_slot_q
#include "smfc_tr_shared.h"

SMFC_BODY smfc_q eiasc_on(const eiasc_end *e, size_t n)
{
    size_t j;
    int64_t a = 0, b = 0, ya = end_x(e, n - 1u), yb = 1;
    for (j = 0; j < n; j++) {
        a += (int64_t)end_lo(e, j) * end_x(e, j);
        b += end_lo(e, j);
    }
    for (j = 0; j < n; j++) {
        const int64_t dw = (int64_t)end_hi(e, j) - end_lo(e, j);
        a += dw * end_x(e, j);
        b += dw;
        if (b > 0) {
            ya = a;
            yb = b;
            if (j + 1u == n || a <= (int64_t)end_x(e, j + 1u) * b) { /* y <= x_{j+1} */
                break;
            }
        }
    }
    return qdiv(ya, yb);
}

static void wm_left(const smfc_q *c, int neg, const smfc_q *f_lo, const smfc_q *f_hi,
                    size_t n, smfc_q *lower, smfc_q *upper)
{
    size_t j;
    smfc_q x1, xm, y0, yn, up;
    int64_t s_lo = 0, s_hi = 0, a0 = 0, am = 0, d = 0, p = 0, q = 0, r13, corr;
    fired_extent(c, neg, f_hi, n, &x1, &xm);
    for (j = 0; j < n; j++) {
        const smfc_q xj = neg ? -c[j] : c[j];
        s_lo += f_lo[j];
        s_hi += f_hi[j];
        a0 += (int64_t)f_lo[j] * xj;
        am += (int64_t)f_hi[j] * xj;
        d += (int64_t)f_hi[j] - f_lo[j];
    }
    if (s_lo == 0) {
        *lower = x1;
        *upper = x1;
        return;
    }
    y0 = qdiv(a0, s_lo);
    yn = qdiv(am, s_hi);
    up = y0 < yn ? y0 : yn;
    for (j = 0; j < n; j++) {
        const smfc_q xj = neg ? -c[j] : c[j];
        p += (int64_t)f_lo[j] * ((int64_t)xj - x1);
        q += (int64_t)f_hi[j] * ((int64_t)xm - xj);
    }
    /* (d / s_hi) (p / s_lo) (q / (p + q)): two ratios in Q2.30, the mean offset p / s_lo raw */
    corr = 0;
    if (p + q > 0) {
        r13 = smfc_round_shr_q(ratio30(d, s_hi) * ratio30(q, p + q), 30u);
        corr = smfc_round_shr_q(r13 * qdiv64(p, s_lo), 30u);
    }
    *lower = smfc_narrow_q((int64_t)up - corr);
    *upper = up;
}

/* ---- public functions ---- */

/* OK, NO_FIRE or INVALID for the inputs (see the header); cons 0: the firings' part alone
 * (c_lo, c_hi unread), for the ordered path, whose constant consequents the generator
 * validated (smfc_fmi/backends/base.py consequent_order); inlined into both, so that the
 * firings' check carries no consequent work (about 20 cycles a rule less on the Cortex-M3) */
SMFC_BODY int check_inputs(const smfc_q *c_lo, const smfc_q *c_hi, const smfc_q *f_lo,
                           const smfc_q *f_hi, size_t n, int cons)
{
    size_t i;
    int ok = 1, fired = 0;
    smfc_q cmin = 0, cmax = 0;
    int64_t maxabs;
    if (n == 0 || n > SMFC_TR_MAX_RULES_Q || (cons && (c_lo == NULL || c_hi == NULL)) ||
        f_lo == NULL || f_hi == NULL) {
        return SMFC_TR_INVALID;
    }
    for (i = 0; i < n; i++) { /* no early exit: one predictable loop */
        const smfc_q cl = cons ? c_lo[i] : 0, ch = cons ? c_hi[i] : 0, fl = f_lo[i], fh = f_hi[i];
        ok &= (cl <= ch) & (fl >= 0) & (fl <= fh) & (fh <= SMFC_Q30_ONE);
        cmin = cl < cmin ? cl : cmin;
        cmax = ch > cmax ? ch : cmax;
        fired |= fh > 0;
    }
    maxabs = -(int64_t)cmin > (int64_t)cmax ? -(int64_t)cmin : (int64_t)cmax;
    if (!ok || maxabs * (int64_t)n >= ((int64_t)1 << 31)) {
        return SMFC_TR_INVALID;
    }
    return fired ? SMFC_TR_OK : SMFC_TR_NO_FIRE;
}

static int check(const smfc_q *c_lo, const smfc_q *c_hi, const smfc_q *f_lo, const smfc_q *f_hi,
                 size_t n)
{
    return check_inputs(c_lo, c_hi, f_lo, f_hi, n, 1);
}

static int check_firings(const smfc_q *f_lo, const smfc_q *f_hi, size_t n)
{
    return check_inputs(NULL, NULL, f_lo, f_hi, n, 0);
}

static int check_consequents(const smfc_q *c_lo, const smfc_q *c_hi, size_t n)
{
    size_t i;
    int ok = c_lo != NULL && c_hi != NULL && n <= SMFC_TR_MAX_RULES_Q;
    int64_t maxabs = 0;
    for (i = 0; ok && i < n; i++) {
        const int64_t a = -(int64_t)c_lo[i] > (int64_t)c_hi[i] ? -(int64_t)c_lo[i] : c_hi[i];
        ok &= c_lo[i] <= c_hi[i];
        maxabs = a > maxabs ? a : maxabs;
    }
    return ok && maxabs * (int64_t)n < ((int64_t)1 << 31) ? SMFC_TR_OK : SMFC_TR_INVALID;
}

int smfc_tr_warm_orders_q(const smfc_q *c_lo, const smfc_q *c_hi, size_t n,
                          unsigned short *order, smfc_tr_slot_q *work)
{
    return warm_orders(c_lo, c_hi, n, order, work);
}

int smfc_tr_wm_bounds_q(const smfc_q *c_lo, const smfc_q *c_hi, const smfc_q *f_lo,
                        const smfc_q *f_hi, size_t n, smfc_q no_fire_l, smfc_q no_fire_r,
                        smfc_q bounds[4])
{
    int rc;
    if (bounds == NULL) {
        return SMFC_TR_INVALID;
    }
    rc = check(c_lo, c_hi, f_lo, f_hi, n);
    if (rc != SMFC_TR_OK) {
        wm_no_fire(bounds, no_fire_l, no_fire_r);
        return rc;
    }
    wm_sides(c_lo, c_hi, f_lo, f_hi, n, bounds);
    return SMFC_TR_OK;
}

int smfc_tr_reduce_q(smfc_tr_method m, const smfc_q *c_lo, const smfc_q *c_hi,
                     const smfc_q *f_lo, const smfc_q *f_hi, size_t n, smfc_q q,
                     smfc_q no_fire_l, smfc_q no_fire_r, smfc_tr_slot_q *work, smfc_q *y_l,
                     smfc_q *y_r)
{
    const int sorting = m == SMFC_TR_KM || m == SMFC_TR_EKM || m == SMFC_TR_IASC ||
                        m == SMFC_TR_EIASC || m == SMFC_TR_SORTFREE;
    int rc;
    if (y_l == NULL || y_r == NULL) {
        return SMFC_TR_INVALID;
    }
    rc = check(c_lo, c_hi, f_lo, f_hi, n);
    if (rc == SMFC_TR_OK && ((sorting && work == NULL) || (unsigned)m > (unsigned)SMFC_TR_WM ||
                              (m == SMFC_TR_BMM && !(q >= 0 && q <= SMFC_Q30_ONE)))) {
        rc = SMFC_TR_INVALID;
    }
    if (rc != SMFC_TR_OK) {
        *y_l = no_fire_l;
        *y_r = no_fire_r;
        return rc;
    }
    switch (m) {
    case SMFC_TR_SORTFREE: {
        const smfc_q yl = sortfree_left(c_lo, 0, f_lo, f_hi, n, work);
        *y_r = -sortfree_left(c_hi, 1, f_lo, f_hi, n, work);
        *y_l = yl;
        return SMFC_TR_OK;
    }
    case SMFC_TR_NT: { /* (3.77) on the doubled midpoints c_lo + c_hi */
        int64_t num = 0, den = 0;
        size_t j;
        for (j = 0; j < n; j++) {
            const int64_t w = (int64_t)f_lo[j] + f_hi[j];
            num += w * ((int64_t)c_lo[j] + c_hi[j]);
            den += 2 * w;
        }
        *y_l = qdiv(num, den);
        *y_r = *y_l;
        return SMFC_TR_OK;
    }
    case SMFC_TR_BMM: { /* (3.61): q y_lo + (1 - q) y_hi, both rounded, then mixed */
        int64_t nl = 0, dl = 0, nh = 0, dh = 0;
        smfc_q yh;
        size_t j;
        for (j = 0; j < n; j++) {
            const int64_t cm = (int64_t)c_lo[j] + c_hi[j];
            nl += cm * f_lo[j];
            dl += 2 * (int64_t)f_lo[j];
            nh += cm * f_hi[j];
            dh += 2 * (int64_t)f_hi[j];
        }
        yh = qdiv(nh, dh);
        *y_l = dl > 0 ? smfc_narrow_q(smfc_round_shr_q((int64_t)q * qdiv(nl, dl) +
                                                    (int64_t)(SMFC_Q30_ONE - q) * yh, 30u))
                      : yh;
        *y_r = *y_l;
        return SMFC_TR_OK;
    }
    case SMFC_TR_FIRST_ORDER: {
        const smfc_q yl = first_order_left(c_lo, 0, f_lo, f_hi, n);
        *y_r = -first_order_left(c_hi, 1, f_lo, f_hi, n);
        *y_l = yl;
        return SMFC_TR_OK;
    }
    case SMFC_TR_WM: {
        smfc_q b[4];
        (void)smfc_tr_wm_bounds_q(c_lo, c_hi, f_lo, f_hi, n, no_fire_l, no_fire_r, b);
        *y_l = (smfc_q)smfc_round_shr_q((int64_t)b[0] + b[1], 1u);
        *y_r = (smfc_q)smfc_round_shr_q((int64_t)b[2] + b[3], 1u);
        return SMFC_TR_OK;
    }
    default: { /* the sorting methods: y_l on c_lo, then y_r on -c_hi in the same work */
        smfc_q yl;
        load_sorted(c_lo, 0, f_lo, f_hi, n, work);
        yl = on_sorted(m, work, n, 0);
        load_sorted(c_hi, 1, f_lo, f_hi, n, work);
        *y_r = -on_sorted(m, work, n, 1);
        *y_l = yl;
        return SMFC_TR_OK;
    }
    }
}

int smfc_tr_reduce_ordered_q(smfc_tr_method m, const smfc_q *c_lo, const smfc_q *c_hi,
                             const smfc_q *f_lo, const smfc_q *f_hi, size_t n,
                             const unsigned short *order, smfc_q q, smfc_q no_fire_l,
                             smfc_q no_fire_r, smfc_tr_slot_q *work, smfc_q *y_l, smfc_q *y_r)
{
    if (order == NULL || (unsigned)m > (unsigned)SMFC_TR_SORTFREE) {
        return smfc_tr_reduce_q(m, c_lo, c_hi, f_lo, f_hi, n, q, no_fire_l, no_fire_r, work, y_l,
                                y_r);
    }
    /* the exact methods give the same raw value (smfc_tr_q.h): sortfree runs EIASC here */
    return reduce_given(m == SMFC_TR_SORTFREE ? SMFC_TR_EIASC : m, c_lo, c_hi, f_lo, f_hi, n,
                        order, no_fire_l, no_fire_r, work, y_l, y_r);
}

int smfc_tr_reduce_fired_q(smfc_tr_method m, const smfc_q *c_lo, const smfc_q *c_hi,
                           const smfc_q *f_lo, const smfc_q *f_hi, size_t n,
                           const unsigned short *order, smfc_q q, smfc_q no_fire_l,
                           smfc_q no_fire_r, smfc_tr_slot_q *work, smfc_q *y_l, smfc_q *y_r)
{
    (void)q;
    if ((unsigned)m > (unsigned)SMFC_TR_SORTFREE || order == NULL) { /* no order to take */
        if (y_l != NULL && y_r != NULL) {
            *y_l = no_fire_l;
            *y_r = no_fire_r;
        }
        return SMFC_TR_INVALID;
    }
    if (work == NULL || c_lo == NULL || c_hi == NULL || y_l == NULL || y_r == NULL || n == 0 ||
        n > SMFC_TR_MAX_RULES_Q) { /* the checked path (it refuses these) */
        return reduce_given(m == SMFC_TR_SORTFREE ? SMFC_TR_EIASC : m, c_lo, c_hi, f_lo, f_hi, n,
                            order, no_fire_l, no_fire_r, work, y_l, y_r);
    }
    /* the exact methods give the same raw value (smfc_tr_q.h): sortfree runs EIASC here */
    ordered_sides(m == SMFC_TR_SORTFREE ? SMFC_TR_EIASC : m, c_lo, c_hi, f_lo, f_hi, order, n,
                  work, y_l, y_r);
    return SMFC_TR_OK;
}
