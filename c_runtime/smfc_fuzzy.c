/*
 * smfc_fuzzy.c -- see smfc_fuzzy.h. Each line mirrors smfc_fmi/reference/fuzzy.py: keep the
 * two in step (same operations in the same order, same comparisons).
 */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF /* no fused a*b+c (gcc ignores the pragma: -ffp-contract=off) */
#endif
#include "smfc_fuzzy.h"

smfc_real smfc_mf_eval_f(const smfc_mf_f *mf, smfc_real x)
{
    switch (mf->kind) {
    case SMFC_MF_TRAP:
        return smfc_mf_trap_f(mf, x);
    case SMFC_MF_LSHOULDER:
        return smfc_mf_lshoulder_f(mf, x);
    case SMFC_MF_RSHOULDER:
        return smfc_mf_rshoulder_f(mf, x);
    case SMFC_MF_GAUSS:
        return smfc_mf_gauss_f(mf, x);
    case SMFC_MF_BELL:
        return smfc_mf_bell_f(mf, x);
    case SMFC_MF_SIGMOID:
        return smfc_mf_sigmoid_f(mf, x);
    default:
        return SMFC_R(0.0);
    }
}

unsigned smfc_t1_eval_f(const smfc_t1_system_f *fs, const smfc_tsk_f *tsk, const smfc_real *x,
                        smfc_real *f, smfc_real *y)
{
    smfc_real grades[SMFC_MAX_INPUTS][SMFC_MAX_MFS_PER_INPUT];
    smfc_real num = SMFC_R(0.0);
    smfc_real den = SMFC_R(0.0);
    unsigned j;
    unsigned r;

    if (fs->n_inputs > SMFC_MAX_INPUTS) {
        *y = fs->no_fire;
        return SMFC_FLAG_NO_FIRE;
    }
    /* grades of every input in every MF of its variable */
    for (j = 0u; j < fs->n_inputs; ++j) {
        const smfc_t1_input_f *in = &fs->inputs[j];
        unsigned k;
        if (in->n_mfs > SMFC_MAX_MFS_PER_INPUT) {
            *y = fs->no_fire;
            return SMFC_FLAG_NO_FIRE;
        }
        for (k = 0u; k < in->n_mfs; ++k) {
            grades[j][k] = smfc_mf_eval_f(&in->mfs[k], x[j]);
        }
    }
    /* firing f of each rule, accumulated into sum(f y_r) and sum(f) */
    for (r = 0u; r < fs->n_rules; ++r) {
        const signed char *ante = &fs->antecedents[r * fs->n_inputs];
        smfc_real fr = SMFC_R(1.0);
        smfc_real yr;
        for (j = 0u; j < fs->n_inputs; ++j) {
            if (ante[j] >= 0) {
                const smfc_real g = grades[j][(unsigned)ante[j]];
                if (fs->tnorm == SMFC_TNORM_MIN) {
                    fr = g < fr ? g : fr;
                } else {
                    fr = fr * g;
                }
            }
        }
        if (tsk != NULL) { /* first-order TSK: y_r = c0 + sum_j a_j x_j */
            const smfc_real *row = &tsk->rows[r * (fs->n_inputs + 1u)];
            yr = row[0];
            for (j = 0u; j < fs->n_inputs; ++j) {
                yr = yr + row[1u + j] * x[j];
            }
        } else {
            yr = fs->consequents[r];
        }
        if (f != NULL) {
            f[r] = fr;
        }
        num = num + fr * yr;
        den = den + fr;
    }
    if (!(den > SMFC_R(0.0))) {
        *y = fs->no_fire;
        return SMFC_FLAG_NO_FIRE;
    }
    *y = num / den;
    return 0u;
}
