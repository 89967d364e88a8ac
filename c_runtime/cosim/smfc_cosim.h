/* smfc_cosim.h -- a compiled co-simulation master over FMI 2.0 and FMI 3.0 CS FMUs.
 *
 * A system is a list of components (FMU binaries loaded with smfc_cm_load) and a program:
 * the operations of one macro step, executed in order at t_k = k h for k = 0 .. steps.
 *
 *   SMFC_CM_GET     read n outputs of a component into signal slots
 *   SMFC_CM_SET     write n signal slots to inputs of a component
 *   SMFC_CM_SOURCE  copy n columns of the source row k into signal slots
 *   SMFC_CM_RECORD  copy the recorded slots into row k; the checked slots must be finite;
 *                   at k = steps the run ends here
 *   SMFC_CM_STEP    doStep(t_k, t_(k+1) - t_k) on a component
 *   SMFC_CM_COPY    copy n signal slots (vr[] names the slot read) into signal slots
 *   SMFC_CM_CHANNEL a channel out = 1.0 * in + add(t_k) until its fault (three entries: the
 *                   source columns add, mode, value with the slots in, out, last): mode 0
 *                   computes out and keeps it in last, mode 1 outputs value, mode 2 last
 *
 * The first n_init operations run once before step 0 (at k = 0: a Jacobi master's
 * initial exchange rounds); the others run at every step. t_k = times[k] when times is
 * given (a master's own clock), else k h.
 *
 * The Python master's Gauss-Seidel order (smfc_fmi/sim/loop.py) is the program
 * GET plant, SOURCE, SET controller, GET controller, RECORD, SET plant, STEP controller,
 * STEP plant. Every run instantiates each component, sets its start values, initialises it,
 * runs the program and frees the instance; a failing FMI call ends that run only.
 * No globals: everything lives in the structures below.
 */
#ifndef SMFC_COSIM_H
#define SMFC_COSIM_H

#include <stddef.h>

/* operations */
#define SMFC_CM_GET 0
#define SMFC_CM_SET 1
#define SMFC_CM_SOURCE 2
#define SMFC_CM_RECORD 3
#define SMFC_CM_STEP 4
#define SMFC_CM_COPY 5
#define SMFC_CM_CHANNEL 6

/* run outcomes (smfc_cm_result.status) */
#define SMFC_CM_OK 0
#define SMFC_CM_FMI_ERROR 1
#define SMFC_CM_NONFINITE 2
#define SMFC_CM_INVALID 3

/* length of the log text kept per component and of a call name */
#define SMFC_CM_MSG 480
#define SMFC_CM_CALL 40

/* one loaded FMU binary (opaque) */
typedef struct smfc_cm_fmu smfc_cm_fmu;

typedef struct {
    int kind;       /* SMFC_CM_* operation */
    unsigned comp;  /* component (GET, SET, STEP) */
    unsigned first; /* first entry of vr[] and slot[] */
    unsigned n;     /* number of entries */
} smfc_cm_op;

typedef struct {
    unsigned n_components;
    smfc_cm_fmu *const *fmus;
    unsigned n_ops;
    const smfc_cm_op *ops;
    unsigned n_entries;         /* length of vr[] and slot[] */
    const unsigned *vr;         /* value references (GET, SET) or source columns (SOURCE) */
    const unsigned *slot;       /* signal slots */
    unsigned n_slots;
    unsigned n_record;
    const unsigned *record;     /* slots recorded per step, in column order */
    unsigned n_check;
    const unsigned *check;      /* slots that must be finite when recorded */
    unsigned n_sources;
    const double *sources;      /* (steps + 1) x n_sources, row k at t_k */
    unsigned long steps;        /* macro steps; rows recorded = steps + 1 */
    double h;                   /* macro step size */
    unsigned n_init;            /* ops[0 .. n_init) run once before step 0 */
    const double *times;        /* steps + 1 times t_k, or NULL for t_k = k h */
} smfc_cm_system;

typedef struct {
    unsigned n;                 /* start values of one run, set before initialisation */
    const unsigned *comp;
    const unsigned *vr;
    const double *value;
} smfc_cm_start;

typedef struct {
    int status;                 /* SMFC_CM_OK, _FMI_ERROR, _NONFINITE or _INVALID */
    unsigned long step;         /* the macro step k where the run ended */
    unsigned comp;              /* the component of a failed call */
    int fmi_status;             /* what the call returned (or -1: instantiation gave NULL) */
    unsigned long warnings;     /* get/set/initialisation calls that returned Warning */
    char call[SMFC_CM_CALL];    /* the failed FMI function */
    char message[SMFC_CM_MSG];  /* the component's log messages of the run, "; "-joined */
} smfc_cm_result;

/* Load the FMI `fmi_version` (2 or 3) binary `so_path` for an instance called `name`
 * (`token`: GUID / instantiationToken; `resources`: the resource URI (FMI 2) or path
 * (FMI 3)). NULL with a message in err[0 .. n_err) when the library or a function is
 * missing. The strings must outlive the returned object. */
smfc_cm_fmu *smfc_cm_load(const char *so_path, int fmi_version, const char *name,
                          const char *token, const char *resources, char *err, size_t n_err);

/* Unload the library (NULL is ignored). Instances live only inside smfc_cm_run. */
void smfc_cm_unload(smfc_cm_fmu *fmu);

/* Run `n_runs` runs of `sys`, run r with the start values starts[r]. records holds
 * n_runs x (steps + 1) x n_record doubles (row k of run r at (r (steps + 1) + k) n_record);
 * results[r] tells how run r ended. Returns the number of runs that ended OK. */
unsigned smfc_cm_run(const smfc_cm_system *sys, unsigned n_runs, const smfc_cm_start *starts,
                     double *records, smfc_cm_result *results);

#endif /* SMFC_COSIM_H */
