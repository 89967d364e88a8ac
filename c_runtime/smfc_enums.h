/*
 * smfc_enums.h -- the enumerations shared by the float (_f) and the fixed-point (_q) runtime:
 * membership function kinds, t-norms, type-reduction methods, the reducer return codes, the
 * step flags and the buffer limits of one fuzzy system.
 *
 * Generated from smfc_fmi/catalog.py (enums_header); do not edit. The code generator prints
 * the enumerator NAMES, never their values.
 */
#ifndef SMFC_ENUMS_H
#define SMFC_ENUMS_H

#ifdef __cplusplus
extern "C" {
#endif

/* membership function kinds (coefficients: smfc_fmi/catalog.py MF_KINDS) */
typedef enum {
    SMFC_MF_TRAP = 0,         /* trapezoid (and triangle), clip01(min((x-a) ka, (d-x) kd)) (3.9) */
    SMFC_MF_LSHOULDER = 1,    /* left shoulder, clip01((b-x) k) */
    SMFC_MF_RSHOULDER = 2,    /* right shoulder, clip01((x-a) k) */
    SMFC_MF_GAUSS = 3,        /* Gaussian, exp(-(x-m)^2 k) (3.7, 6.203) */
    SMFC_MF_BELL = 4,         /* generalised bell, 1 / (1 + |(x-c) ia|^(2b)) (3.8) */
    SMFC_MF_SIGMOID = 5,      /* sigmoid, 1 / (1 + exp(-a (x-m))) (3.6) */
    SMFC_MF_IT2_GMEAN = 8,    /* interval type-2 Gaussian with uncertain mean (3.15-3.16) */
    SMFC_MF_IT2_GSIGMA = 9,   /* interval type-2 Gaussian with uncertain spread */
    SMFC_MF_IT2_TWIDTH = 10,  /* interval type-2 triangle with uncertain width (3.17) */
    SMFC_MF_IT2_TCENTRE = 11, /* interval type-2 triangle with uncertain centre (3.17) */
    SMFC_MF_IT2_ELLIP = 12    /* interval type-2 elliptic (3.18) */
} smfc_mf_kind;

/* t-norms of a rule's antecedent grades */
typedef enum {
    SMFC_TNORM_PROD = 0, /* product of the antecedent grades */
    SMFC_TNORM_MIN = 1   /* minimum of the antecedent grades */
} smfc_tnorm;

/* s-norms of OR rules */
typedef enum {
    SMFC_SNORM_MAX = 0,    /* maximum of the antecedent grades */
    SMFC_SNORM_PROBOR = 1  /* probabilistic or, a + b - a b */
} smfc_snorm;

/* Mamdani implication of a firing and an output grade */
typedef enum {
    SMFC_IMP_MIN = 0,  /* min(f, g): the output set clipped at the firing */
    SMFC_IMP_PROD = 1  /* f g: the output set scaled by the firing */
} smfc_implication;

/* Mamdani aggregation of the implied output sets */
typedef enum {
    SMFC_AGG_MAX = 0,    /* maximum over the rules */
    SMFC_AGG_SUM = 1,    /* sum over the rules */
    SMFC_AGG_PROBOR = 2  /* probabilistic or over the rules, a + b - a b */
} smfc_aggregation;

/* Mamdani defuzzification of the sampled output set */
typedef enum {
    SMFC_DEFUZZ_CENTROID = 0, /* sum x_k mu_k / sum mu_k */
    SMFC_DEFUZZ_BISECTOR = 1, /* first x_k where the running sum of mu reaches half of the total */
    SMFC_DEFUZZ_MOM = 2,      /* mean of the x_k where mu is maximum */
    SMFC_DEFUZZ_SOM = 3,      /* smallest x_k where mu is maximum */
    SMFC_DEFUZZ_LOM = 4       /* largest x_k where mu is maximum */
} smfc_defuzz;

/* interval type-2 type-reduction methods (smfc_tr.h, smfc_tr_q.h) */
typedef enum {
    SMFC_TR_KM = 0,          /* Karnik-Mendel (3.26-3.35) */
    SMFC_TR_EKM = 1,         /* enhanced Karnik-Mendel (3.36-3.42) */
    SMFC_TR_IASC = 2,        /* iterative algorithm with stop condition (Duran et al. 2008) */
    SMFC_TR_EIASC = 3,       /* enhanced IASC (Wu and Nie 2011, 3.3.3.11) */
    SMFC_TR_SORTFREE = 4,    /* sorting-free centre of sets (3.51-3.60) */
    SMFC_TR_NT = 5,          /* Nie-Tan closed form (3.77) */
    SMFC_TR_BMM = 6,         /* Begian-Melek-Mendel closed form with weight q (3.61) */
    SMFC_TR_FIRST_ORDER = 7, /* first-order approximation of KM (3.83, 3.89) */
    SMFC_TR_WM = 8           /* Wu-Mendel uncertainty bounds, midpoints */
} smfc_tr_method;

/* return codes of the type reducers */
#define SMFC_TR_OK 0         /* normal result */
#define SMFC_TR_NO_FIRE 1    /* every upper firing is 0: the no_fire values */
#define SMFC_TR_INVALID (-1) /* invalid inputs or method: the no_fire values */

/* status flags returned by every <name>_step */
#define SMFC_FLAG_NO_FIRE 1u   /* a fuzzy system had no firing rule and gave its no_fire value */
#define SMFC_FLAG_NONFINITE 2u /* an output was NaN or infinite (fixed point: saturated, or a non-finite input at the double boundary) */
#define SMFC_FLAG_DOMAIN 4u    /* an operation's argument was outside its domain (log, sqrt, pow) */

/* buffer limits of one fuzzy system */
#define SMFC_MAX_INPUTS 4         /* inputs of one fuzzy system */
#define SMFC_MAX_MFS_PER_INPUT 16 /* membership functions of one input (<= 127: signed char indices) */

#ifdef __cplusplus
}
#endif

#endif /* SMFC_ENUMS_H */
