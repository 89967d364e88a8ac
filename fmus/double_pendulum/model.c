/* Spring-coupled double inverted pendulum (book eqs 4.22; plants.md section 10), shared FMU
 * core. With a_i = m_i g r / J_i - k r^2 / (4 J_i), c_i = k r^2 / (4 J_i), f_i = k r (l - b) / (2 J_i):
 *
 *   theta1'' = a1 sin theta1 + f1 + u1 / J1 + c1 sin theta2
 *   theta2'' = a2 sin theta2 - f2 + u2 / J2 + c2 sin theta1
 *
 * The book prints sin(x12) in the last term of the second equation: x11 = theta1 is meant
 * (plants.md); the opposite signs of the spring's constant terms are the book's. theta = 0 is
 * upright. doStep integrates with RK4 (smfc_plant.h), u1 and u2 held.
 */
#include <math.h>

#define SMFC_PLANT_STATE SMFC_IDX_theta1
#define SMFC_PLANT_INITIAL SMFC_IDX_theta1_0
#define SMFC_PLANT_N_STATES 4
#include "smfc_plant.h"

static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    const double *v = m->v;
    double k = v[SMFC_IDX_k], r = v[SMFC_IDX_r], j1 = v[SMFC_IDX_J1], j2 = v[SMFC_IDX_J2];
    double spring = k * r * r / 4.0;                                  /* k r^2 / 4 */
    double offset = k * r * (v[SMFC_IDX_l] - v[SMFC_IDX_b]) / 2.0;    /* k r (l - b) / 2 */
    double s1 = sin(x[0]), s2 = sin(x[2]);
    (void)t; /* time-invariant */
    dx[0] = x[1];
    dx[1] = (v[SMFC_IDX_m1] * v[SMFC_IDX_g] * r - spring) / j1 * s1 + offset / j1
            + v[SMFC_IDX_u1] / j1 + spring / j1 * s2;                   /* (4.22) */
    dx[2] = x[3];
    dx[3] = (v[SMFC_IDX_m2] * v[SMFC_IDX_g] * r - spring) / j2 * s2 - offset / j2
            + v[SMFC_IDX_u2] / j2 + spring / j2 * s1;                   /* (4.22), sin x11 */
}
