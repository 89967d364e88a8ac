/* smfc_plant_values.h -- the storage part of a plant model (fmus/NAME/model.c) whose
 * struct ModelData keeps every variable in one array, `double v[SMFC_FMU_N_VARS]`, indexed by
 * SMFC_IDX_<name> (plant.json order), and its continuous states as a run of consecutive
 * outputs of v, with their initial values as a run of consecutive parameters.
 *
 * Include it once, in model.c, after the definition of struct ModelData: it defines
 * model_data_size, model_set_real and model_get_real of smfc_fmu_model.h (store / read v;
 * the core only sets parameters and inputs, finite and within min/max) and
 * smfc_plant_start(m, first_state, first_initial, n), which copies the n initial values into
 * the n states (what model_start does). model_reset has nothing to clear: the data arrive zeroed.
 */
#ifndef SMFC_PLANT_VALUES_H
#define SMFC_PLANT_VALUES_H

#include <stddef.h>

#include "smfc_fmu_model.h"

const size_t model_data_size = sizeof(struct ModelData);

void model_set_real(ModelData *m, size_t index, double value)
{
    m->v[index] = value;
}

double model_get_real(const ModelData *m, size_t index)
{
    return m->v[index];
}

void model_reset(ModelData *m)
{
    (void)m; /* zeroed by the core; the start values follow */
}

static void smfc_plant_start(ModelData *m, size_t first_state, size_t first_initial, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        m->v[first_state + i] = m->v[first_initial + i];
    }
}

#endif /* SMFC_PLANT_VALUES_H */
