/*
 * smfc_fzx_q.c -- see smfc_fzx_q.h. Mirrors smfc_fzx.c operation for operation in integers.
 */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF /* integer code; the pragma for uniformity (gcc ignores it) */
#endif
#include "smfc_fzx_q.h"

void smfc_normalise_q(const smfc_q *f, unsigned n, smfc_q *h)
{
    int64_t total = 0;
    unsigned i;
    for (i = 0u; i < n; ++i) {
        total += f[i];
    }
    for (i = 0u; i < n; ++i) {
        h[i] = total > 0 ? smfc_ratio_q((int64_t)f[i] * SMFC_Q30_ONE, total) : 0;
    }
}

/* (1 - r^a)^(1/a) in Q2.30 from nl = -log2 r > 0 (Q32.32) and a (fa fraction bits):
 * r^a = 2^-(a nl), w = 1 - r^a (Q2.30), w^(1/a) = 2^-((1/a) (30 - log2 w_raw)), with 1/a from
 * the division-free reciprocal smfc_recip31_q */
static smfc_q ellip(uint64_t nl, uint32_t a, unsigned fa)
{
    const int64_t lim = (int64_t)64 << 32;
    const int64_t u = smfc_mul_log2_q((int64_t)nl, a, fa, lim);
    const smfc_q w = SMFC_Q30_ONE - smfc_exp2n_q((uint64_t)u);
    unsigned z = 0u;
    uint32_t m = a;
    int64_t lw;
    if (w <= 0 || a == 0u) {
        return 0;
    }
    while ((m & 0x80000000u) == 0u) { /* a = m 2^-z 2^-fa, m in [2^31, 2^32) */
        m <<= 1u;
        ++z;
    }
    /* 1/a = recip31(m) 2^(z + fa - 63); -log2(w / 2^30) >= 0 */
    lw = ((int64_t)30 << 32) - (int64_t)smfc_log2u_q((uint32_t)w);
    return smfc_exp2n_q((uint64_t)smfc_mul_log2_q(lw < 0 ? 0 : lw, smfc_recip31_q(m),
                                                  63u - z - fa, lim));
}

void smfc_it2_mf_eval_q(const smfc_it2_mf_q *mf, smfc_q x, smfc_q *lo, smfc_q *hi)
{
    const smfc_q *p = mf->p;
    smfc_q l;
    smfc_q h;
    switch (mf->kind) {
    case SMFC_MF_IT2_GMEAN: /* each kind's function orders [l, h] itself (again below: a no-op) */
        smfc_mf_it2_gmean_q(mf, x, &l, &h);
        break;
    case SMFC_MF_IT2_GSIGMA:
        smfc_mf_it2_gsigma_q(mf, x, &l, &h);
        break;
    case SMFC_MF_IT2_TWIDTH:
        smfc_mf_it2_twidth_q(mf, x, &l, &h);
        break;
    case SMFC_MF_IT2_TCENTRE:
        smfc_mf_it2_tcentre_q(mf, x, &l, &h);
        break;
    case SMFC_MF_IT2_ELLIP: { /* r = |x - c| / d, both on the input's grid */
        const int64_t dd = (int64_t)x - (int64_t)p[0];
        const uint32_t ad = (uint32_t)(dd < 0 ? -dd : dd);
        const uint32_t d = (uint32_t)p[1];
        if (ad >= d) { /* r >= 1 */
            l = 0;
            h = 0;
        } else if (ad == 0u) { /* r = 0: (1 - 0)^(1/a) */
            l = SMFC_Q30_ONE;
            h = SMFC_Q30_ONE;
        } else {
            const uint64_t ld = smfc_log2u_q(d);
            const uint64_t lx = smfc_log2u_q(ad);
            const uint64_t nl = ld > lx ? ld - lx : 0u; /* -log2 r */
            h = ellip(nl, (uint32_t)p[2], mf->sh[0]);
            l = ellip(nl, (uint32_t)p[3], mf->sh[1]);
        }
        break;
    }
    default: /* a type-1 MF: [mu, mu] */
        l = smfc_mf_eval_q(mf, x);
        h = l;
        break;
    }
    smfc_it2_set_q(l, h, lo, hi);
}

/* ---- IT2 firings with a shared exponent (far Gaussian tails) ----
 * When the largest upper firing of the Q2.30 path is below 1/2 (every rule in some tail),
 * the firings are recomputed here: a grade is a mantissa m (Q2.30) and an exponent e:
 * value = m 2^-e. A Gaussian keeps its
 * tail down to 2^-64 (z^2 < 64: the integer part of z^2 goes to e, exp2n of its fraction to
 * m, in (1/2, 1]); every other kind is its Q2.30 grade with e = 0. Products multiply the
 * mantissas (rounded, >= 2^26 for Gaussians of up to 4 inputs) and add the exponents, minima
 * compare values; then every firing is divided by 2^E, E = the smallest upper exponent (the
 * largest upper firing becomes >= 2^-4), and rounded to Q2.30. Every type reducer and the
 * normalised firings are invariant under a common scale of all firings, so y_l, y_r are
 * those of the exact firings to the Q2.30 rounding of the scaled ones, however far in the
 * tails the inputs are. Where the largest upper firing is >= 1/2 both paths have the same
 * precision (Q2.30 errors are then relative to the largest firing), so the common case keeps
 * the cheaper Q2.30 products. */

/* [lower, upper] grade of x as mantissas and exponents, lower <= upper (as values) */
static void it2_grade_me(const smfc_it2_mf_q *mf, smfc_q x, uint32_t *ml, uint32_t *el,
                         uint32_t *mh, uint32_t *eh)
{
    const smfc_q *p = mf->p;
    *el = 0u;
    *eh = 0u;
    switch (mf->kind) {
    case SMFC_MF_GAUSS:
        *ml = smfc_gauss_me_q(x, p[0], p[1], mf->sh[0], el);
        *mh = *ml;
        *eh = *el;
        return;
    case SMFC_MF_IT2_GMEAN: /* as smfc_it2_mf_eval_q */
        *ml = smfc_gauss_me_q(x, x <= p[2] ? p[1] : p[0], p[3], mf->sh[0], el);
        *mh = x < p[0] || x > p[1] ? smfc_gauss_me_q(x, x < p[0] ? p[0] : p[1], p[3], mf->sh[0], eh)
                                   : (uint32_t)SMFC_Q30_ONE;
        break;
    case SMFC_MF_IT2_GSIGMA:
        *ml = smfc_gauss_me_q(x, p[0], p[1], mf->sh[0], el);
        *mh = smfc_gauss_me_q(x, p[0], p[2], mf->sh[1], eh);
        break;
    default: {
        smfc_q l;
        smfc_q h;
        smfc_it2_mf_eval_q(mf, x, &l, &h);
        *ml = (uint32_t)l;
        *mh = (uint32_t)h;
        return;
    }
    }
    /* the two roundings cannot cross (both mantissas are in (2^29, 2^30] or 0) */
    if (*ml != 0u && (*mh == 0u || *el < *eh || (*el == *eh && *ml > *mh))) {
        *ml = *mh;
        *el = *eh;
    }
}

/* the firings of fs at x with a shared exponent, scaled (see above); 0 if no upper firing */
static SMFC_COLD int far_firings(const smfc_it2_system_q *fs, const smfc_q *x, const smfc_it2_work_q *w)
{
    uint8_t ge_lo[SMFC_MAX_INPUTS * SMFC_MAX_MFS_PER_INPUT]; /* grade exponents (<= 63) */
    uint8_t ge_hi[SMFC_MAX_INPUTS * SMFC_MAX_MFS_PER_INPUT];
    unsigned offset[SMFC_MAX_INPUTS];
    smfc_tr_slot_q *ex = w->work; /* the firing exponents, until the reducer runs */
    const signed char *ante = fs->antecedents;
    uint32_t scale = 0xFFFFFFFFu;
    unsigned n = 0u;
    unsigned j;
    unsigned r;
    for (j = 0u; j < fs->n_inputs; ++j) {
        unsigned k;
        offset[j] = n;
        for (k = 0u; k < fs->inputs[j].n_mfs; ++k, ++n) {
            uint32_t ml;
            uint32_t el;
            uint32_t mh;
            uint32_t eh;
            it2_grade_me(&fs->inputs[j].mfs[k], x[j], &ml, &el, &mh, &eh);
            w->g_lo[n] = (smfc_q)ml;
            w->g_hi[n] = (smfc_q)mh;
            ge_lo[n] = (uint8_t)el;
            ge_hi[n] = (uint8_t)eh;
        }
    }
    for (r = 0u; r < fs->n_rules; ++r, ante += fs->n_inputs) {
        uint32_t m[2] = { (uint32_t)SMFC_Q30_ONE, (uint32_t)SMFC_Q30_ONE }; /* lower, upper */
        uint32_t e[2] = { 0u, 0u };
        int first = 1;
        for (j = 0u; j < fs->n_inputs; ++j) {
            if (ante[j] >= 0) {
                const unsigned g = offset[j] + (unsigned)ante[j];
                const uint32_t gm[2] = { (uint32_t)w->g_lo[g], (uint32_t)w->g_hi[g] };
                const uint32_t ge[2] = { ge_lo[g], ge_hi[g] };
                unsigned b;
                for (b = 0u; b < 2u; ++b) {
                    if (first || (fs->tnorm == SMFC_TNORM_MIN && smfc_less_me_q(gm[b], ge[b], m[b], e[b]))) {
                        m[b] = gm[b];
                        e[b] = ge[b];
                    } else if (fs->tnorm != SMFC_TNORM_MIN) {
                        m[b] = (uint32_t)(((uint64_t)m[b] * gm[b] + 0x20000000u) >> 30u);
                        e[b] += ge[b];
                    }
                }
                first = 0;
            }
        }
        w->f_lo[r] = (smfc_q)m[0];
        w->f_hi[r] = (smfc_q)m[1];
        ex[r].f_lo = (smfc_q)e[0]; /* <= 4 x 63 */
        ex[r].f_hi = (smfc_q)e[1];
        if (m[1] != 0u && e[1] < scale) {
            scale = e[1];
        }
    }
    for (r = 0u; r < fs->n_rules && scale != 0xFFFFFFFFu; ++r) {
        w->f_lo[r] = smfc_scaled_me_q((uint32_t)w->f_lo[r], (uint32_t)ex[r].f_lo, scale);
        w->f_hi[r] = smfc_scaled_me_q((uint32_t)w->f_hi[r], (uint32_t)ex[r].f_hi, scale);
    }
    return scale != 0xFFFFFFFFu;
}

/* 1 when the firings of w (top: the largest upper one) have one upper firing > 0: top >= 1/2,
 * or else the far-tail firings (every rule in some tail: recomputed with a shared exponent,
 * above); 0 too when the system is not valid (too many inputs) */
SMFC_BODY int it2_any(const smfc_it2_system_q *fs, const smfc_q *x, int valid, uint32_t top,
                      const smfc_it2_work_q *w)
{
    return !valid ? 0 : (top >= 0x20000000u ? 1 : far_firings(fs, x, w));
}

/* the ordered reducer on the firings of w: valid by construction (lower <= upper grades in
 * [0, 1], rounded products or minima) and one upper firing > 0 (it2_any), so unchecked */
SMFC_BODY int it2_fired(const smfc_it2_system_q *fs, const unsigned short *order,
                        const smfc_it2_work_q *w, smfc_q *y_l, smfc_q *y_r)
{
    return smfc_tr_reduce_fired_q(fs->reducer, fs->c_lo, fs->c_hi, w->f_lo, w->f_hi, fs->n_rules,
                                  order, fs->q, fs->no_fire, fs->no_fire, w->work, y_l, y_r);
}

/* y = (y_l + y_r) / 2 when the reducer gave OK (ok), else the no_fire values */
SMFC_BODY unsigned it2_result(const smfc_it2_system_q *fs, int ok, smfc_q *y, smfc_q *y_l,
                              smfc_q *y_r)
{
    if (ok) {
        *y = (smfc_q)smfc_round_shr_q((int64_t)*y_l + *y_r, 1u);
        return 0u;
    }
    *y_l = fs->no_fire;
    *y_r = fs->no_fire;
    *y = fs->no_fire;
    return SMFC_FLAG_NO_FIRE;
}

/* the end of an evaluation: the reducer with the orders given (order not NULL), or sorting */
SMFC_BODY unsigned it2_finish(const smfc_it2_system_q *fs, const unsigned short *order,
                              const smfc_q *x, int valid, uint32_t top, const smfc_it2_work_q *w,
                              smfc_q *y, smfc_q *y_l, smfc_q *y_r)
{
    const int any = it2_any(fs, x, valid, top, w);
    return it2_result(fs, any && (order != NULL ? it2_fired(fs, order, w, y_l, y_r)
                                                : smfc_tr_reduce_q(fs->reducer, fs->c_lo, fs->c_hi,
                                                                   w->f_lo, w->f_hi, fs->n_rules,
                                                                   fs->q, fs->no_fire, fs->no_fire,
                                                                   w->work, y_l, y_r)) == SMFC_TR_OK,
                      y, y_l, y_r);
}

/* smfc_it2_eval_q and smfc_it2o_eval_q (order NULL: the reducer sorts) */
SMFC_BODY unsigned it2_eval(const smfc_it2_system_q *fs, const unsigned short *order,
                            const smfc_q *x, const smfc_it2_work_q *w, smfc_q *y,
                            smfc_q *y_l, smfc_q *y_r)
{
    unsigned offset[SMFC_MAX_INPUTS];
    unsigned j;
    unsigned r;
    unsigned n = 0u;
    uint32_t top = 0u; /* the largest upper firing */

    if (fs->n_inputs <= SMFC_MAX_INPUTS) {
        for (j = 0u; j < fs->n_inputs; ++j) {
            const smfc_it2_input_q *in = &fs->inputs[j];
            unsigned k;
            offset[j] = n;
            for (k = 0u; k < in->n_mfs; ++k, ++n) {
                smfc_it2_mf_eval_q(&in->mfs[k], x[j], &w->g_lo[n], &w->g_hi[n]);
            }
        }
        { /* lower and upper firings in one pass (locals: the stores cannot alias them) */
            const unsigned ni = fs->n_inputs;
            const unsigned nr = fs->n_rules;
            const int use_min = fs->tnorm == SMFC_TNORM_MIN;
            const smfc_q *g_lo = w->g_lo;
            const smfc_q *g_hi = w->g_hi;
            smfc_q *f_lo = w->f_lo;
            smfc_q *f_hi = w->f_hi;
            const signed char *ante = fs->antecedents;
            for (r = 0u; r < nr; ++r, ante += ni) {
                uint32_t fl = (uint32_t)SMFC_Q30_ONE;
                uint32_t fh = (uint32_t)SMFC_Q30_ONE;
                int first = 1;
                for (j = 0u; j < ni; ++j) {
                    if (ante[j] >= 0) {
                        const unsigned g = offset[j] + (unsigned)ante[j];
                        const uint32_t gl = (uint32_t)g_lo[g];
                        const uint32_t gh = (uint32_t)g_hi[g];
                        if (first) { /* 1 * g = g and min(1, g) = g exactly (g <= 1) */
                            fl = gl;
                            fh = gh;
                            first = 0;
                        } else if (use_min) {
                            fl = (uint32_t)smfc_fire_min_q((smfc_q)fl, (smfc_q)gl);
                            fh = (uint32_t)smfc_fire_min_q((smfc_q)fh, (smfc_q)gh);
                        } else {
                            fl = (uint32_t)smfc_fire_prod_q((smfc_q)fl, (smfc_q)gl);
                            fh = (uint32_t)smfc_fire_prod_q((smfc_q)fh, (smfc_q)gh);
                        }
                    }
                }
                f_lo[r] = (smfc_q)fl;
                f_hi[r] = (smfc_q)fh;
                top = fh > top ? fh : top;
            }
        }
    }
    return it2_finish(fs, order, x, fs->n_inputs <= SMFC_MAX_INPUTS, top, w, y, y_l, y_r);
}

unsigned smfc_it2_eval_q(const smfc_it2_system_q *fs, const smfc_q *x,
                         const smfc_it2_work_q *w, smfc_q *y, smfc_q *y_l, smfc_q *y_r)
{
    return it2_eval(fs, NULL, x, w, y, y_l, y_r);
}

unsigned smfc_it2o_eval_q(const smfc_it2_system_q *fs, const unsigned short *order,
                          const smfc_q *x, const smfc_it2_work_q *w, smfc_q *y, smfc_q *y_l,
                          smfc_q *y_r)
{
    return it2_eval(fs, order, x, w, y, y_l, y_r);
}

unsigned smfc_it2_reduce_q(const smfc_it2_system_q *fs, const unsigned short *order,
                           const smfc_q *x, smfc_q top, const smfc_it2_work_q *w, smfc_q *y,
                           smfc_q *y_l, smfc_q *y_r)
{
    return it2_finish(fs, order, x, fs->n_inputs <= SMFC_MAX_INPUTS, top > 0 ? (uint32_t)top : 0u,
                      w, y, y_l, y_r);
}

unsigned smfc_it2_reduce_ordered_q(const smfc_it2_system_q *fs, const unsigned short *order,
                                   const smfc_q *x, smfc_q top, const smfc_it2_work_q *w,
                                   smfc_q *y, smfc_q *y_l, smfc_q *y_r)
{
    const int any = it2_any(fs, x, fs->n_inputs <= SMFC_MAX_INPUTS && order != NULL,
                            top > 0 ? (uint32_t)top : 0u, w);
    return it2_result(fs, any && it2_fired(fs, order, w, y_l, y_r) == SMFC_TR_OK, y, y_l, y_r);
}
