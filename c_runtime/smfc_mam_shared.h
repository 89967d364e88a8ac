/*
 * smfc_mam_shared.h -- the rule-semantics and Mamdani algorithm ONCE for both arithmetics.
 * Private to smfc_mam.c (float, suffix _f) and smfc_mam_q.c (fixed point, suffix _q): each
 * defines its arithmetic, then includes this file once:
 *
 *   MAM_FN(name)        name with the arithmetic's suffix (smfc_fire -> smfc_fire_f / _q)
 *   MAM_T               a stored value (smfc_real / smfc_q)
 *   MAM_U               a grade being computed (smfc_real / uint32_t, so that 1 + 1 fits)
 *   MAM_ACC             a sum of sample indices and grades (smfc_real / uint64_t, exact)
 *   MAM_ONE             the grade 1 (1.0 / 2^30)
 *   MAM_MUL(a, b)       the product of two grades (a b / rounded Q2.30)
 *   MAM_AGG_SUM(fs, m, v) the sum aggregation (m + v / m + v 2^-agg_shift, rounded)
 *   MAM_HALF(acc, tot)  acc reached half of tot (acc >= 0.5 tot / 2 acc >= tot, exact)
 *   MAM_FINITE(v)       v is finite (always, in fixed point)
 *   MAM_FIRE_MIN        the largest grade that does not fire (0 / 2^-16: below it the Q2.30
 *                       rounding of the grades moves the centroid by more than 2^-15 of its
 *                       span, so far tails give no_fire and flag 1, not a silent value)
 *   MAM_WSUM            a weighted sum of TSK rule outputs (smfc_real / int64_t, exact)
 *   mam_point(fs, num, den), mam_mid(y_l, y_r)
 *                       x at the sample position num / den; (y_l + y_r) / 2
 *   mam_rule_output(fs, tsk, r, x), mam_ratio(num, den)
 *                       TSK rule r's output (singleton or first-order row); num / den
 *
 * Every line mirrors smfc_fmi/reference/fuzzy.py (_fire, MamdaniSystem) and the methods of
 * smfc_fmi/catalog.py (SNORMS, IMPLICATIONS, AGGREGATIONS, DEFUZZ): the same operations in the
 * same order, so the float64 build equals the reference bit for bit.
 */
#if !defined(MAM_FN) || !defined(MAM_T) || !defined(MAM_U) || !defined(MAM_ACC)
#error "define the arithmetic (MAM_FN, MAM_T, ...) before including smfc_mam_shared.h"
#endif

void MAM_FN(smfc_fire)(const signed char *ante, unsigned n_rules, unsigned n_inputs,
                       const unsigned *offset, const MAM_T *g, const MAM_T *g_not,
                       smfc_tnorm tnorm, const MAM_FN(smfc_rules) *rules, MAM_T *f)
{
    unsigned r;
    for (r = 0u; r < n_rules; ++r) {
        const signed char *a = &ante[r * n_inputs];
        const int conj = rules->is_or == NULL || rules->is_or[r] == 0u;
        MAM_U fr = conj ? (MAM_U)MAM_ONE : (MAM_U)0;
        unsigned j;
        for (j = 0u; j < n_inputs; ++j) {
            MAM_U gj;
            if (a[j] == -1) {
                continue; /* input not used by this rule */
            }
            if (a[j] >= 0) {
                gj = (MAM_U)g[offset[j] + (unsigned)a[j]];
            } else { /* NOT MF i, coded -(i + 2): 1 - mu */
                gj = (MAM_U)MAM_ONE - (MAM_U)g_not[offset[j] + (unsigned)(-2 - (int)a[j])];
            }
            if (conj) { /* AND: the t-norm */
                fr = tnorm == SMFC_TNORM_MIN ? (gj < fr ? gj : fr) : MAM_MUL(fr, gj);
            } else if (rules->snorm == SMFC_SNORM_MAX) { /* OR: the s-norm */
                fr = gj > fr ? gj : fr;
            } else { /* probabilistic or, a + b - a b */
                fr = fr + gj - MAM_MUL(fr, gj);
            }
        }
        if (rules->weights != NULL && rules->weights[r] != MAM_ONE) {
            fr = MAM_MUL(fr, (MAM_U)rules->weights[r]); /* times the rule weight */
        }
        f[r] = (MAM_T)fr;
    }
}

/* grades of x[j] in every MF of inputs[j] into g_lo, g_hi (IT2 tables), offset[j] = the
 * index of input j's first grade; 0 when there are too many inputs */
static int grades(unsigned n_inputs, const MAM_FN(smfc_it2_input) *inputs, const MAM_T *x,
                  MAM_T *g_lo, MAM_T *g_hi, unsigned *offset)
{
    unsigned j;
    unsigned n = 0u;
    if (n_inputs > SMFC_MAX_INPUTS) {
        return 0;
    }
    for (j = 0u; j < n_inputs; ++j) {
        const MAM_FN(smfc_it2_input) *in = &inputs[j];
        unsigned k;
        offset[j] = n;
        for (k = 0u; k < in->n_mfs; ++k, ++n) {
            MAM_FN(smfc_it2_mf_eval)(&in->mfs[k], x[j], &g_lo[n], &g_hi[n]);
        }
    }
    return 1;
}

/* [y_l, y_r] by the type reducer when fired, y = (y_l + y_r) / 2; else the no_fire values */
static unsigned reduce(int fired, smfc_tr_method method, const MAM_T *c_lo, const MAM_T *c_hi,
                       const MAM_T *f_lo, const MAM_T *f_hi, unsigned n, MAM_T q,
                       MAM_T no_fire, MAM_FN(smfc_tr_slot) *work, MAM_T *y, MAM_T *y_l,
                       MAM_T *y_r)
{
    if (fired && MAM_FN(smfc_tr_reduce)(method, c_lo, c_hi, f_lo, f_hi, n, q, no_fire, no_fire,
                                        work, y_l, y_r) == SMFC_TR_OK) {
        *y = mam_mid(*y_l, *y_r);
        return 0u;
    }
    *y_l = no_fire;
    *y_r = no_fire;
    *y = no_fire;
    return SMFC_FLAG_NO_FIRE;
}

/* 1 when every value of v[0..n-1] is finite */
static int all_finite(const MAM_T *v, unsigned n)
{
    unsigned k;
    for (k = 0u; k < n; ++k) {
        if (!MAM_FINITE(v[k])) {
            return 0;
        }
    }
    return 1;
}

/* 1 when some value of v[0..n-1] is > MAM_FIRE_MIN and (finite_too) every one is finite */
static int fires(const MAM_T *v, unsigned n, int finite_too)
{
    unsigned k;
    int any = 0;
    for (k = 0u; k < n; ++k) {
        if (v[k] > (MAM_T)MAM_FIRE_MIN) {
            any = 1;
        }
    }
    return any && (!finite_too || all_finite(v, n));
}

/* mu_k = aggregation over the rules with f > 0 of implication(f, out[c_r][k]) */
static void aggregate(const MAM_FN(smfc_mam_system) *fs, const MAM_T *f, const MAM_T *out,
                      MAM_T *mu)
{
    const unsigned n = fs->n_samples;
    unsigned k;
    unsigned r;
    for (k = 0u; k < n; ++k) {
        mu[k] = (MAM_T)0;
    }
    for (r = 0u; r < fs->n_rules; ++r) {
        const MAM_U fr = (MAM_U)f[r];
        const MAM_T *g = &out[(unsigned)fs->consequents[r] * n];
        if (!(fr > (MAM_U)0)) {
            continue; /* adds nothing: 0 is the identity of every aggregation */
        }
        for (k = 0u; k < n; ++k) {
            const MAM_U m = (MAM_U)mu[k];
            const MAM_U gk = (MAM_U)g[k];
            const MAM_U v = fs->implication == SMFC_IMP_MIN ? (fr < gk ? fr : gk) : MAM_MUL(fr, gk);
            MAM_U a;
            if (fs->aggregation == SMFC_AGG_MAX) {
                a = m > v ? m : v;
            } else if (fs->aggregation == SMFC_AGG_SUM) {
                a = MAM_AGG_SUM(fs, m, v);
            } else { /* probabilistic or */
                a = m + v - MAM_MUL(m, v);
            }
            mu[k] = (MAM_T)a;
        }
    }
}

/* the sample position num / den of the defuzzification of mu[0..n-1] */
static void position(smfc_defuzz method, const MAM_T *mu, unsigned n, MAM_ACC *num,
                     MAM_ACC *den)
{
    unsigned k;
    *num = (MAM_ACC)0;
    *den = (MAM_ACC)1;
    if (method == SMFC_DEFUZZ_CENTROID) { /* sum k mu_k / sum mu_k */
        *den = (MAM_ACC)0;
        for (k = 0u; k < n; ++k) {
            *num = *num + (MAM_ACC)k * (MAM_ACC)mu[k];
            *den = *den + (MAM_ACC)mu[k];
        }
    } else if (method == SMFC_DEFUZZ_BISECTOR) { /* first k with running sum >= total / 2 */
        MAM_ACC total = (MAM_ACC)0;
        MAM_ACC acc = (MAM_ACC)0;
        for (k = 0u; k < n; ++k) {
            total = total + (MAM_ACC)mu[k];
        }
        *num = (MAM_ACC)(n - 1u);
        for (k = 0u; k < n; ++k) {
            acc = acc + (MAM_ACC)mu[k];
            if (MAM_HALF(acc, total)) {
                *num = (MAM_ACC)k;
                break;
            }
        }
    } else { /* mom, som, lom: the samples where mu is maximum */
        MAM_T top = mu[0];
        MAM_ACC ksum = (MAM_ACC)0;
        MAM_ACC count = (MAM_ACC)0;
        unsigned first = 0u;
        unsigned last = 0u;
        for (k = 0u; k < n; ++k) {
            if (mu[k] > top) {
                top = mu[k];
                first = k;
                ksum = (MAM_ACC)0;
                count = (MAM_ACC)0;
            }
            if (mu[k] == top) {
                last = k;
                ksum = ksum + (MAM_ACC)k;
                count = count + (MAM_ACC)1;
            }
        }
        if (method == SMFC_DEFUZZ_MOM) {
            *num = ksum;
            *den = count;
        } else {
            *num = (MAM_ACC)(method == SMFC_DEFUZZ_SOM ? first : last);
        }
    }
}

unsigned MAM_FN(smfc_mam_eval)(const MAM_FN(smfc_mam_system) *fs, const MAM_T *x,
                               const MAM_FN(smfc_mam_work) *w, MAM_T *y)
{
    unsigned offset[SMFC_MAX_INPUTS];
    MAM_ACC num;
    MAM_ACC den;

    if (!grades(fs->n_inputs, fs->inputs, x, w->g_lo, w->g_hi, offset)) {
        *y = fs->no_fire;
        return SMFC_FLAG_NO_FIRE;
    }
    MAM_FN(smfc_fire)(fs->antecedents, fs->n_rules, fs->n_inputs, offset, w->g_lo, w->g_lo,
                      fs->tnorm, &fs->rules, w->f_lo);
    aggregate(fs, w->f_lo, fs->out_lo, w->mu_lo);
    if (!fires(w->mu_lo, fs->n_samples, 0)) {
        *y = fs->no_fire;
        return SMFC_FLAG_NO_FIRE;
    }
    position(fs->defuzz, w->mu_lo, fs->n_samples, &num, &den);
    *y = mam_point(fs, num, den);
    return 0u;
}

unsigned MAM_FN(smfc_it2_mam_eval)(const MAM_FN(smfc_mam_system) *fs, const MAM_T *x,
                                   const MAM_FN(smfc_mam_work) *w, MAM_T *y, MAM_T *y_l,
                                   MAM_T *y_r)
{
    unsigned offset[SMFC_MAX_INPUTS];
    int fired = 0;

    if (grades(fs->n_inputs, fs->inputs, x, w->g_lo, w->g_hi, offset)) {
        /* lower firings from the lower grades (NOT: 1 - upper), upper ones the other way */
        MAM_FN(smfc_fire)(fs->antecedents, fs->n_rules, fs->n_inputs, offset, w->g_lo, w->g_hi,
                          fs->tnorm, &fs->rules, w->f_lo);
        MAM_FN(smfc_fire)(fs->antecedents, fs->n_rules, fs->n_inputs, offset, w->g_hi, w->g_lo,
                          fs->tnorm, &fs->rules, w->f_hi);
        aggregate(fs, w->f_lo, fs->out_lo, w->mu_lo);
        aggregate(fs, w->f_hi, fs->out_hi, w->mu_hi);
        fired = fires(w->mu_hi, fs->n_samples, 1) && all_finite(w->mu_lo, fs->n_samples);
    }
    /* centroid type reduction of (x_k, lower mu_k, upper mu_k) */
    return reduce(fired, fs->reducer, fs->points, fs->points, w->mu_lo, w->mu_hi, fs->n_samples,
                  fs->q, fs->no_fire, w->work, y, y_l, y_r);
}

/* ---- TSK systems with the rule semantics ---------------------------------------------------- */

unsigned MAM_FN(smfc_it2r_eval)(const MAM_FN(smfc_it2_system) *fs, const MAM_FN(smfc_rules) *rules,
                                const MAM_T *x, const MAM_FN(smfc_it2_work) *w, MAM_T *y,
                                MAM_T *y_l, MAM_T *y_r)
{
    unsigned offset[SMFC_MAX_INPUTS];
    int fired = 0;

    if (grades(fs->n_inputs, fs->inputs, x, w->g_lo, w->g_hi, offset)) {
        MAM_FN(smfc_fire)(fs->antecedents, fs->n_rules, fs->n_inputs, offset, w->g_lo, w->g_hi,
                          fs->tnorm, rules, w->f_lo);
        MAM_FN(smfc_fire)(fs->antecedents, fs->n_rules, fs->n_inputs, offset, w->g_hi, w->g_lo,
                          fs->tnorm, rules, w->f_hi);
        fired = fires(w->f_hi, fs->n_rules, 1) && all_finite(w->f_lo, fs->n_rules);
    }
    return reduce(fired, fs->reducer, fs->c_lo, fs->c_hi, w->f_lo, w->f_hi, fs->n_rules, fs->q,
                  fs->no_fire, w->work, y, y_l, y_r);
}

unsigned MAM_FN(smfc_t1r_eval)(const MAM_FN(smfc_t1_system) *fs, const MAM_FN(smfc_rules) *rules,
                               const MAM_FN(smfc_tsk) *tsk, const MAM_T *x, MAM_T *g, MAM_T *f,
                               MAM_T *y)
{
    unsigned offset[SMFC_MAX_INPUTS];
    unsigned j;
    unsigned r;
    unsigned n = 0u;
    MAM_WSUM num = (MAM_WSUM)0;
    MAM_WSUM den = (MAM_WSUM)0;

    if (fs->n_inputs > SMFC_MAX_INPUTS) {
        *y = fs->no_fire;
        return SMFC_FLAG_NO_FIRE;
    }
    for (j = 0u; j < fs->n_inputs; ++j) { /* grades of every input in every MF */
        const MAM_FN(smfc_t1_input) *in = &fs->inputs[j];
        unsigned k;
        offset[j] = n;
        for (k = 0u; k < in->n_mfs; ++k, ++n) {
            g[n] = MAM_FN(smfc_mf_eval)(&in->mfs[k], x[j]);
        }
    }
    MAM_FN(smfc_fire)(fs->antecedents, fs->n_rules, fs->n_inputs, offset, g, g, fs->tnorm, rules,
                      f);
    for (r = 0u; r < fs->n_rules; ++r) { /* sum(f y_r) and sum(f) (3.20) */
        const MAM_T yr = mam_rule_output(fs, tsk, r, x);
        num = num + (MAM_WSUM)f[r] * (MAM_WSUM)yr;
        den = den + (MAM_WSUM)f[r];
    }
    if (!(den > (MAM_WSUM)0)) {
        *y = fs->no_fire;
        return SMFC_FLAG_NO_FIRE;
    }
    *y = mam_ratio(num, den);
    return 0u;
}
