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
#define SMFC_PLANT_STATE SMFC_IDX_iL
#define SMFC_PLANT_INITIAL SMFC_IDX_iL0
#define SMFC_PLANT_N_STATES 2
#include "smfc_plant.h"

static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    const double *v = m->v;
    double d = v[SMFC_IDX_d];
    (void)t; /* time-invariant */
    d = d < 0.0 ? 0.0 : d > 1.0 ? 1.0 : d; /* the duty cycle saturates */
    dx[0] = (d * v[SMFC_IDX_vin] - x[1] - v[SMFC_IDX_rL] * x[0]) / v[SMFC_IDX_L];
    dx[1] = (x[0] - x[1] / v[SMFC_IDX_R]) / v[SMFC_IDX_C];
}
