/* 2-DOF helicopter plant (plants.md section 13) for the shared FMU core (smfc_fmu_model.h),
 * FMI 2 and 3.
 *
 * The book's rig (Section 6.6.4: LPC1768 at 15 ms, two 12 V DC motors behind buck converters
 * and H-bridges on a 24 V supply, AS5045 12-bit encoders) comes with no model and no
 * parameters. The stand-in is the Quanser 2-DOF Helicopter nonlinear model, re-derived by
 * Lagrange with the centre of mass at l along the body axis (plants.md section 13):
 *
 *   (J_p + m l^2) theta'' = K_pp V_p + K_py V_y - m g l cos theta - B_p theta'
 *                           - m l^2 sin theta cos theta psi'^2 + tau_d
 *   (J_y + m l^2 cos^2 theta) psi'' = K_yp V_p + K_yy V_y - B_y psi'
 *                                     + 2 m l^2 sin theta cos theta theta' psi'
 *
 * theta = pitch (0 horizontal, nose up positive), psi = yaw. Every number is a parameter
 * (plant.json); the Quanser values are the stand-in's, these parts are assumed (not in the
 * book, not in Quanser's files):
 *   - the drive: V_cmd = clip(V_full clip(pwm, -1, 1), -V_max, V_max), a PWM duty times the
 *     voltage at 100 % duty (V_full = 24 V: the book's supply), then the drive's voltage limit
 *     (V_max: Quanser's 24 V pitch / 15 V yaw);
 *   - the motor lag tau_m V' = V_cmd - V (tau_m = 0: off, V = V_cmd); V(0) = 0 when on;
 *   - the load steps: a mass dm1 added at t_dist1 and dm2 at t_dist2 (book: "about 40 s and
 *     80 s", size not given) on the lever arm r_dist, tau_d = -(dm) g r_dist cos theta
 *     (plants.md: "a pitch torque step dm g r_p cos theta");
 *   - the encoders: q round(angle / q), q = 2 pi / counts (book: 4096 counts, 0.0879 deg), the
 *     yaw unwrapped (firmware counts turns), zero at theta = psi = 0.
 *
 * doStep(t, h) splits [t, t + h] at the load-step times inside it and integrates each piece
 * with classical RK4 over n = ceil(length / dt - 1e-9) equal substeps, the inputs held,
 * dt = dt_max, or min(dt_max, tau_m / 2) with the motor lag on: the lagged voltages follow
 * their exact exponential, sampled at the RK4 stages, so the substeps resolve the transient.
 * More than MAX_SUBSTEPS substeps in one doStep is an error (the call changes nothing).
 */
#include <math.h>

#include "smfc_fmu_model.h"
#include "smfc_fmu_config.h"

/* more substeps than this in one doStep is treated as an error (h/dt_max far too large) */
#define MAX_SUBSTEPS 1000000.0
#define TWO_PI 6.283185307179586
/* the variables before the first output are parameters and inputs, stored by index */
#define N_SETTABLE SMFC_IDX_theta
#define P(m, name) ((m)->val[SMFC_IDX_##name])

struct ModelData {
    double val[N_SETTABLE]; /* parameters and inputs, in plant.json order */
    double x[4];            /* state: theta, psi, theta', psi' */
    double v[2];            /* motor voltages applied: V_p, V_y */
    double tau_d;           /* load-disturbance torque at the last evaluation */
};

const size_t model_data_size = sizeof(struct ModelData);

void model_reset(ModelData *m)
{
    size_t i;
    for (i = 0; i < 4; i++) {
        m->x[i] = 0.0;
    }
    m->v[0] = 0.0;
    m->v[1] = 0.0;
    m->tau_d = 0.0;
}

void model_set_real(ModelData *m, size_t index, double value)
{
    if (index < N_SETTABLE) {
        m->val[index] = value;
    } /* outputs are never set (the core refuses) */
}

/* an angle as its encoder reads it: the nearest of `counts` steps per revolution */
static double encoder(double angle, double counts)
{
    const double q = TWO_PI / counts;
    return q * round(angle / q);
}

double model_get_real(const ModelData *m, size_t index)
{
    if (index < N_SETTABLE) {
        return m->val[index];
    }
    switch (index) {
    case SMFC_IDX_theta: return encoder(m->x[0], P(m, enc_counts_p));
    case SMFC_IDX_psi: return encoder(m->x[1], P(m, enc_counts_y));
    case SMFC_IDX_theta_exact: return m->x[0];
    case SMFC_IDX_psi_exact: return m->x[1];
    case SMFC_IDX_dtheta: return m->x[2];
    case SMFC_IDX_dpsi: return m->x[3];
    case SMFC_IDX_V_p: return m->v[0];
    case SMFC_IDX_V_y: return m->v[1];
    case SMFC_IDX_tau_d: return m->tau_d;
    default: return 0.0;
    }
}

static double clip(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* the drive: PWM duty saturated at 100 %, times the voltage at full duty, then the voltage
 * limit of the drive */
static double drive_voltage(double pwm, double v_full, double v_max)
{
    const double duty = clip(pwm, -1.0, 1.0);
    return clip(v_full * duty, -v_max, v_max);
}

static void commanded(const ModelData *m, double vc[2])
{
    vc[0] = drive_voltage(P(m, pwm_p), P(m, V_full_p), P(m, V_max_p));
    vc[1] = drive_voltage(P(m, pwm_y), P(m, V_full_y), P(m, V_max_y));
}

/* the mass added by the load steps active at time t */
static double load_mass(const ModelData *m, double t)
{
    double dm = 0.0;
    if (t >= P(m, t_dist1)) {
        dm += P(m, dm1);
    }
    if (t >= P(m, t_dist2)) {
        dm += P(m, dm2);
    }
    return dm;
}

/* the load's pitch torque: its weight on the arm r_dist, -dm g r_dist cos theta */
static double load_torque(const ModelData *m, double dm, double theta)
{
    return -dm * P(m, g) * P(m, r_dist) * cos(theta);
}

void model_start(ModelData *m, double t_start)
{
    double vc[2];
    m->x[0] = P(m, theta0);
    m->x[1] = P(m, psi0);
    m->x[2] = P(m, dtheta0);
    m->x[3] = P(m, dpsi0);
    commanded(m, vc);
    m->v[0] = P(m, tau_m) > 0.0 ? 0.0 : vc[0];
    m->v[1] = P(m, tau_m) > 0.0 ? 0.0 : vc[1];
    m->tau_d = load_torque(m, load_mass(m, t_start), m->x[0]);
}

void model_evaluate(ModelData *m, double t)
{
    if (!(P(m, tau_m) > 0.0)) {
        commanded(m, m->v); /* no lag: the voltage follows the inputs at once */
    }
    m->tau_d = load_torque(m, load_mass(m, t), m->x[0]);
}

/* the voltages s seconds into a piece that started at v0, towards vc */
static void voltages(const ModelData *m, const double v0[2], const double vc[2], double s,
                     double v[2])
{
    const double tau = P(m, tau_m);
    if (tau > 0.0) {
        const double decay = exp(-s / tau);
        v[0] = vc[0] + (v0[0] - vc[0]) * decay;
        v[1] = vc[1] + (v0[1] - vc[1]) * decay;
    } else {
        v[0] = vc[0];
        v[1] = vc[1];
    }
}

/* x' for the state x, the motor voltages v and the added mass dm */
static void deriv(const ModelData *m, const double x[4], const double v[2], double dm,
                  double dx[4])
{
    const double ml2 = P(m, m) * P(m, l) * P(m, l);
    const double c = cos(x[0]);
    const double s = sin(x[0]);
    const double gravity = P(m, m) * P(m, g) * P(m, l) * c;
    const double centrifugal = ml2 * s * c * x[3] * x[3];
    const double coriolis = 2.0 * ml2 * s * c * x[2] * x[3];
    const double thrust_p = P(m, K_pp) * v[0] + P(m, K_py) * v[1];
    const double thrust_y = P(m, K_yp) * v[0] + P(m, K_yy) * v[1];
    const double torque_p = thrust_p - gravity - P(m, B_p) * x[2] - centrifugal
                            + load_torque(m, dm, x[0]);
    const double torque_y = thrust_y - P(m, B_y) * x[3] + coriolis;
    dx[0] = x[2];
    dx[1] = x[3];
    dx[2] = torque_p / (P(m, J_p) + ml2);
    dx[3] = torque_y / (P(m, J_y) + ml2 * c * c);
}

/* y = x + a k */
static void axpy(const double x[4], double a, const double k[4], double y[4])
{
    size_t i;
    for (i = 0; i < 4; i++) {
        y[i] = x[i] + a * k[i];
    }
}

/* one piece [t, t + len] with the added mass dm constant: n RK4 substeps */
static void integrate_piece(ModelData *m, double len, double n, double dm, const double vc[2])
{
    const double dt = len / n;
    double v0[2];
    unsigned long i, steps = (unsigned long)n;
    v0[0] = m->v[0];
    v0[1] = m->v[1];
    for (i = 0; i < steps; i++) {
        const double s = (double)i * dt;
        double k1[4], k2[4], k3[4], k4[4], y[4], v[2];
        size_t j;
        voltages(m, v0, vc, s, v);
        deriv(m, m->x, v, dm, k1);
        voltages(m, v0, vc, s + 0.5 * dt, v);
        axpy(m->x, 0.5 * dt, k1, y);
        deriv(m, y, v, dm, k2);
        axpy(m->x, 0.5 * dt, k2, y);
        deriv(m, y, v, dm, k3);
        voltages(m, v0, vc, s + dt, v);
        axpy(m->x, dt, k3, y);
        deriv(m, y, v, dm, k4);
        for (j = 0; j < 4; j++) {
            m->x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    voltages(m, v0, vc, len, m->v);
}

/* the end of the piece that starts at t: the first load-step time in (t, end), else end */
static double piece_end(const ModelData *m, double t, double end)
{
    double e = end;
    if (P(m, t_dist1) > t && P(m, t_dist1) < e) {
        e = P(m, t_dist1);
    }
    if (P(m, t_dist2) > t && P(m, t_dist2) < e) {
        e = P(m, t_dist2);
    }
    return e;
}

/* the number of RK4 substeps of a piece of length len */
static double substeps(const ModelData *m, double len)
{
    const double tau = P(m, tau_m);
    const double dt = tau > 0.0 && 0.5 * tau < P(m, dt_max) ? 0.5 * tau : P(m, dt_max);
    const double n = ceil(len / dt - 1e-9);
    return n < 1.0 ? 1.0 : n;
}

smfc_model_status model_do_step(ModelData *m, double t, double h, const char **message)
{
    const double end = t + h;
    double vc[2], ts = t, total = 0.0;
    size_t i;
    commanded(m, vc);
    while (ts < end) { /* at most three pieces: two load-step times inside */
        const double te = piece_end(m, ts, end);
        const double n = substeps(m, te - ts);
        total += n;
        if (!(total <= MAX_SUBSTEPS)) {
            *message = "h / dt_max needs more than 1e6 substeps";
            return SMFC_MODEL_ERROR;
        }
        integrate_piece(m, te - ts, n, load_mass(m, ts), vc);
        ts = te;
    }
    m->tau_d = load_torque(m, load_mass(m, end), m->x[0]);
    for (i = 0; i < 4; i++) {
        if (!isfinite(m->x[i])) {
            *message = "the helicopter state is no longer finite";
            return SMFC_MODEL_DISCARD;
        }
    }
    return SMFC_MODEL_OK;
}
