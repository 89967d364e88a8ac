/* Ball and beam (book Example 1.5, eq. 1.73; plants.md section 3), shared FMU core.
 *
 *   x1' = x2,  x2' = B (x1 x4^2 - g sin x3),  x3' = x4,  x4' = u
 *
 * x1 = ball position r on the beam, x3 = beam angle theta, u = the beam's angular
 * acceleration. B = 5/7 (a solid ball) is assumed: the book does not give it. doStep
 * integrates with RK4 (smfc_plant.h), u held.
 */
#include <math.h>

#define SMFC_PLANT_STATE SMFC_IDX_r
#define SMFC_PLANT_INITIAL SMFC_IDX_r0
#define SMFC_PLANT_N_STATES 4
#include "smfc_plant.h"

static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    const double *v = m->v;
    (void)t; /* time-invariant */
    dx[0] = x[1];
    dx[1] = v[SMFC_IDX_B] * (x[0] * x[3] * x[3] - v[SMFC_IDX_g] * sin(x[2]));   /* (1.73) */
    dx[2] = x[3];
    dx[3] = v[SMFC_IDX_u];
}
