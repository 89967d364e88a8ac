/*
 * smfc_fuzzy_q.c -- see smfc_fuzzy_q.h. Mirrors smfc_fuzzy.c operation for operation in
 * integers (same comparisons, same rule order).
 */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF /* integer code; the pragma for uniformity (gcc ignores it) */
#endif
#include "smfc_fuzzy_q.h"

#define SMFC_GAUSS_ZMAX 2989170732u /* ceil(sqrt(31) 2^29): 2^-(z^2) rounds to 0 from here on */

static int64_t clip01(int64_t y)
{
    if (y > (int64_t)SMFC_Q30_ONE) {
        y = SMFC_Q30_ONE;
    }
    if (y < 0) {
        y = 0;
    }
    return y;
}

/* x - a exactly, clamped to +-(2^31 - 1) */
static int64_t diff(smfc_q x, smfc_q a)
{
    const int64_t d = (int64_t)x - (int64_t)a;
    return d > (int64_t)INT32_MAX ? (int64_t)INT32_MAX
                                  : (d < -(int64_t)INT32_MAX ? -(int64_t)INT32_MAX : d);
}

static int64_t ramp(smfc_q x, smfc_q a, smfc_q k, uint8_t sh)
{
    return smfc_round_shr_q(diff(x, a) * (int64_t)k, sh);
}

smfc_q smfc_gauss_q(smfc_q x, smfc_q m, smfc_q s, unsigned sh)
{
    const int64_t d = (int64_t)x - (int64_t)m; /* |d| < 2^32, |s| < 2^30 */
    const uint64_t ad = (uint64_t)(d < 0 ? -d : d);
    const uint64_t z = (ad * (uint64_t)s + (sh > 0u ? ((uint64_t)1 << (sh - 1u)) : 0u)) >> sh;
    if (z >= SMFC_GAUSS_ZMAX) {
        return 0;
    }
    return smfc_exp2n_q((z * z + ((uint64_t)1 << 25u)) >> 26u); /* z^2 in Q32.32 */
}

smfc_q smfc_bell_q(smfc_q x, const smfc_q *p, unsigned fp)
{
    const int64_t d = (int64_t)x - (int64_t)p[0];
    const uint32_t ad = (uint32_t)(d < 0 ? -d : d); /* < 2^32 */
    int64_t l;
    if (ad == 0u) {
        return SMFC_Q30_ONE; /* pow(0, 2b) = 0 */
    }
    /* log2 |(x - c) / a| = log2 |x - c|_raw + (log2(1/a) - fx), the offset Q32.32 exact */
    l = (int64_t)smfc_log2u_q(ad) + (int64_t)p[1] * ((int64_t)1 << 32) + (int64_t)(uint32_t)p[2];
    /* 1 / (1 + 2^t), t = 2b log2 |(x - c) / a| (|t| > 40: the grade is 0 or 1 to 2^-40) */
    return smfc_logistic2_q(smfc_mul_log2_q(l, (uint32_t)p[3], fp, (int64_t)40 << 32));
}

smfc_q smfc_tri_q(smfc_q x, smfc_q c, smfc_q k, unsigned sh)
{
    const int64_t d = diff(x, c);
    const int64_t u = smfc_round_shr_q((d < 0 ? -d : d) * (int64_t)k, sh);
    return u >= (int64_t)SMFC_Q30_ONE ? 0 : (smfc_q)((int64_t)SMFC_Q30_ONE - u);
}

smfc_q smfc_mf_eval_q(const smfc_mf_q *mf, smfc_q x)
{
    const smfc_q *p = mf->p;
    switch (mf->kind) {
    case SMFC_MF_TRAP: {
        const int64_t u = ramp(x, p[0], p[2], mf->sh[0]);
        const int64_t v = smfc_round_shr_q(diff(p[1], x) * (int64_t)p[3], mf->sh[1]);
        return (smfc_q)clip01(u < v ? u : v);
    }
    case SMFC_MF_LSHOULDER:
        return (smfc_q)clip01(smfc_round_shr_q(diff(p[0], x) * (int64_t)p[1],
                                                      mf->sh[0]));
    case SMFC_MF_RSHOULDER:
        return (smfc_q)clip01(ramp(x, p[0], p[1], mf->sh[0]));
    case SMFC_MF_GAUSS:
        return smfc_gauss_q(x, p[0], p[1], mf->sh[0]);
    case SMFC_MF_BELL:
        return smfc_bell_q(x, p, mf->sh[0]);
    case SMFC_MF_SIGMOID: {
        const int64_t lim = (int64_t)40 << 32;
        int64_t t = smfc_round_shr_q(((int64_t)x - (int64_t)p[0]) * (int64_t)p[1], mf->sh[0]);
        t = t > lim ? lim : (t < -lim ? -lim : t);
        return smfc_logistic2_q(-t);
    }
    default:
        return 0;
    }
}

uint32_t smfc_gauss_me_q(smfc_q x, smfc_q m, smfc_q s, unsigned sh, uint32_t *e)
{
    const int64_t d = (int64_t)x - (int64_t)m; /* |d| < 2^32, |s| < 2^30 */
    const uint64_t ad = (uint64_t)(d < 0 ? -d : d);
    const uint64_t z = (ad * (uint64_t)s + (sh > 0u ? ((uint64_t)1 << (sh - 1u)) : 0u)) >> sh;
    uint64_t t;
    if (z >= ((uint64_t)1 << 32u)) { /* z^2 >= 64: below 2^-64 */
        *e = 0u;
        return 0u;
    }
    t = (z * z + ((uint64_t)1 << 25u)) >> 26u; /* z^2 in Q32.32, < 2^38 */
    *e = (uint32_t)(t >> 32u);
    return (uint32_t)smfc_exp2n_q(t & 0xFFFFFFFFu); /* 2^-frac in (2^29, 2^30] */
}

/* a, b < 2^31: a shift by 32 already puts either side past the other's range (a 2^32 >= 2^32 >
 * b when a != 0), so the shift is capped there; a zero mantissa is 0 at every exponent */
int smfc_less_me_q(uint32_t a, uint32_t ea, uint32_t b, uint32_t eb)
{
    if (ea >= eb) {
        const uint32_t d = ea - eb;
        return (uint64_t)a < ((uint64_t)b << (d < 32u ? d : 32u));
    }
    {
        const uint32_t d = eb - ea;
        return ((uint64_t)a << (d < 32u ? d : 32u)) < (uint64_t)b;
    }
}

/* for e < scale the value is at most the largest firing, so the shift is exact */
smfc_q smfc_scaled_me_q(uint32_t m, uint32_t e, uint32_t scale)
{
    if (e <= scale) {
        return (smfc_q)(m << (scale - e));
    }
    e -= scale;
    return e > 31u ? 0 : (smfc_q)((m + (1u << (e - 1u))) >> e);
}


/* ---- type-1 firings with a shared exponent (far Gaussian tails) ----
 * As the IT2 firings of smfc_fzx_q.c: every Gaussian grade is a mantissa and an exponent
 * (smfc_gauss_me_q; the other kinds are their Q2.30 grades with exponent 0), a product
 * multiplies the mantissas (rounded) and adds the exponents, a minimum compares values; every
 * firing is then divided by 2^E, E the smallest exponent of a non-zero firing, and rounded to
 * Q2.30. One pass finds E, a second forms sum(f y) and sum(f) (and f when asked), then y as
 * smfc_t1_tsk_q does. Called (by smfc_t1_eval_q) when sum(f) < 1/2 on the Q2.30 path, so
 * every firing is below 1/2; from 1/2 on the Q2.30 errors are small relative to sum(f), and
 * the common case keeps its cycles (the Q2.30 loops only compare sum(f) once). */
SMFC_COLD unsigned smfc_t1_far_q(const smfc_t1_system_q *fs, const smfc_tsk_q *tsk,
                                const smfc_q *x, smfc_q *f, smfc_q *y)
{
    uint32_t gm[SMFC_MAX_INPUTS * SMFC_MAX_MFS_PER_INPUT]; /* grade mantissas */
    uint8_t ge[SMFC_MAX_INPUTS * SMFC_MAX_MFS_PER_INPUT];  /* grade exponents (<= 63) */
    unsigned offset[SMFC_MAX_INPUTS];
    uint32_t scale = 0xFFFFFFFFu;
    int64_t num = 0;
    int64_t den = 0;
    unsigned n = 0u;
    unsigned pass;
    unsigned j;
    unsigned r;
    for (j = 0u; j < fs->n_inputs; ++j) { /* n_inputs, n_mfs: checked by the caller */
        unsigned k;
        offset[j] = n;
        for (k = 0u; k < fs->inputs[j].n_mfs; ++k, ++n) {
            const smfc_mf_q *mf = &fs->inputs[j].mfs[k];
            uint32_t e = 0u;
            gm[n] = mf->kind == SMFC_MF_GAUSS
                        ? smfc_gauss_me_q(x[j], mf->p[0], mf->p[1], mf->sh[0], &e)
                        : (uint32_t)smfc_mf_eval_q(mf, x[j]);
            ge[n] = (uint8_t)e;
        }
    }
    for (pass = 0u; pass < 2u; ++pass) {
        const signed char *ante = fs->antecedents;
        for (r = 0u; r < fs->n_rules; ++r, ante += fs->n_inputs) {
            uint32_t m = (uint32_t)SMFC_Q30_ONE;
            uint32_t e = 0u;
            int first = 1;
            smfc_q fr;
            for (j = 0u; j < fs->n_inputs; ++j) {
                if (ante[j] >= 0) {
                    const unsigned g = offset[j] + (unsigned)ante[j];
                    if (first || (fs->tnorm == SMFC_TNORM_MIN &&
                                  smfc_less_me_q(gm[g], ge[g], m, e))) {
                        m = gm[g];
                        e = ge[g];
                    } else if (fs->tnorm != SMFC_TNORM_MIN) {
                        m = (uint32_t)(((uint64_t)m * gm[g] + 0x20000000u) >> 30u);
                        e += ge[g];
                    }
                    first = 0;
                }
            }
            if (pass == 0u) {
                scale = m != 0u && e < scale ? e : scale;
                continue;
            }
            fr = smfc_scaled_me_q(m, e, scale);
            if (f != NULL) {
                f[r] = fr;
            }
            num += (int64_t)fr * (int64_t)smfc_tsk_rule_output_q(fs, tsk, r, x);
            den += (int64_t)fr;
        }
        if (scale == 0xFFFFFFFFu) { /* no firing is non-zero even so */
            *y = fs->no_fire;
            return SMFC_FLAG_NO_FIRE;
        }
    }
    *y = smfc_ratio_q(num, den); /* den > 0: the largest scaled firing is >= 2^26 */
    return 0u;
}

unsigned smfc_t1_wavg_q(const smfc_t1_system_q *fs, const smfc_q *x, smfc_q *y)
{
    smfc_q grades[SMFC_MAX_INPUTS][SMFC_MAX_MFS_PER_INPUT];
    int64_t num = 0;
    int64_t den = 0;
    unsigned j;
    unsigned r;

    if (fs->n_inputs > SMFC_MAX_INPUTS) {
        *y = fs->no_fire;
        return SMFC_FLAG_NO_FIRE;
    }
    for (j = 0u; j < fs->n_inputs; ++j) {
        const smfc_t1_input_q *in = &fs->inputs[j];
        unsigned k;
        if (in->n_mfs > SMFC_MAX_MFS_PER_INPUT) {
            *y = fs->no_fire;
            return SMFC_FLAG_NO_FIRE;
        }
        for (k = 0u; k < in->n_mfs; ++k) {
            grades[j][k] = smfc_mf_eval_q(&in->mfs[k], x[j]);
        }
    }
    for (r = 0u; r < fs->n_rules; ++r) {
        const signed char *ante = &fs->antecedents[r * fs->n_inputs];
        uint32_t f = (uint32_t)SMFC_Q30_ONE;
        for (j = 0u; j < fs->n_inputs; ++j) {
            if (ante[j] >= 0) {
                const uint32_t g = (uint32_t)grades[j][(unsigned)ante[j]];
                if (fs->tnorm == SMFC_TNORM_MIN) {
                    f = g < f ? g : f;
                } else {
                    f = (uint32_t)(((uint64_t)f * g + 0x20000000u) >> 30u);
                }
            }
        }
        num += (int64_t)f * (int64_t)fs->consequents[r];
        den += (int64_t)f;
    }
    if (!(den > 0)) {
        *y = fs->no_fire;
        return SMFC_FLAG_NO_FIRE | SMFC_T1_FAR_Q;
    }
    *y = (smfc_q)smfc_rdiv_q(num, den); /* |y| <= max |c|: no saturation needed */
    return den < 0x20000000 ? SMFC_T1_FAR_Q : 0u; /* sum(f) < 1/2: every rule in some tail */
}

/* firing of one rule (Q2.30): t-norm of its antecedent grades, grades[offset[j] + mf index] */
static smfc_q firing(const signed char *ante, unsigned n_inputs, const unsigned *offset,
                     const smfc_q *grades, smfc_tnorm tnorm)
{
    uint32_t f = (uint32_t)SMFC_Q30_ONE;
    unsigned j;
    for (j = 0u; j < n_inputs; ++j) {
        if (ante[j] >= 0) {
            const uint32_t g = (uint32_t)grades[offset[j] + (unsigned)ante[j]];
            if (tnorm == SMFC_TNORM_MIN) {
                f = g < f ? g : f;
            } else {
                f = (uint32_t)(((uint64_t)f * g + 0x20000000u) >> 30u);
            }
        }
    }
    return (smfc_q)f;
}

unsigned smfc_t1_tsk_q(const smfc_t1_system_q *fs, const smfc_tsk_q *tsk, const smfc_q *x,
                       smfc_q *f, smfc_q *y)
{
    smfc_q grades[SMFC_MAX_INPUTS * SMFC_MAX_MFS_PER_INPUT];
    unsigned offset[SMFC_MAX_INPUTS];
    int64_t num = 0;
    int64_t den = 0;
    unsigned j;
    unsigned r;
    unsigned n = 0u;

    if (fs->n_inputs > SMFC_MAX_INPUTS) {
        *y = fs->no_fire;
        return SMFC_FLAG_NO_FIRE;
    }
    for (j = 0u; j < fs->n_inputs; ++j) {
        const smfc_t1_input_q *in = &fs->inputs[j];
        unsigned k;
        if (in->n_mfs > SMFC_MAX_MFS_PER_INPUT) {
            *y = fs->no_fire;
            return SMFC_FLAG_NO_FIRE;
        }
        offset[j] = n;
        for (k = 0u; k < in->n_mfs; ++k) {
            grades[n++] = smfc_mf_eval_q(&in->mfs[k], x[j]);
        }
    }
    for (r = 0u; r < fs->n_rules; ++r) {
        const smfc_q fr = firing(&fs->antecedents[r * fs->n_inputs], fs->n_inputs, offset,
                                 grades, fs->tnorm);
        if (f != NULL) {
            f[r] = fr;
        }
        num += (int64_t)fr * (int64_t)smfc_tsk_rule_output_q(fs, tsk, r, x); /* 3.20, first order: c0 + a x */
        den += (int64_t)fr;
    }
    if (!(den > 0)) {
        *y = fs->no_fire;
        return SMFC_FLAG_NO_FIRE | SMFC_T1_FAR_Q;
    }
    *y = smfc_ratio_q(num, den);
    return den < 0x20000000 ? SMFC_T1_FAR_Q : 0u; /* sum(f) < 1/2: every rule in some tail */
}
