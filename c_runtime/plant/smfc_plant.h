/* smfc_plant.h -- what the plant models (fmus/<name>/model.c) share: their data as one array
 * of every variable and a fixed-step RK4 integrator with the inputs held (README "Writing a
 * plant"). The build ships it with the FMU sources of any model that includes it.
 *
 * Include it from the model's only .c file: it defines struct ModelData (v[SMFC_IDX_<name>]
 * holds each variable of plant.json, the states being outputs), model_data_size, model_reset,
 * model_set_real, model_get_real and model_evaluate (nothing to do: the outputs are the
 * states; with SMFC_PLANT_OWN_EVALUATE defined the model writes its own). A model that
 * defines, before the include,
 *
 *   SMFC_PLANT_STATE     the SMFC_IDX_ of its first state (the states consecutive outputs)
 *   SMFC_PLANT_INITIAL   the SMFC_IDX_ of the first initial-value parameter (same order)
 *   SMFC_PLANT_N_STATES  how many states
 *
 * and a parameter dt_max gets model_start (the states from their initial values) and
 * model_do_step (smfc_plant_rk4 of its `static void plant_deriv(const ModelData *m, double t,
 * const double *x, double *dx)` over dt_max substeps); with SMFC_PLANT_OWN_STEP defined too
 * it writes its own model_do_step around smfc_plant_step().
 */
#ifndef SMFC_PLANT_H
#define SMFC_PLANT_H

#include <math.h>
#include <stddef.h>

#include "smfc_fmu_model.h"
#include "smfc_fmu_config.h"

/* more RK4 substeps than this in one doStep is an error (h / dt_max far too large) */
#define SMFC_PLANT_MAX_SUBSTEPS 1000000.0
/* the largest state vector smfc_plant_rk4 integrates */
#define SMFC_PLANT_MAX_STATES 8

struct ModelData {
    double v[SMFC_FMU_N_VARS]; /* every variable of plant.json, by SMFC_IDX_<name> */
};

const size_t model_data_size = sizeof(struct ModelData);

void model_reset(ModelData *m)
{
    size_t i;
    for (i = 0; i < SMFC_FMU_N_VARS; i++) {
        m->v[i] = 0.0;
    }
}

void model_set_real(ModelData *m, size_t index, double value)
{
    m->v[index] = value;
}

double model_get_real(const ModelData *m, size_t index)
{
    return m->v[index];
}

#ifndef SMFC_PLANT_OWN_EVALUATE
void model_evaluate(ModelData *m, double t)
{
    (void)m; /* the outputs are the states */
    (void)t;
}
#endif

/* v[to + i] = v[from + i] for i < n: model_start's copy of the initial-value parameters into
 * the states (both consecutive and in the same order in plant.json, as smfc_plant_rk4 needs
 * the states to be). */
static void smfc_plant_copy(ModelData *m, size_t to, size_t from, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        m->v[to + i] = m->v[from + i];
    }
}

/* dx = f(m, t, x): the derivative of the n states x at time t (inputs and parameters read
 * from m; a time-invariant model ignores t). */
typedef void (*smfc_plant_deriv)(const ModelData *m, double t, const double *x, double *dx);

/* Advance the n states x from t by h with classical RK4 over n_s = ceil(h/dt_max - 1e-9)
 * equal substeps dt = h / n_s (at least one), the inputs held; substep i starts at
 * t_i = t + i dt:
 *   k1 = f(t_i, x), k2 = f(t_i + dt/2, x + dt/2 k1), k3 = f(t_i + dt/2, x + dt/2 k2),
 *   k4 = f(t_i + dt, x + dt k3), x += dt/6 (k1 + 2 k2 + 2 k3 + k4).
 * SMFC_MODEL_ERROR when that needs more than SMFC_PLANT_MAX_SUBSTEPS substeps or n is out of
 * range (x unchanged), SMFC_MODEL_DISCARD when a state is no longer finite. */
static smfc_model_status smfc_plant_rk4(const ModelData *m, smfc_plant_deriv f, double *x,
                                        size_t n, double t, double h, double dt_max,
                                        const char **message)
{
    double nd = ceil(h / dt_max - 1e-9), dt, half;
    double k1[SMFC_PLANT_MAX_STATES], k2[SMFC_PLANT_MAX_STATES];
    double k3[SMFC_PLANT_MAX_STATES], k4[SMFC_PLANT_MAX_STATES], y[SMFC_PLANT_MAX_STATES];
    unsigned long steps, k;
    size_t i;
    if (n == 0 || n > SMFC_PLANT_MAX_STATES) {
        *message = "the plant declares more states than smfc_plant_rk4 integrates";
        return SMFC_MODEL_ERROR;
    }
    if (nd < 1.0) {
        nd = 1.0;
    }
    if (!(nd <= SMFC_PLANT_MAX_SUBSTEPS)) {
        *message = "h / dt_max needs more than 1e6 substeps";
        return SMFC_MODEL_ERROR;
    }
    steps = (unsigned long)nd;
    dt = h / nd;
    half = 0.5 * dt;
    for (k = 0; k < steps; k++) {
        double tk = t + (double)k * dt;
        f(m, tk, x, k1);
        for (i = 0; i < n; i++) {
            y[i] = x[i] + half * k1[i];
        }
        f(m, tk + half, y, k2);
        for (i = 0; i < n; i++) {
            y[i] = x[i] + half * k2[i];
        }
        f(m, tk + half, y, k3);
        for (i = 0; i < n; i++) {
            y[i] = x[i] + dt * k3[i];
        }
        f(m, tk + dt, y, k4);
        for (i = 0; i < n; i++) {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    for (i = 0; i < n; i++) {
        if (!isfinite(x[i])) {
            *message = "the plant state is no longer finite";
            return SMFC_MODEL_DISCARD;
        }
    }
    return SMFC_MODEL_OK;
}

#ifdef SMFC_PLANT_N_STATES
/* the model's derivative of its SMFC_PLANT_N_STATES states (defined by the model) */
static void plant_deriv(const ModelData *m, double t, const double *x, double *dx);

void model_start(ModelData *m, double t_start)
{
    (void)t_start; /* the states from their initial values */
    smfc_plant_copy(m, SMFC_PLANT_STATE, SMFC_PLANT_INITIAL, SMFC_PLANT_N_STATES);
}

/* doStep's work: RK4 of plant_deriv from t over h in dt_max substeps, the inputs held */
static smfc_model_status smfc_plant_step(ModelData *m, double t, double h,
                                         const char **message)
{
    return smfc_plant_rk4(m, plant_deriv, &m->v[SMFC_PLANT_STATE], SMFC_PLANT_N_STATES, t, h,
                          m->v[SMFC_IDX_dt_max], message);
}

#ifndef SMFC_PLANT_OWN_STEP
smfc_model_status model_do_step(ModelData *m, double t, double h, const char **message)
{
    return smfc_plant_step(m, t, h, message);
}
#endif
#endif /* SMFC_PLANT_N_STATES */

#endif /* SMFC_PLANT_H */
