/* Inverted pendulum on a cart (book Examples 2.1 and 2.3, eq. 2.34; plants.md section 5) for
 * the shared FMU core (smfc_fmu_model.h), FMI 2 and 3.
 *
 *   x1' = x2
 *   x2' = [g sin x1 - m l a x2^2 cos x1 sin x1] / [l (4/3 - m a cos^2 x1)]
 *         + a cos x1 / [l (4/3 - m a cos^2 x1)] u + d(t),          a = 1 / (m + mc)   (2.34)
 *
 * x1 = 0 is upright. The book's values: m = 0.1 kg, mc = 1 kg, nominal g = 9.8 and l = 1 m
 * (the true g and l are not given: the nominal ones are the defaults). The disturbance
 * d(t) = d_amp sin(d_freq t) for t < d_switch and d_amp2 sin(d_freq t) from d_switch on
 * (Ex. 2.3: 0.1 sin t, then 0.9 sin t from 80 s); its waveform in Ex. 2.1 is not given
 * (|d| < 0.2 only). Output d is d(t) at the current time.
 * With u = d = 0, E = 1/2 m l^2 x2^2 (4/3 - m a cos^2 x1) + m g l cos x1 is conserved.
 * doStep(t, h): classical RK4 in equal substeps <= dt_max, u held (smfc_plant.h).
 */
#include <math.h>

#define SMFC_PLANT_STATE SMFC_IDX_theta
#define SMFC_PLANT_INITIAL SMFC_IDX_theta0
#define SMFC_PLANT_N_STATES 2
#define SMFC_PLANT_OWN_EVALUATE
#include "smfc_plant.h"

/* the states, and their initial values, are consecutive in plant.json (else this fails) */
typedef char cartpole_layout_check[SMFC_IDX_dtheta == SMFC_IDX_theta + 1 &&
                                   SMFC_IDX_dtheta0 == SMFC_IDX_theta0 + 1 ? 1 : -1];

/* d(t): the amplitude steps from d_amp to d_amp2 at d_switch */
static double disturbance(const ModelData *m, double t)
{
    double amp = t < m->v[SMFC_IDX_d_switch] ? m->v[SMFC_IDX_d_amp] : m->v[SMFC_IDX_d_amp2];
    return amp * sin(m->v[SMFC_IDX_d_freq] * t);
}

/* the states are outputs already; d is the disturbance now */
void model_evaluate(ModelData *m, double t)
{
    m->v[SMFC_IDX_d] = disturbance(m, t);
}

/* (2.34) */
static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    double mp = m->v[SMFC_IDX_m], l = m->v[SMFC_IDX_l], g = m->v[SMFC_IDX_g];
    double a = 1.0 / (mp + m->v[SMFC_IDX_mc]);
    double c = cos(x[0]);
    double s = sin(x[0]);
    double den = l * (4.0 / 3.0 - mp * a * c * c); /* > l / 3: m a < 1 */
    double drift = g * s - mp * l * a * x[1] * x[1] * c * s;
    dx[0] = x[1];
    dx[1] = drift / den + a * c / den * m->v[SMFC_IDX_u] + disturbance(m, t);
}
