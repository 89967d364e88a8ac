/* The autonomous test systems of the book's Examples 1.6 and 1.7 (plants.md section 4) as one
 * family with an input, shared FMU core.
 *
 *   x1' = x2 - a x1
 *   x2' = -x1 - b x2 - c x2 |x1| + d x2 |x2| + u
 *
 * Ex. 1.6: (a, b, c, d) = (0.1, 1, 1, 0), the defaults (V = (x1^2 + x2^2)/2 decreases:
 * V' = -0.1 x1^2 - x2^2 - x2^2 |x1|); Ex. 1.7: (0, 0, 0, 1) (V' = x2^2 |x2| >= 0, unstable).
 * With u = 0 these are the book's autonomous systems. doStep integrates with RK4
 * (smfc_plant.h), u held.
 */
#define SMFC_PLANT_STATE SMFC_IDX_x1
#define SMFC_PLANT_INITIAL SMFC_IDX_x1_0
#define SMFC_PLANT_N_STATES 2
#include "smfc_plant.h"

static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    const double *v = m->v;
    (void)t; /* time-invariant */
    dx[0] = x[1] - v[SMFC_IDX_a] * x[0];                                  /* Ex. 1.6 / 1.7 */
    dx[1] = -x[0] - v[SMFC_IDX_b] * x[1] - v[SMFC_IDX_c] * x[1] * fabs(x[0])
            + v[SMFC_IDX_d] * x[1] * fabs(x[1]) + v[SMFC_IDX_u];
}
