/* Magnetic levitation (book Example 1.3, eq. 1.38; plants.md section 1), shared FMU core.
 *
 *   x1' = x2
 *   x2' = g - C x3^2 / (m x1^2)
 *   x3' = -(R/L) x3 + (2C/L) x2 x3 / x1^2 + u/L
 *
 * x1 = distance of the ball below the magnet [m], x2 its velocity, x3 the coil current, u the
 * coil voltage. m, g, R, L are Table 1.2's; C = 1e-4 is assumed (the book does not give it).
 * doStep integrates with RK4 (smfc_plant.h), u held; a step that ends with x1 <= 0 (the ball
 * at the magnet, where the model is singular) or a non-finite state is discarded.
 */
#define SMFC_PLANT_STATE SMFC_IDX_x1
#define SMFC_PLANT_INITIAL SMFC_IDX_x1_0
#define SMFC_PLANT_N_STATES 3
#define SMFC_PLANT_OWN_STEP
#include "smfc_plant.h"

static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    const double *v = m->v;
    double c = v[SMFC_IDX_C], l = v[SMFC_IDX_L];
    double x1sq = x[0] * x[0];
    (void)t; /* time-invariant */
    dx[0] = x[1];
    dx[1] = v[SMFC_IDX_g] - c * x[2] * x[2] / (v[SMFC_IDX_m] * x1sq);          /* (1.38) */
    dx[2] = -v[SMFC_IDX_R] / l * x[2] + 2.0 * c / l * x[1] * x[2] / x1sq + v[SMFC_IDX_u] / l;
}

smfc_model_status model_do_step(ModelData *m, double t, double h, const char **message)
{
    smfc_model_status st;
    st = smfc_plant_step(m, t, h, message);
    if (st == SMFC_MODEL_OK && !(m->v[SMFC_IDX_x1] > 0.0)) {
        *message = "the ball reached the magnet (x1 <= 0)";
        return SMFC_MODEL_DISCARD;
    }
    return st;
}
