/* smfc_plant.h -- what the book's plant models (fmus/<name>/model.c) share: their data as one
 * array of every variable and a fixed-step RK4 integrator with the inputs held.
 *
 * Include it from the model's only .c file: it defines struct ModelData (v[SMFC_IDX_<name>]
 * holds each variable of plant.json, the states being outputs), model_data_size, model_reset,
 * model_set_real, model_get_real and model_evaluate (nothing to do: the outputs are the
 * states). A model that defines, before the include,
 *
 *   SMFC_PLANT_STATE     the SMFC_IDX_ of its first state (the states consecutive outputs)
 *   SMFC_PLANT_INITIAL   the SMFC_IDX_ of the first initial-value parameter (same order)
 *   SMFC_PLANT_N_STATES  how many states
 *
 * and a parameter dt_max gets model_start (the states from their initial values) and
 * model_do_step (RK4 over dt_max substeps of its `static void plant_deriv(const ModelData *m,
 * const double *x, double *dx)`); with SMFC_PLANT_OWN_STEP defined too it writes its own
 * model_do_step around smfc_plant_step().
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

void model_evaluate(ModelData *m, double t)
{
    (void)m; /* the outputs are the states */
    (void)t;
}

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

/* dx = f(m, x): the derivative of the n states x (inputs and parameters read from m). */
typedef void (*smfc_plant_deriv)(const ModelData *m, const double *x, double *dx);

/* Advance the n states x by h with classical RK4 over ceil(h/dt_max - 1e-9) equal substeps
 * (at least one), the inputs held. SMFC_MODEL_ERROR when that needs more than
 * SMFC_PLANT_MAX_SUBSTEPS substeps or n is out of range (x unchanged), SMFC_MODEL_DISCARD
 * when a state is no longer finite. */
static smfc_model_status smfc_plant_rk4(const ModelData *m, smfc_plant_deriv f, double *x,
                                        size_t n, double h, double dt_max, const char **message)
{
    double nd = ceil(h / dt_max - 1e-9), dt;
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
    for (k = 0; k < steps; k++) {
        f(m, x, k1);
        for (i = 0; i < n; i++) {
            y[i] = x[i] + 0.5 * dt * k1[i];
        }
        f(m, y, k2);
        for (i = 0; i < n; i++) {
            y[i] = x[i] + 0.5 * dt * k2[i];
        }
        f(m, y, k3);
        for (i = 0; i < n; i++) {
            y[i] = x[i] + dt * k3[i];
        }
        f(m, y, k4);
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
static void plant_deriv(const ModelData *m, const double *x, double *dx);

void model_start(ModelData *m, double t_start)
{
    (void)t_start; /* the states from their initial values */
    smfc_plant_copy(m, SMFC_PLANT_STATE, SMFC_PLANT_INITIAL, SMFC_PLANT_N_STATES);
}

/* doStep's work: RK4 of plant_deriv over dt_max substeps, the inputs held */
static smfc_model_status smfc_plant_step(ModelData *m, double h, const char **message)
{
    return smfc_plant_rk4(m, plant_deriv, &m->v[SMFC_PLANT_STATE], SMFC_PLANT_N_STATES, h,
                          m->v[SMFC_IDX_dt_max], message);
}

#ifndef SMFC_PLANT_OWN_STEP
smfc_model_status model_do_step(ModelData *m, double t, double h, const char **message)
{
    (void)t; /* autonomous apart from the inputs */
    return smfc_plant_step(m, h, message);
}
#endif
#endif /* SMFC_PLANT_N_STATES */

#endif /* SMFC_PLANT_H */
