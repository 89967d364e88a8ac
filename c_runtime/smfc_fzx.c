/*
 * smfc_fzx.c -- normalised firings and interval type-2 systems (see the header).
 */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF /* no fused a*b+c (gcc ignores the pragma: -ffp-contract=off) */
#endif
#include "smfc_fzx.h"

static smfc_real firing(const signed char *ante, unsigned n_inputs, const unsigned *offset,
                        const smfc_real *grades, smfc_tnorm tnorm)
{
    smfc_real f = SMFC_R(1.0);
    unsigned j;
    for (j = 0u; j < n_inputs; ++j) {
        if (ante[j] >= 0) {
            const smfc_real g = grades[offset[j] + (unsigned)ante[j]];
            if (tnorm == SMFC_TNORM_MIN) {
                f = g < f ? g : f;
            } else {
                f = f * g;
            }
        }
    }
    return f;
}

void smfc_normalise_f(const smfc_real *f, unsigned n, smfc_real *h)
{
    smfc_real total = SMFC_R(0.0);
    unsigned i;
    for (i = 0u; i < n; ++i) {
        total = total + f[i];
    }
    for (i = 0u; i < n; ++i) {
        h[i] = total > SMFC_R(0.0) ? f[i] / total : SMFC_R(0.0);
    }
}

void smfc_it2_mf_eval_f(const smfc_it2_mf_f *mf, smfc_real x, smfc_real *lo, smfc_real *hi)
{
    switch (mf->mf.kind) {
    case SMFC_MF_IT2_GMEAN:
        smfc_mf_it2_gmean_f(mf, x, lo, hi);
        return;
    case SMFC_MF_IT2_GSIGMA:
        smfc_mf_it2_gsigma_f(mf, x, lo, hi);
        return;
    case SMFC_MF_IT2_TWIDTH:
        smfc_mf_it2_twidth_f(mf, x, lo, hi);
        return;
    case SMFC_MF_IT2_TCENTRE:
        smfc_mf_it2_tcentre_f(mf, x, lo, hi);
        return;
    case SMFC_MF_IT2_ELLIP:
        smfc_mf_it2_ellip_f(mf, x, lo, hi);
        return;
    default: /* a type-1 MF: [mu, mu] (0 for an unknown kind) */
        *lo = smfc_mf_eval_f(&mf->mf, x);
        *hi = *lo;
        return;
    }
}

/* the end of an IT2 evaluation on its firings: type reduction when they are finite and one
 * upper firing is > 0 (fired, any), else the no_fire values and SMFC_FLAG_NO_FIRE */
SMFC_BODY unsigned it2_finish(const smfc_it2_system_f *fs, const unsigned short *order,
                              int fired, int any, const smfc_real *f_lo, const smfc_real *f_hi,
                              smfc_tr_slot_f *work, smfc_real *y, smfc_real *y_l, smfc_real *y_r)
{
    if (fired && any &&
        (order != NULL ? smfc_tr_reduce_ordered_f(fs->reducer, fs->c_lo, fs->c_hi, f_lo, f_hi,
                                                  fs->n_rules, order, fs->q, fs->no_fire,
                                                  fs->no_fire, work, y_l, y_r)
                       : smfc_tr_reduce_f(fs->reducer, fs->c_lo, fs->c_hi, f_lo, f_hi,
                                          fs->n_rules, fs->q, fs->no_fire, fs->no_fire, work,
                                          y_l, y_r)) == SMFC_TR_OK) {
        *y = SMFC_R(0.5) * (*y_l + *y_r);
        return 0u;
    }
    *y_l = fs->no_fire;
    *y_r = fs->no_fire;
    *y = fs->no_fire;
    return SMFC_FLAG_NO_FIRE;
}

/* smfc_it2_eval_f and smfc_it2o_eval_f (order NULL: the reducer sorts) */
SMFC_BODY unsigned it2_eval(const smfc_it2_system_f *fs, const unsigned short *order,
                            const smfc_real *x, const smfc_it2_work_f *w, smfc_real *y,
                            smfc_real *y_l, smfc_real *y_r)
{
    unsigned offset[SMFC_MAX_INPUTS];
    unsigned j;
    unsigned r;
    unsigned n = 0u;
    int fired = 1;
    int any = 0;

    if (fs->n_inputs > SMFC_MAX_INPUTS) {
        fired = 0;
    } else {
        for (j = 0u; j < fs->n_inputs; ++j) {
            const smfc_it2_input_f *in = &fs->inputs[j];
            unsigned k;
            offset[j] = n;
            for (k = 0u; k < in->n_mfs; ++k, ++n) {
                smfc_it2_mf_eval_f(&in->mfs[k], x[j], &w->g_lo[n], &w->g_hi[n]);
            }
        }
        for (r = 0u; r < fs->n_rules; ++r) {
            const signed char *ante = &fs->antecedents[r * fs->n_inputs];
            w->f_lo[r] = firing(ante, fs->n_inputs, offset, w->g_lo, fs->tnorm);
            w->f_hi[r] = firing(ante, fs->n_inputs, offset, w->g_hi, fs->tnorm);
            if (!(smfc_isfinite_f(w->f_lo[r]) && smfc_isfinite_f(w->f_hi[r]))) {
                fired = 0;
            }
            if (w->f_hi[r] > SMFC_R(0.0)) {
                any = 1;
            }
        }
    }
    return it2_finish(fs, order, fired, any, w->f_lo, w->f_hi, w->work, y, y_l, y_r);
}

unsigned smfc_it2_eval_f(const smfc_it2_system_f *fs, const smfc_real *x,
                         const smfc_it2_work_f *w, smfc_real *y, smfc_real *y_l, smfc_real *y_r)
{
    return it2_eval(fs, NULL, x, w, y, y_l, y_r);
}

unsigned smfc_it2o_eval_f(const smfc_it2_system_f *fs, const unsigned short *order,
                          const smfc_real *x, const smfc_it2_work_f *w, smfc_real *y, smfc_real *y_l,
                          smfc_real *y_r)
{
    return it2_eval(fs, order, x, w, y, y_l, y_r);
}

unsigned smfc_it2_reduce_f(const smfc_it2_system_f *fs, const unsigned short *order,
                           const smfc_real *f_lo, const smfc_real *f_hi, smfc_tr_slot_f *work,
                           smfc_real *y, smfc_real *y_l, smfc_real *y_r)
{
    /* no pass of its own over the firings: the reducer's check refuses non-finite ones
     * (SMFC_TR_INVALID) and finds none > 0 (SMFC_TR_NO_FIRE), both the no_fire result */
    return it2_finish(fs, order, 1, 1, f_lo, f_hi, work, y, y_l, y_r);
}
