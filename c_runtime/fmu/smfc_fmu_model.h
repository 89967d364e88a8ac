/* smfc_fmu_model.h -- the interface between the shared FMU layers and one model (a plant's
 * model.c or a rendered controller model.c). One interface for FMI 2.0 and FMI 3.0: the
 * version-neutral core (smfc_fmu_core.c) calls these functions, the thin adapters
 * ../fmi2/smfc_fmi2.c and ../fmi3/smfc_fmi3.c map the FMI functions onto the core.
 *
 * An FMU's sources are: one adapter, smfc_fmu_core.c/.h, this header, the fmi2*.h or fmi3*.h
 * headers, a generated smfc_fmu_config.h and the model's own C files.
 *
 * smfc_fmu_config.h (generated from the same variable list as modelDescription.xml) defines
 *   SMFC_FMU_TOKEN        the GUID (FMI 2) or instantiationToken (FMI 3) of modelDescription.xml
 *   SMFC_FMU_FMI_VERSION  2 or 3
 *   SMFC_FMU_TIME_VR      (FMI 3 only) value reference of the independent variable `time`
 *   SMFC_FMU_N_VARS       number of real variables (>= 1), `time` not included
 *   SMFC_FMU_VARS         initializer of smfc_fmu_var[SMFC_FMU_N_VARS], in model order
 *   SMFC_FMU_VR_COUNT     1 + the largest value reference
 *   SMFC_FMU_VR_INDEX     initializer of int[SMFC_FMU_VR_COUNT]: vr -> index or -1
 *   SMFC_IDX_<name>       the index of each variable (what the model functions receive)
 *
 * The model defines `struct ModelData` (plain data, no pointers: the core copies it with
 * memcpy for FMU states, serialisation and the commit-on-success of doStep) and the
 * functions below. The core owns time, the state machine, value-reference lookup, range
 * and NaN checks, start values (it calls model_set_real with each start value after
 * model_reset) and logging; the model only stores values and computes.
 */
#ifndef SMFC_FMU_MODEL_H
#define SMFC_FMU_MODEL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* What the core needs to know about one real variable. */
typedef enum {
    SMFC_FMU_PARAMETER_FIXED,   /* settable before ExitInitializationMode only */
    SMFC_FMU_PARAMETER_TUNABLE, /* settable also between steps */
    SMFC_FMU_INPUT,             /* settable any time; clamped to [min, max] with a warning */
    SMFC_FMU_OUTPUT,            /* calculated: never settable */
    SMFC_FMU_LOCAL              /* initial exact: settable before ExitInitializationMode */
} smfc_fmu_kind;

/* The FMI type of a variable: Real (FMI 2) is SMFC_FMU_FLOAT64. */
typedef enum { SMFC_FMU_FLOAT64 = 0, SMFC_FMU_FLOAT32 = 1 } smfc_fmu_type;

typedef struct {
    unsigned int vr;
    const char *name;
    smfc_fmu_kind kind;
    smfc_fmu_type type;
    int has_start; /* 0 for calculated variables */
    double start;
    double min;    /* -HUGE_VAL when unbounded */
    double max;    /* +HUGE_VAL when unbounded */
} smfc_fmu_var;

/* Values equal to fmi2OK / fmi3OK, ..Warning, ..Discard, ..Error. */
typedef enum {
    SMFC_MODEL_OK = 0,
    SMFC_MODEL_WARNING = 1,
    SMFC_MODEL_DISCARD = 2,
    SMFC_MODEL_ERROR = 3
} smfc_model_status;

typedef struct ModelData ModelData;

/* sizeof(struct ModelData); the core allocates it per instance. */
extern const size_t model_data_size;

/* Clear the model data (it arrives zeroed); the core then applies every start value. */
void model_reset(ModelData *m);

/* Store / read variable `index` (an SMFC_IDX_ value). Values are finite and in range. */
void model_set_real(ModelData *m, size_t index, double value);
double model_get_real(const ModelData *m, size_t index);

/* Derive the internal state from parameters and start values for a run starting at
 * t_start. Idempotent: called before every GetReal in Initialization Mode and once at
 * ExitInitializationMode. */
void model_start(ModelData *m, double t_start);

/* Update the calculated outputs for time t from the inputs and state currently set. Called
 * lazily before a get after anything changed. */
void model_evaluate(ModelData *m, double t);

/* Advance from t to t + h (h > 0, t checked against the core's time). Works on a scratch
 * copy: the core commits it only when the result is OK or WARNING. `*message` may be set
 * to a static string: logged as an event when OK, as the reason otherwise. A model must
 * bound its work per call (return SMFC_MODEL_ERROR when h asks for too much). */
smfc_model_status model_do_step(ModelData *m, double t, double h, const char **message);

#ifdef __cplusplus
}
#endif

#endif /* SMFC_FMU_MODEL_H */
