/* smfc_fmu_core.h -- the version-neutral core of every smfc_fmi FMU (FMI 2.0 and 3.0 CS).
 *
 * The core owns one instance's data: time, the state machine, the variable table of
 * smfc_fmu_config.h with value-reference lookup, range / NaN checks and start values, the
 * model data with commit-on-success of doStep, FMU states (a registry per instance, so
 * that a stale, foreign or garbage state handle is refused without being dereferenced; a
 * state holds the state-machine state it was saved in, so setting it into a fresh instance
 * restores that too), their serialisation (checksummed) and logging by category. The FMI adapters
 * (smfc_fmi2.c, smfc_fmi3.c) embed `smfc_fmu` as the first member of their instance,
 * check NULL pointers and argument shapes that are version specific, and translate.
 *
 * Every core function that returns a status returns SMFC_OK .. SMFC_FATAL, numerically
 * equal to fmi2Status / fmi3Status. A call that fails because of a bad argument or a call
 * in the wrong state returns SMFC_ERROR, logs the reason and leaves the instance unchanged.
 */
#ifndef SMFC_FMU_CORE_H
#define SMFC_FMU_CORE_H

#include <stddef.h>

#include "smfc_fmu_model.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { SMFC_OK = 0, SMFC_WARNING = 1, SMFC_DISCARD = 2, SMFC_ERROR = 3, SMFC_FATAL = 4 };

/* ---- state machine (bit masks) ---------------------------------------------------------- */
enum {
    SMFC_ST_INSTANTIATED = 1u << 0,
    SMFC_ST_INIT = 1u << 1,       /* Initialization Mode */
    SMFC_ST_STEP = 1u << 2,       /* stepComplete (FMI 2) / Step Mode (FMI 3) */
    SMFC_ST_DISCARDED = 1u << 3,  /* stepFailed: a doStep returned Discard */
    SMFC_ST_TERMINATED = 1u << 4
};
#define SMFC_ST_ANY                                                                           \
    (SMFC_ST_INSTANTIATED | SMFC_ST_INIT | SMFC_ST_STEP | SMFC_ST_DISCARDED | SMFC_ST_TERMINATED)
#define SMFC_ST_AFTER_INIT (SMFC_ST_INIT | SMFC_ST_STEP | SMFC_ST_DISCARDED | SMFC_ST_TERMINATED)

/* ---- log categories (the order of <LogCategories> in modelDescription.xml) --------------- */
enum { SMFC_CAT_EVENTS, SMFC_CAT_WARNING, SMFC_CAT_DISCARD, SMFC_CAT_ERROR, SMFC_CAT_ALL,
       SMFC_N_CATS };
extern const char *const smfc_fmu_category_names[SMFC_N_CATS];

/* The part of an instance that makes up its FMU state (plain data). */
typedef struct {
    double time;                 /* current communication point */
    double t_start;
    double last_successful_time;
    int terminated;              /* the last doStep was discarded */
    int dirty;                   /* outputs must be re-evaluated before a get */
    double t_stop;               /* the stopTime of the experiment, when stop_defined */
    int stop_defined;
} smfc_fmu_dynamic;

typedef struct smfc_fmu_state smfc_fmu_state;
typedef struct smfc_fmu smfc_fmu;

/* The adapter's logger: `message` is plain text (never a format). */
typedef void (*smfc_fmu_log_fn)(const smfc_fmu *c, int status, const char *category,
                                const char *message);

struct smfc_fmu {
    smfc_fmu_log_fn log;
    void *(*alloc)(size_t n, size_t size); /* zeroed memory, like calloc */
    void (*release)(void *p);
    char *name;
    unsigned log_mask;
    unsigned state;
    smfc_fmu_dynamic d;
    ModelData *model;
    ModelData *scratch;       /* doStep works here and commits on success */
    smfc_fmu_state *states;   /* registry of the FMU states this instance handed out */
    size_t n_states;
};

/* Allocate the name and the model data and apply the start values (state Instantiated).
 * Returns 0 when out of memory (then call smfc_fmu_destroy). */
int smfc_fmu_init(smfc_fmu *c, const char *instance_name, int logging_on);
/* Free everything the core allocated (model data, name, FMU states); not `c` itself. */
void smfc_fmu_destroy(smfc_fmu *c);

void smfc_fmu_logf(const smfc_fmu *c, int status, int category, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
/* Log an error (always logged) and return SMFC_ERROR. */
int smfc_fmu_fail(const smfc_fmu *c, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* 1 (after logging) if c is NULL or the call is not allowed in the current state. */
int smfc_fmu_bad_call(const smfc_fmu *c, const char *fn, unsigned allowed);
int smfc_fmu_unsupported(const smfc_fmu *c, const char *fn);

/* A printable, truncated copy of untrusted text (for log messages). */
void smfc_fmu_printable(const char *text, char *out, size_t n);

/* Parse an FMI resource location: file: URIs (file:///p, file://localhost/p, file:/p, with
 * percent-encoding, with or without trailing slash) and, for FMI 3, native paths. Writes a
 * native directory path with a trailing '/' and returns 1, or returns 0 (unusable). */
int smfc_fmu_resource_path(const char *location, char *out, size_t n);
/* Parse and log the location (logEvents when usable, logStatusWarning otherwise). */
void smfc_fmu_log_resources(const smfc_fmu *c, const char *location);

int smfc_fmu_set_debug_logging(smfc_fmu *c, const char *fn, int on, size_t n,
                               const char *const categories[]);

int smfc_fmu_setup(smfc_fmu *c, const char *fn, double t_start, int stop_defined,
                   double t_stop);
int smfc_fmu_enter_init(smfc_fmu *c, const char *fn);
int smfc_fmu_exit_init(smfc_fmu *c, const char *fn);
int smfc_fmu_terminate(smfc_fmu *c, const char *fn);
int smfc_fmu_reset(smfc_fmu *c, const char *fn);

/* Set / get real variables. Exactly one of f64, f32 is non-NULL and selects the FMI type
 * (FMI 2 Real is float64). Set checks everything before it changes anything. An FMI 3 array
 * variable (SMFC_FMU_VR_SIZES) takes its elements' values in order: the arrays f64/f32 hold
 * smfc_fmu_value_count(vr, n) values. */
int smfc_fmu_set(smfc_fmu *c, const char *fn, const unsigned int vr[], size_t n,
                 const double *f64, const float *f32);
int smfc_fmu_get(smfc_fmu *c, const char *fn, const unsigned int vr[], size_t n, double *f64,
                 float *f32);
/* The number of values of n value references: one per scalar, the size of each array. */
size_t smfc_fmu_value_count(const unsigned int vr[], size_t n);
/* A get/set of a type this FMU has no variables of. */
int smfc_fmu_no_variables(const smfc_fmu *c, const char *fn, const unsigned int vr[], size_t n);

int smfc_fmu_do_step(smfc_fmu *c, const char *fn, double t, double h);

int smfc_fmu_get_state(smfc_fmu *c, const char *fn, void **state);
int smfc_fmu_set_state(smfc_fmu *c, const char *fn, const void *state);
int smfc_fmu_free_state(smfc_fmu *c, const char *fn, void **state);
int smfc_fmu_serialized_size(smfc_fmu *c, const char *fn, const void *state, size_t *size);
int smfc_fmu_serialize(smfc_fmu *c, const char *fn, const void *state, unsigned char *out,
                       size_t size);
int smfc_fmu_deserialize(smfc_fmu *c, const char *fn, const unsigned char *in, size_t size,
                         void **state);

#ifdef __cplusplus
}
#endif

#endif /* SMFC_FMU_CORE_H */
