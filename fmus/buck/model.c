/* DC-DC buck converter, averaged model in continuous conduction (plants.md section 14; the
 * book's section 5.4 is lost, so this is the textbook model with assumed values), shared FMU
 * core.
 *
 *   L iL' = d vin - vC - rL iL
 *   C vC' = iL - vC / R
 *
 * d = duty cycle, clamped to [0, 1] here (a real modulator saturates); vin and R are inputs
 * so that line and load steps are disturbances. doStep integrates with RK4 (smfc_plant.h),
 * the inputs held.
 */
#include "smfc_plant.h"

void model_start(ModelData *m, double t_start)
{
    (void)t_start; /* the states from their initial values */
    smfc_plant_copy(m, SMFC_IDX_iL, SMFC_IDX_iL0, 2);
}

static void deriv(const ModelData *m, const double *x, double *dx)
{
    const double *v = m->v;
    double d = v[SMFC_IDX_d];
    d = d < 0.0 ? 0.0 : d > 1.0 ? 1.0 : d; /* the duty cycle saturates */
    dx[0] = (d * v[SMFC_IDX_vin] - x[1] - v[SMFC_IDX_rL] * x[0]) / v[SMFC_IDX_L];
    dx[1] = (x[0] - x[1] / v[SMFC_IDX_R]) / v[SMFC_IDX_C];
}

smfc_model_status model_do_step(ModelData *m, double t, double h, const char **message)
{
    (void)t; /* autonomous apart from the inputs */
    return smfc_plant_rk4(m, deriv, &m->v[SMFC_IDX_iL], 2, h, m->v[SMFC_IDX_dt_max], message);
}
