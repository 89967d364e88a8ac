/* Single-link flexible-joint robot (book Example 2.2, eq. 2.56; plants.md section 6) for the
 * shared FMU core (smfc_fmu_model.h), FMI 2 and 3.
 *
 *   x1' = x2,   x2' = -(M g L / I) sin x1 - (k / I) (x1 - x3)
 *   x3' = x4,   x4' = (k / J) (x1 - x3) + u / J
 *
 * x1 = q1 the link angle (0 hanging down), x3 = q2 the rotor angle reflected through the gear.
 * The book's values: M = 1 kg, L = 1 m, I = J = 1 kg m^2, g = 9.8, k = 1 (its "K", a torsional
 * stiffness printed in N/m). Initial values are not given (parameters q1_0 ... dq2_0).
 * Equilibria: x2 = x4 = 0, x3 = x1 + (M g L / k) sin x1 with u = M g L sin x1.
 * With u = 0, E = 1/2 I x2^2 + 1/2 J x4^2 + 1/2 k (x1 - x3)^2 + M g L (1 - cos x1) is conserved.
 * doStep(t, h): classical RK4 in equal substeps <= dt_max, u held (smfc_plant.h).
 */
#include <math.h>

#define SMFC_PLANT_STATE SMFC_IDX_q1
#define SMFC_PLANT_INITIAL SMFC_IDX_q1_0
#define SMFC_PLANT_N_STATES 4
#include "smfc_plant.h"

/* the states, and their initial values, are consecutive in plant.json (else this fails) */
typedef char flexible_joint_layout_check[SMFC_IDX_dq2 == SMFC_IDX_q1 + 3 &&
                                         SMFC_IDX_dq2_0 == SMFC_IDX_q1_0 + 3 ? 1 : -1];

/* (2.56) */
static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    double inertia = m->v[SMFC_IDX_I], rotor = m->v[SMFC_IDX_J], k = m->v[SMFC_IDX_k];
    double mgl = m->v[SMFC_IDX_M] * m->v[SMFC_IDX_g] * m->v[SMFC_IDX_L];
    double twist = x[0] - x[2];
    (void)t; /* time-invariant */
    dx[0] = x[1];
    dx[1] = -(mgl * sin(x[0]) + k * twist) / inertia;
    dx[2] = x[3];
    dx[3] = (k * twist + m->v[SMFC_IDX_u]) / rotor;
}
