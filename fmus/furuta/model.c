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
 * n = ceil(h/dt_max - 1e-9) equal substeps with V_m held. The outputs are the states.
 */
#include <math.h>

#include "smfc_fmu_model.h"
#include "smfc_fmu_config.h"

/* more substeps than this in one doStep is treated as an error (h/dt_max far too large) */
#define MAX_SUBSTEPS 1000000.0
#define N_STATES 4

struct ModelData {
    double R_m, k_t, k_m, J_r, L_r, m_p, L_p, J_pc, g, D_r, D_p, v_max; /* physical parameters */
    double x0[N_STATES], dt_max;                                        /* start, integrator */
    double V_m;                                                         /* input */
    double x[N_STATES]; /* state: theta, alpha, dtheta, dalpha */
};

const size_t model_data_size = sizeof(struct ModelData);

void model_reset(ModelData *m)
{
    int i;
    for (i = 0; i < N_STATES; i++) {
        m->x[i] = 0.0;
    }
}

void model_set_real(ModelData *m, size_t index, double value)
{
    switch (index) {
    case SMFC_IDX_R_m: m->R_m = value; break;
    case SMFC_IDX_k_t: m->k_t = value; break;
    case SMFC_IDX_k_m: m->k_m = value; break;
    case SMFC_IDX_J_r: m->J_r = value; break;
    case SMFC_IDX_L_r: m->L_r = value; break;
    case SMFC_IDX_m_p: m->m_p = value; break;
    case SMFC_IDX_L_p: m->L_p = value; break;
    case SMFC_IDX_J_pc: m->J_pc = value; break;
    case SMFC_IDX_g: m->g = value; break;
    case SMFC_IDX_D_r: m->D_r = value; break;
    case SMFC_IDX_D_p: m->D_p = value; break;
    case SMFC_IDX_v_max: m->v_max = value; break;
    case SMFC_IDX_theta0: m->x0[0] = value; break;
    case SMFC_IDX_alpha0: m->x0[1] = value; break;
    case SMFC_IDX_dtheta0: m->x0[2] = value; break;
    case SMFC_IDX_dalpha0: m->x0[3] = value; break;
    case SMFC_IDX_dt_max: m->dt_max = value; break;
    case SMFC_IDX_V_m: m->V_m = value; break;
    default: break; /* outputs are never set (the layer refuses) */
    }
}

double model_get_real(const ModelData *m, size_t index)
{
    switch (index) {
    case SMFC_IDX_R_m: return m->R_m;
    case SMFC_IDX_k_t: return m->k_t;
    case SMFC_IDX_k_m: return m->k_m;
    case SMFC_IDX_J_r: return m->J_r;
    case SMFC_IDX_L_r: return m->L_r;
    case SMFC_IDX_m_p: return m->m_p;
    case SMFC_IDX_L_p: return m->L_p;
    case SMFC_IDX_J_pc: return m->J_pc;
    case SMFC_IDX_g: return m->g;
    case SMFC_IDX_D_r: return m->D_r;
    case SMFC_IDX_D_p: return m->D_p;
    case SMFC_IDX_v_max: return m->v_max;
    case SMFC_IDX_theta0: return m->x0[0];
    case SMFC_IDX_alpha0: return m->x0[1];
    case SMFC_IDX_dtheta0: return m->x0[2];
    case SMFC_IDX_dalpha0: return m->x0[3];
    case SMFC_IDX_dt_max: return m->dt_max;
    case SMFC_IDX_V_m: return m->V_m;
    case SMFC_IDX_theta: return m->x[0];
    case SMFC_IDX_alpha: return m->x[1];
    case SMFC_IDX_dtheta: return m->x[2];
    case SMFC_IDX_dalpha: return m->x[3];
    default: return 0.0;
    }
}

void model_start(ModelData *m, double t_start)
{
    int i;
    (void)t_start;
    for (i = 0; i < N_STATES; i++) {
        m->x[i] = m->x0[i];
    }
}

void model_evaluate(ModelData *m, double t)
{
    (void)m; /* the outputs are the states */
    (void)t;
}

/* x' = f(x, V); returns 0 when the mass matrix is singular (J_r = J_pc = 0 at alpha = 0) */
static int deriv(const ModelData *m, const double x[N_STATES], double dx[N_STATES])
{
    double sa = sin(x[1]);
    double ca = cos(x[1]);
    double jp = m->J_pc + 0.25 * m->m_p * m->L_p * m->L_p;
    double h = 0.5 * m->m_p * m->L_p * m->L_r;
    double v = m->V_m > m->v_max ? m->v_max : (m->V_m < -m->v_max ? -m->v_max : m->V_m);
    double tau = m->k_t / m->R_m * (v - m->k_m * x[2]);
    double m11 = m->J_r + m->m_p * m->L_r * m->L_r + jp * sa * sa;
    double m12 = h * ca;
    double r1 = tau - m->D_r * x[2] - 2.0 * jp * sa * ca * x[2] * x[3] + h * sa * x[3] * x[3];
    double r2 = -m->D_p * x[3] + jp * sa * ca * x[2] * x[2] + 0.5 * m->m_p * m->g * m->L_p * sa;
    double det = m11 * jp - m12 * m12;
    if (!(det > 0.0)) {
        return 0;
    }
    dx[0] = x[2];
    dx[1] = x[3];
    dx[2] = (jp * r1 - m12 * r2) / det;
    dx[3] = (m11 * r2 - m12 * r1) / det;
    return 1;
}

/* one classical RK4 step of dt with V_m held; 0 (nothing changed) on a singular mass matrix */
static int rk4_step(ModelData *m, double dt)
{
    double k1[N_STATES], k2[N_STATES], k3[N_STATES], k4[N_STATES], y[N_STATES];
    int j;
    if (!deriv(m, m->x, k1)) {
        return 0;
    }
    for (j = 0; j < N_STATES; j++) {
        y[j] = m->x[j] + 0.5 * dt * k1[j];
    }
    if (!deriv(m, y, k2)) {
        return 0;
    }
    for (j = 0; j < N_STATES; j++) {
        y[j] = m->x[j] + 0.5 * dt * k2[j];
    }
    if (!deriv(m, y, k3)) {
        return 0;
    }
    for (j = 0; j < N_STATES; j++) {
        y[j] = m->x[j] + dt * k3[j];
    }
    if (!deriv(m, y, k4)) {
        return 0;
    }
    for (j = 0; j < N_STATES; j++) {
        m->x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    return 1;
}

smfc_model_status model_do_step(ModelData *m, double t, double h, const char **message)
{
    double nd = ceil(h / m->dt_max - 1e-9), dt;
    unsigned long n, i;
    int j;
    (void)t; /* autonomous apart from V_m */
    if (nd < 1.0) {
        nd = 1.0;
    }
    if (!(nd <= MAX_SUBSTEPS)) {
        *message = "h / dt_max needs more than 1e6 substeps";
        return SMFC_MODEL_ERROR;
    }
    n = (unsigned long)nd;
    dt = h / nd;
    for (i = 0; i < n; i++) {
        if (!rk4_step(m, dt)) {
            *message = "the mass matrix is singular (J_r = J_pc = 0 with the pendulum upright)";
            return SMFC_MODEL_DISCARD;
        }
    }
    for (j = 0; j < N_STATES; j++) {
        if (!isfinite(m->x[j])) {
            *message = "the Furuta pendulum state is no longer finite";
            return SMFC_MODEL_DISCARD;
        }
    }
    return SMFC_MODEL_OK;
}
