/*
 * smfc_mam.c -- see smfc_mam.h: the float arithmetic of the algorithm in smfc_mam_shared.h.
 */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF /* no fused a*b+c (gcc ignores the pragma: -ffp-contract=off) */
#endif
#include "smfc_mam.h"

#define MAM_FN(name) name##_f
#define MAM_T smfc_real
#define MAM_U smfc_real
#define MAM_ACC smfc_real
#define MAM_WSUM smfc_real
#define MAM_ONE SMFC_R(1.0)
#define MAM_MUL(a, b) ((a) * (b))
#define MAM_AGG_SUM(fs, m, v) ((m) + (v)) /* fs: the fixed-point scaling (none here) */
#define MAM_HALF(acc, total) ((acc) >= SMFC_R(0.5) * (total))
#define MAM_FINITE(v) smfc_isfinite_f(v)
#define MAM_FIRE_MIN 0

/* x at the sample position num / den: lo + dx (num / den) */
static smfc_real mam_point(const smfc_mam_system_f *fs, smfc_real num, smfc_real den)
{
    return fs->lo + fs->dx * (num / den);
}

static smfc_real mam_mid(smfc_real y_l, smfc_real y_r)
{
    return SMFC_R(0.5) * (y_l + y_r);
}

/* TSK rule r's output: its singleton, or the first-order row c0 + sum_j a_j x_j (3.20) */
static smfc_real mam_rule_output(const smfc_t1_system_f *fs, const smfc_tsk_f *tsk, unsigned r,
                                 const smfc_real *x)
{
    const smfc_real *row;
    smfc_real y;
    unsigned j;
    if (tsk == NULL) {
        return fs->consequents[r];
    }
    row = &tsk->rows[r * (fs->n_inputs + 1u)];
    y = row[0];
    for (j = 0u; j < fs->n_inputs; ++j) {
        y = y + row[1u + j] * x[j];
    }
    return y;
}

static smfc_real mam_ratio(smfc_real num, smfc_real den)
{
    return num / den;
}

#include "smfc_mam_shared.h"
