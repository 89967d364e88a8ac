/* Lorenz system with a control input on x3 (book Example 2.5, eq. 2.134; plants.md section 8),
 * shared FMU core.
 *
 *   x1' = a1 (x2 - x1)
 *   x2' = x1 (a2 - x3) - x2
 *   x3' = x1 x2 - a3 x3 + u
 *
 * The book gives no coefficients: a1 = 10, a2 = 28, a3 = 8/3 (the classic values) are
 * assumed defaults. The divergence of the vector field is -(a1 + 1 + a3) everywhere (volumes
 * contract). doStep integrates with RK4 (smfc_plant.h), u held.
 */
#define SMFC_PLANT_STATE SMFC_IDX_x1
#define SMFC_PLANT_INITIAL SMFC_IDX_x1_0
#define SMFC_PLANT_N_STATES 3
#include "smfc_plant.h"

static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    const double *v = m->v;
    (void)t; /* time-invariant */
    dx[0] = v[SMFC_IDX_a1] * (x[1] - x[0]);                               /* (2.134) */
    dx[1] = x[0] * (v[SMFC_IDX_a2] - x[2]) - x[1];
    dx[2] = x[0] * x[1] - v[SMFC_IDX_a3] * x[2] + v[SMFC_IDX_u];
}
