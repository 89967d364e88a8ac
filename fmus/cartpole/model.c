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
 * doStep(t, h): classical RK4 in equal substeps <= dt_max, u held (smfc_plant_rk4.h).
 */
#include <math.h>

#include "smfc_fmu_model.h"
#include "smfc_fmu_config.h"
#include "smfc_plant_rk4.h"

struct ModelData {
    double v[SMFC_FMU_N_VARS]; /* every variable, by SMFC_IDX_ (outputs by model_evaluate) */
    double x[2];               /* state: x1 = theta, x2 = dtheta */
};

const size_t model_data_size = sizeof(struct ModelData);

void model_reset(ModelData *m)
{
    m->x[0] = 0.0;
    m->x[1] = 0.0;
}

void model_set_real(ModelData *m, size_t index, double value)
{
    m->v[index] = value;
}

double model_get_real(const ModelData *m, size_t index)
{
    return m->v[index];
}

void model_start(ModelData *m, double t_start)
{
    (void)t_start;
    m->x[0] = m->v[SMFC_IDX_theta0];
    m->x[1] = m->v[SMFC_IDX_dtheta0];
}

/* d(t): the amplitude steps from d_amp to d_amp2 at d_switch */
static double disturbance(const ModelData *m, double t)
{
    double amp = t < m->v[SMFC_IDX_d_switch] ? m->v[SMFC_IDX_d_amp] : m->v[SMFC_IDX_d_amp2];
    return amp * sin(m->v[SMFC_IDX_d_freq] * t);
}

void model_evaluate(ModelData *m, double t)
{
    m->v[SMFC_IDX_theta] = m->x[0];
    m->v[SMFC_IDX_dtheta] = m->x[1];
    m->v[SMFC_IDX_d] = disturbance(m, t);
}

/* (2.34) */
static void deriv(const ModelData *m, double t, const double *x, double *dx)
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

smfc_model_status model_do_step(ModelData *m, double t, double h, const char **message)
{
    return smfc_rk4_advance(m, deriv, 2, m->x, t, h, m->v[SMFC_IDX_dt_max], message);
}
