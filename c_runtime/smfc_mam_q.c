/*
 * smfc_mam_q.c -- see smfc_mam_q.h: the fixed-point arithmetic of the algorithm in
 * smfc_mam_shared.h.
 */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF /* integer code; the pragma for uniformity (gcc ignores it) */
#endif
#include "smfc_mam_q.h"

/* a b in Q2.30, rounded to nearest (a, b in [0, 2^30]) */
static uint32_t mul30(uint32_t a, uint32_t b)
{
    return (uint32_t)(((uint64_t)a * b + 0x20000000u) >> 30u);
}

/* v / 2^s rounded half up (v <= 2^30, s < 31: no overflow) */
static uint32_t shr_round(uint32_t v, unsigned s)
{
    return s == 0u ? v : (v + (1u << (s - 1u))) >> s;
}

#define MAM_FN(name) name##_q
#define MAM_T smfc_q
#define MAM_U uint32_t
#define MAM_ACC uint64_t
#define MAM_WSUM int64_t
#define MAM_ONE SMFC_Q30_ONE
#define MAM_MUL(a, b) mul30((a), (b))
/* the sum aggregation on grades scaled by 2^-agg_shift (2^agg_shift >= n_rules, so the sum of
 * n_rules terms stays <= 2^30); every defuzzification and type reducer is invariant under
 * that scaling of the aggregated set */
#define MAM_AGG_SUM(fs, m, v) ((m) + shr_round((v), (fs)->agg_shift))
#define MAM_HALF(acc, total) (2u * (acc) >= (total))
#define MAM_FINITE(v) ((void)(v), 1)
#define MAM_FIRE_MIN (SMFC_Q30_ONE >> 16)

/* x at the sample position num / den: lo + dx num / den with one rounding. dx num / den =
 * P qn + P rn / den (num = qn den + rn, P = the raw dx) is taken exactly as an integer t plus
 * a remainder < 1 that cannot change the rounding of t >> dx_sh; P rn is split at 2^20 so
 * that no product exceeds 2^61 (den < N 2^30 < 2^40, P < 2^31) */
static smfc_q mam_point(const smfc_mam_system_q *fs, uint64_t num, uint64_t den)
{
    const uint64_t p = (uint64_t)(uint32_t)fs->dx;
    const uint64_t qn = num / den;
    const uint64_t rn = num % den;
    const uint64_t hi = p * (rn >> 20u);
    const uint64_t lo = ((hi % den) << 20u) + p * (rn & 0xFFFFFu);
    const uint64_t t = p * qn + ((hi / den) << 20u) + lo / den;
    return smfc_narrow_q((int64_t)fs->lo + smfc_round_shr_q((int64_t)t, fs->dx_sh));
}

/* (y_l + y_r) / 2 rounded */
static smfc_q mam_mid(smfc_q y_l, smfc_q y_r)
{
    return (smfc_q)smfc_round_shr_q((int64_t)y_l + y_r, 1u);
}

/* TSK rule r's output (smfc_fuzzy_q.h) */
static smfc_q mam_rule_output(const smfc_t1_system_q *fs, const smfc_tsk_q *tsk, unsigned r,
                              const smfc_q *x)
{
    return smfc_tsk_rule_output_q(fs, tsk, r, x);
}

static smfc_q mam_ratio(int64_t num, int64_t den)
{
    return smfc_ratio_q(num, den);
}

#include "smfc_mam_shared.h"
