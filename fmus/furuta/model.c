/* Rotary inverted pendulum (Furuta; plants.md section 15, Quanser QUBE-Servo 2 values) for
 * the shared FMU core (smfc_fmu_model.h), FMI 2 and 3.
 *
 * q = (theta, alpha): arm angle, pendulum angle (alpha = 0 upright, positive in the direction
 * of increasing theta). With Jp = J_pc + m_p L_p^2 / 4 and h = m_p L_p L_r / 2 (Lagrange,
 * slender-rod inertia):
 *
 *   (J_r + m_p L_r^2 + Jp sin^2 a) theta'' + h cos a alpha''
 *       = tau - D_r theta' - 2 Jp sin a cos a theta' alpha' + h sin a alpha'^2
 *   h cos a theta'' + Jp alpha''
 *       = -D_p alpha' + Jp sin a cos a theta'^2 + (m_p g L_p / 2) sin a
 *
 * with tau = (k_t / R_m) (V - k_m theta') and V = V_m clipped to [-v_max, v_max]. The 2x2 mass
 * matrix is solved by Cramer's rule. doStep(t, h) integrates with classical RK4 over
 * n = ceil(h/dt_max - 1e-9) equal substeps with V_m held (smfc_plant.h). The outputs are the
 * states. A singular mass matrix (J_r = J_pc = 0 with the pendulum upright) makes the
 * derivative NaN: the step is discarded.
 */
#include <math.h>

#define SMFC_PLANT_STATE SMFC_IDX_theta
#define SMFC_PLANT_INITIAL SMFC_IDX_theta0
#define SMFC_PLANT_N_STATES 4
#define SMFC_PLANT_OWN_STEP
#include "smfc_plant.h"

/* the states, and their initial values, are consecutive in plant.json (else this fails) */
typedef char furuta_layout_check[SMFC_IDX_dalpha == SMFC_IDX_theta + 3 &&
                                 SMFC_IDX_dalpha0 == SMFC_IDX_theta0 + 3 ? 1 : -1];

/* x' = f(x, V); NaN accelerations when the mass matrix is singular (J_r = J_pc = 0 at
 * alpha = 0): the model is undefined there */
static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    const double *v = m->v;
    double m_p = v[SMFC_IDX_m_p], L_p = v[SMFC_IDX_L_p], L_r = v[SMFC_IDX_L_r];
    double v_max = v[SMFC_IDX_v_max], V_m = v[SMFC_IDX_V_m];
    double sa = sin(x[1]);
    double ca = cos(x[1]);
    double jp = v[SMFC_IDX_J_pc] + 0.25 * m_p * L_p * L_p;
    double h = 0.5 * m_p * L_p * L_r;
    double volts = V_m > v_max ? v_max : (V_m < -v_max ? -v_max : V_m);
    double tau = v[SMFC_IDX_k_t] / v[SMFC_IDX_R_m] * (volts - v[SMFC_IDX_k_m] * x[2]);
    double m11 = v[SMFC_IDX_J_r] + m_p * L_r * L_r + jp * sa * sa;
    double m12 = h * ca;
    double r1 = tau - v[SMFC_IDX_D_r] * x[2] - 2.0 * jp * sa * ca * x[2] * x[3]
                + h * sa * x[3] * x[3];
    double r2 = -v[SMFC_IDX_D_p] * x[3] + jp * sa * ca * x[2] * x[2]
                + 0.5 * m_p * v[SMFC_IDX_g] * L_p * sa;
    double det = m11 * jp - m12 * m12;
    (void)t; /* time-invariant */
    dx[0] = x[2];
    dx[1] = x[3];
    if (!(det > 0.0)) {
        dx[2] = NAN;
        dx[3] = NAN;
        return;
    }
    dx[2] = (jp * r1 - m12 * r2) / det;
    dx[3] = (m11 * r2 - m12 * r1) / det;
}

smfc_model_status model_do_step(ModelData *m, double t, double h, const char **message)
{
    smfc_model_status st = smfc_plant_step(m, t, h, message);
    if (st == SMFC_MODEL_DISCARD) {
        *message = "the Furuta pendulum state is no longer finite (or its mass matrix singular: "
                   "J_r = J_pc = 0 with the pendulum upright)";
    }
    return st;
}
