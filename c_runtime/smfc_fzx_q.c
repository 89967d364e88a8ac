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
    case SMFC_MF_IT2_GMEAN: /* lower: the m2-Gaussian left of mid, the m1-Gaussian right */
        l = smfc_gauss_q(x, x <= p[2] ? p[1] : p[0], p[3], mf->sh[0]);
        h = x < p[0] ? smfc_gauss_q(x, p[0], p[3], mf->sh[0])
                     : (x > p[1] ? smfc_gauss_q(x, p[1], p[3], mf->sh[0]) : SMFC_Q30_ONE);
        break;
    case SMFC_MF_IT2_GSIGMA:
        l = smfc_gauss_q(x, p[0], p[1], mf->sh[0]);
        h = smfc_gauss_q(x, p[0], p[2], mf->sh[1]);
        break;
    case SMFC_MF_IT2_TWIDTH:
        l = smfc_tri_q(x, p[0], p[1], mf->sh[0]);
        h = smfc_tri_q(x, p[0], p[2], mf->sh[1]);
        break;
    case SMFC_MF_IT2_TCENTRE:
        l = smfc_tri_q(x, x <= p[2] ? p[1] : p[0], p[3], mf->sh[0]);
        h = x < p[0] ? smfc_tri_q(x, p[0], p[3], mf->sh[0])
                     : (x > p[1] ? smfc_tri_q(x, p[1], p[3], mf->sh[0]) : SMFC_Q30_ONE);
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
    *lo = l < h ? l : h;
    *hi = h;
}

unsigned smfc_it2_eval_q(const smfc_it2_system_q *fs, const smfc_q *x,
                         const smfc_it2_work_q *w, smfc_q *y, smfc_q *y_l, smfc_q *y_r)
{
    unsigned offset[SMFC_MAX_INPUTS];
    unsigned j;
    unsigned r;
    unsigned n = 0u;
    int any = 0;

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
                            fl = gl < fl ? gl : fl;
                            fh = gh < fh ? gh : fh;
                        } else {
                            fl = (uint32_t)(((uint64_t)fl * gl + 0x20000000u) >> 30u);
                            fh = (uint32_t)(((uint64_t)fh * gh + 0x20000000u) >> 30u);
                        }
                    }
                }
                f_lo[r] = (smfc_q)fl;
                f_hi[r] = (smfc_q)fh;
                any |= fh > 0u;
            }
        }
    }
    if (any && smfc_tr_reduce_q(fs->reducer, fs->c_lo, fs->c_hi, w->f_lo, w->f_hi, fs->n_rules,
                               fs->q, fs->no_fire, fs->no_fire, w->work, y_l, y_r) ==
                   SMFC_TR_OK) {
        *y = (smfc_q)smfc_round_shr_q((int64_t)*y_l + *y_r, 1u);
        return 0u;
    }
    *y_l = fs->no_fire;
    *y_r = fs->no_fire;
    *y = fs->no_fire;
    return SMFC_FLAG_NO_FIRE;
}
