/* Forced Duffing oscillator (book Example 2.4, eq. 2.74; plants.md section 7) for the shared
 * FMU core (smfc_fmu_model.h), FMI 2 and 3.
 *
 *   x'' + a0 x + a1 x^3 + a2 x' + f0 cos(omega t) = u                                  (2.74)
 *
 * The book gives none of a0, a1, a2, f0, omega nor the initial state: the defaults are the
 * classic double-well values a0 = -1, a1 = 1, a2 = 0.25, f0 = 0.3, omega = 1 (assumed).
 * With u = 0, a2 = 0, f0 = 0, E = 1/2 x'^2 + 1/2 a0 x^2 + 1/4 a1 x^4 is conserved; with
 * a2 > 0, E' = -a2 x'^2.
 * doStep(t, h): classical RK4 in equal substeps <= dt_max, u held (smfc_plant.h).
 */
#include <math.h>

#define SMFC_PLANT_STATE SMFC_IDX_x
#define SMFC_PLANT_INITIAL SMFC_IDX_x0
#define SMFC_PLANT_N_STATES 2
#include "smfc_plant.h"

/* the states, and their initial values, are consecutive in plant.json (else this fails) */
typedef char duffing_layout_check[SMFC_IDX_dx == SMFC_IDX_x + 1 &&
                                  SMFC_IDX_dx0 == SMFC_IDX_x0 + 1 ? 1 : -1];

/* (2.74) solved for x'' */
static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    double spring = m->v[SMFC_IDX_a0] * x[0] + m->v[SMFC_IDX_a1] * x[0] * x[0] * x[0];
    double forcing = m->v[SMFC_IDX_f0] * cos(m->v[SMFC_IDX_omega] * t);
    dx[0] = x[1];
    dx[1] = m->v[SMFC_IDX_u] - spring - m->v[SMFC_IDX_a2] * x[1] - forcing;
}
