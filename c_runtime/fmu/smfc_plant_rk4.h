/* smfc_plant_rk4.h -- classical RK4 in equal substeps for plant models (fmus/NAME/model.c).
 *
 * Shipped with every plant FMU's sources (README "Writing a plant"); a model includes it
 * after smfc_fmu_model.h and calls smfc_rk4_advance from model_do_step:
 *
 *   doStep(t, h): n = max(1, ceil(h / dt_max - 1e-9)) substeps of dt = h / n, each
 *     k1 = f(t_i, x), k2 = f(t_i + dt/2, x + dt/2 k1), k3 = f(t_i + dt/2, x + dt/2 k2),
 *     k4 = f(t_i + dt, x + dt k3), x += dt/6 (k1 + 2 k2 + 2 k3 + k4),  t_i = t + i dt,
 *   with the inputs held (they are fields of the model data that f reads).
 *
 * More than SMFC_RK4_MAX_SUBSTEPS substeps, or more than SMFC_RK4_MAX_STATES states, is
 * SMFC_MODEL_ERROR (the core then changes nothing); a non-finite state is SMFC_MODEL_DISCARD.
 */
#ifndef SMFC_PLANT_RK4_H
#define SMFC_PLANT_RK4_H

#include <math.h>
#include <stddef.h>

#include "smfc_fmu_model.h"

#define SMFC_RK4_MAX_STATES 8
#define SMFC_RK4_MAX_SUBSTEPS 1000000.0

/* dx = f(t, x) of the model m (f reads its parameters and inputs from m, the state from x) */
typedef void (*smfc_rk4_deriv)(const ModelData *m, double t, const double *x, double *dx);

static smfc_model_status smfc_rk4_advance(const ModelData *m, smfc_rk4_deriv f, size_t n,
                                          double *x, double t, double h, double dt_max,
                                          const char **message)
{
    double k1[SMFC_RK4_MAX_STATES], k2[SMFC_RK4_MAX_STATES];
    double k3[SMFC_RK4_MAX_STATES], k4[SMFC_RK4_MAX_STATES], y[SMFC_RK4_MAX_STATES];
    double nd = ceil(h / dt_max - 1e-9);
    double dt, half;
    unsigned long steps, i;
    size_t j;
    if (n > SMFC_RK4_MAX_STATES) {
        *message = "more states than SMFC_RK4_MAX_STATES";
        return SMFC_MODEL_ERROR;
    }
    if (nd < 1.0) {
        nd = 1.0;
    }
    if (!(nd <= SMFC_RK4_MAX_SUBSTEPS)) {
        *message = "h / dt_max needs more than 1e6 substeps";
        return SMFC_MODEL_ERROR;
    }
    steps = (unsigned long)nd;
    dt = h / nd;
    half = 0.5 * dt;
    for (i = 0; i < steps; i++) {
        double ti = t + (double)i * dt;
        f(m, ti, x, k1);
        for (j = 0; j < n; j++) {
            y[j] = x[j] + half * k1[j];
        }
        f(m, ti + half, y, k2);
        for (j = 0; j < n; j++) {
            y[j] = x[j] + half * k2[j];
        }
        f(m, ti + half, y, k3);
        for (j = 0; j < n; j++) {
            y[j] = x[j] + dt * k3[j];
        }
        f(m, ti + dt, y, k4);
        for (j = 0; j < n; j++) {
            x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    for (j = 0; j < n; j++) {
        if (!isfinite(x[j])) {
            *message = "the plant state is no longer finite";
            return SMFC_MODEL_DISCARD;
        }
    }
    return SMFC_MODEL_OK;
}

#endif /* SMFC_PLANT_RK4_H */
