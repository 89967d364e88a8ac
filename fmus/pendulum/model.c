/* Pendulum plant (plants.md section 9) for the shared FMU core (smfc_fmu_model.h), FMI 2 and 3.
 *
 *   x1' = x2,   x2' = (g/l) sin x1 + u/(m l^2)        theta = x1 (0 upright), dtheta = x2
 *
 * doStep(t, h) integrates with classical RK4 over n = ceil(h/dt_max - 1e-9) equal substeps
 * with u held (smfc_plant.h). The outputs are the states; before the first step they equal
 * theta0/dtheta0. More than 1e6 substeps in one doStep is an error (the call changes nothing).
 */
#include <math.h>

#define SMFC_PLANT_STATE SMFC_IDX_theta
#define SMFC_PLANT_INITIAL SMFC_IDX_theta0
#define SMFC_PLANT_N_STATES 2
#include "smfc_plant.h"

static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    const double *v = m->v;
    double l = v[SMFC_IDX_l];
    (void)t; /* time-invariant */
    dx[0] = x[1];
    dx[1] = v[SMFC_IDX_g] / l * sin(x[0]) + v[SMFC_IDX_u] / (v[SMFC_IDX_m] * l * l);
}
