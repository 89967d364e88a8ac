/* smfc_cosim.c -- the compiled co-simulation master (see smfc_cosim.h).
 *
 * Each FMU binary is opened with dlopen and its FMI 2.0 or 3.0 co-simulation functions are
 * looked up by their standard names. The exchange loop calls them through those pointers;
 * signals live in one array of doubles indexed by slot. Memory is allocated once per call of
 * smfc_cm_run (signals and one value buffer), never inside the macro step.
 */
#include "smfc_cosim.h"

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

/* value references are passed as unsigned to both FMI versions */
typedef char smfc_cm_vr2_is_unsigned[sizeof(fmi2ValueReference) == sizeof(unsigned) ? 1 : -1];
typedef char smfc_cm_vr3_is_unsigned[sizeof(fmi3ValueReference) == sizeof(unsigned) ? 1 : -1];

struct smfc_cm_fmu {
    void *lib;
    int version;
    const char *name;
    const char *token;
    const char *resources;
    /* FMI 2.0 */
    fmi2InstantiateTYPE *instantiate2;
    fmi2SetupExperimentTYPE *setup2;
    fmi2EnterInitializationModeTYPE *enter2;
    fmi2ExitInitializationModeTYPE *exit2;
    fmi2TerminateTYPE *terminate2;
    fmi2FreeInstanceTYPE *free2;
    fmi2GetRealTYPE *get2;
    fmi2SetRealTYPE *set2;
    fmi2DoStepTYPE *step2;
    fmi2CallbackFunctions callbacks; /* must live as long as the instance */
    /* FMI 3.0 */
    fmi3InstantiateCoSimulationTYPE *instantiate3;
    fmi3EnterInitializationModeTYPE *enter3;
    fmi3ExitInitializationModeTYPE *exit3;
    fmi3TerminateTYPE *terminate3;
    fmi3FreeInstanceTYPE *free3;
    fmi3GetFloat64TYPE *get3;
    fmi3SetFloat64TYPE *set3;
    fmi3DoStepTYPE *step3;
    /* the instance of the current run and its log */
    void *instance;
    size_t log_len;
    char log[SMFC_CM_MSG];
};

/* the FMI function names of each call, per version */
enum { CALL_INSTANTIATE, CALL_SETUP, CALL_ENTER, CALL_EXIT, CALL_GET, CALL_SET, CALL_STEP };
static const char CALL_NAMES[2][7][SMFC_CM_CALL] = {
    {"fmi2Instantiate", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
     "fmi2ExitInitializationMode", "fmi2GetReal", "fmi2SetReal", "fmi2DoStep"},
    {"fmi3InstantiateCoSimulation", "(none)", "fmi3EnterInitializationMode",
     "fmi3ExitInitializationMode", "fmi3GetFloat64", "fmi3SetFloat64", "fmi3DoStep"},
};

/* ---- logging ------------------------------------------------------------------------------ */
/* Append one message to the component's log, "; "-joined; a message that does not fit
 * replaces the older ones (the newest messages matter most). */
static void log_append(smfc_cm_fmu *f, const char *text)
{
    size_t room = sizeof f->log - 1;
    size_t n = strlen(text);
    if (f->log_len > 0 && f->log_len + 2 + n > room) {
        f->log_len = 0;
    }
    if (f->log_len > 0) {
        memcpy(f->log + f->log_len, "; ", 2);
        f->log_len += 2;
    }
    if (n > room - f->log_len) {
        n = room - f->log_len;
    }
    memcpy(f->log + f->log_len, text, n);
    f->log_len += n;
    f->log[f->log_len] = '\0';
}

static void log_fmi2(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                     fmi2String category, fmi2String message, ...)
{
    char text[SMFC_CM_MSG];
    va_list ap;
    (void)instance;
    (void)status;
    (void)category;
    if (env == NULL || message == NULL) {
        return;
    }
    va_start(ap, message);
    (void)vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    log_append((smfc_cm_fmu *)env, text);
}

static void log_fmi3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                     fmi3String message)
{
    (void)status;
    (void)category;
    if (env != NULL && message != NULL) {
        log_append((smfc_cm_fmu *)env, message);
    }
}

/* ---- loading -------------------------------------------------------------------------------- */
/* Look up `name` into the function pointer at dest (size bytes); 0 with a message if missing. */
static int find(smfc_cm_fmu *f, const char *name, void *dest, size_t size, char *err,
                size_t n_err)
{
    void *sym = dlsym(f->lib, name);
    if (sym == NULL || size != sizeof sym) {
        (void)snprintf(err, n_err, "%s: the FMU binary exports no function %s", f->name, name);
        return 0;
    }
    memcpy(dest, &sym, size); /* POSIX: an object pointer converts to a function pointer */
    return 1;
}

#define FIND(f, field, symbol) find((f), (symbol), &(f)->field, sizeof (f)->field, err, n_err)

static int find2(smfc_cm_fmu *f, char *err, size_t n_err)
{
    return FIND(f, instantiate2, "fmi2Instantiate") && FIND(f, setup2, "fmi2SetupExperiment")
        && FIND(f, enter2, "fmi2EnterInitializationMode")
        && FIND(f, exit2, "fmi2ExitInitializationMode") && FIND(f, terminate2, "fmi2Terminate")
        && FIND(f, free2, "fmi2FreeInstance") && FIND(f, get2, "fmi2GetReal")
        && FIND(f, set2, "fmi2SetReal") && FIND(f, step2, "fmi2DoStep");
}

static int find3(smfc_cm_fmu *f, char *err, size_t n_err)
{
    return FIND(f, instantiate3, "fmi3InstantiateCoSimulation")
        && FIND(f, enter3, "fmi3EnterInitializationMode")
        && FIND(f, exit3, "fmi3ExitInitializationMode") && FIND(f, terminate3, "fmi3Terminate")
        && FIND(f, free3, "fmi3FreeInstance") && FIND(f, get3, "fmi3GetFloat64")
        && FIND(f, set3, "fmi3SetFloat64") && FIND(f, step3, "fmi3DoStep");
}

smfc_cm_fmu *smfc_cm_load(const char *so_path, int fmi_version, const char *name,
                          const char *token, const char *resources, char *err, size_t n_err)
{
    smfc_cm_fmu *f;
    int found;
    if (fmi_version != 2 && fmi_version != 3) {
        (void)snprintf(err, n_err, "%s: FMI version %d is not 2 or 3", name, fmi_version);
        return NULL;
    }
    f = (smfc_cm_fmu *)calloc(1, sizeof *f);
    if (f == NULL) {
        (void)snprintf(err, n_err, "%s: out of memory", name);
        return NULL;
    }
    f->version = fmi_version;
    f->name = name;
    f->token = token;
    f->resources = resources;
    f->lib = dlopen(so_path, RTLD_NOW | RTLD_LOCAL);
    if (f->lib == NULL) {
        const char *why = dlerror();
        (void)snprintf(err, n_err, "%s: cannot load %s: %s", name, so_path,
                       why != NULL ? why : "unknown error");
        free(f);
        return NULL;
    }
    found = fmi_version == 2 ? find2(f, err, n_err) : find3(f, err, n_err);
    if (!found) {
        (void)dlclose(f->lib);
        free(f);
        return NULL;
    }
    f->callbacks.logger = log_fmi2;
    f->callbacks.allocateMemory = calloc;
    f->callbacks.freeMemory = free;
    f->callbacks.stepFinished = NULL;
    f->callbacks.componentEnvironment = f;
    return f;
}

static void free_instance(smfc_cm_fmu *f, int terminate)
{
    if (f->instance == NULL) {
        return;
    }
    if (f->version == 2) {
        if (terminate) {
            (void)f->terminate2(f->instance);
        }
        f->free2(f->instance);
    } else {
        if (terminate) {
            (void)f->terminate3(f->instance);
        }
        f->free3(f->instance);
    }
    f->instance = NULL;
}

void smfc_cm_unload(smfc_cm_fmu *fmu)
{
    if (fmu == NULL) {
        return; /* instances never outlive smfc_cm_run: there is none to free */
    }
    (void)dlclose(fmu->lib);
    free(fmu);
}

/* ---- the FMI calls of a run ------------------------------------------------------------------ */
static int get_values(smfc_cm_fmu *f, const unsigned *vr, size_t n, double *v)
{
    if (f->version == 2) {
        return (int)f->get2(f->instance, vr, n, v);
    }
    return (int)f->get3(f->instance, vr, n, v, n);
}

static int set_values(smfc_cm_fmu *f, const unsigned *vr, size_t n, const double *v)
{
    if (f->version == 2) {
        return (int)f->set2(f->instance, vr, n, v);
    }
    return (int)f->set3(f->instance, vr, n, v, n);
}

static int do_step(smfc_cm_fmu *f, double t, double h)
{
    fmi3Boolean event = fmi3False;
    fmi3Boolean terminate = fmi3False;
    fmi3Boolean early = fmi3False;
    fmi3Float64 last = t;
    if (f->version == 2) {
        return (int)f->step2(f->instance, t, h, fmi2True);
    }
    return (int)f->step3(f->instance, t, h, fmi3True, &event, &terminate, &early, &last);
}

/* The state of one run: where it is and how it ends. */
typedef struct {
    const smfc_cm_system *sys;
    smfc_cm_result *res;
    unsigned long k;
} run_state;

/* Record a failed call of component `comp`; always returns 0. */
static int fail(run_state *rs, unsigned comp, int call, int status)
{
    const smfc_cm_fmu *f = rs->sys->fmus[comp];
    smfc_cm_result *res = rs->res;
    res->status = SMFC_CM_FMI_ERROR;
    res->step = rs->k;
    res->comp = comp;
    res->fmi_status = status;
    (void)snprintf(res->call, sizeof res->call, "%s", CALL_NAMES[f->version - 2][call]);
    (void)snprintf(res->message, sizeof res->message, "%s", f->log);
    return 0;
}

/* A get, set or initialisation status: Warning is counted, anything worse fails the run. */
static int checked(run_state *rs, unsigned comp, int call, int status)
{
    if (status == (int)fmi2Warning) {
        rs->res->warnings += 1;
        return 1;
    }
    return status == (int)fmi2OK ? 1 : fail(rs, comp, call, status);
}

/* Instantiate, set the start values of, and initialise component `comp`. */
static int start_component(run_state *rs, unsigned comp, const smfc_cm_start *start)
{
    smfc_cm_fmu *f = rs->sys->fmus[comp];
    unsigned i;
    f->log_len = 0;
    f->log[0] = '\0';
    if (f->version == 2) {
        f->instance = f->instantiate2(f->name, fmi2CoSimulation, f->token, f->resources,
                                      &f->callbacks, fmi2False, fmi2False);
    } else {
        f->instance = f->instantiate3(f->name, f->token, f->resources, fmi3False, fmi3False,
                                      fmi3False, fmi3False, NULL, 0, f, log_fmi3, NULL);
    }
    if (f->instance == NULL) {
        return fail(rs, comp, CALL_INSTANTIATE, -1);
    }
    if (f->version == 2
        && !checked(rs, comp, CALL_SETUP, (int)f->setup2(f->instance, fmi2False, 0.0, 0.0,
                                                         fmi2False, 0.0))) {
        return 0;
    }
    for (i = 0; i < start->n; ++i) {
        if (start->comp[i] == comp
            && !checked(rs, comp, CALL_SET, set_values(f, &start->vr[i], 1, &start->value[i]))) {
            return 0;
        }
    }
    if (f->version == 2) {
        return checked(rs, comp, CALL_ENTER, (int)f->enter2(f->instance))
            && checked(rs, comp, CALL_EXIT, (int)f->exit2(f->instance));
    }
    return checked(rs, comp, CALL_ENTER,
                   (int)f->enter3(f->instance, fmi3False, 0.0, 0.0, fmi3False, 0.0))
        && checked(rs, comp, CALL_EXIT, (int)f->exit3(f->instance));
}

/* t_k: the given clock, else k h */
static double time_at(const smfc_cm_system *sys, unsigned long k)
{
    return sys->times != NULL ? sys->times[k] : (double)k * sys->h;
}

/* One operation at macro step k; 0 when the run ends here (failure, or the last record). */
static int execute(run_state *rs, const smfc_cm_op *op, double t, double *sig, double *buf,
                   double *rows)
{
    const smfc_cm_system *sys = rs->sys;
    const unsigned *vr = sys->vr + op->first;
    const unsigned *slot = sys->slot + op->first;
    smfc_cm_fmu *f = op->kind <= SMFC_CM_SET || op->kind == SMFC_CM_STEP ? sys->fmus[op->comp]
                                                                         : NULL;
    unsigned i;
    switch (op->kind) {
    case SMFC_CM_GET:
        if (!checked(rs, op->comp, CALL_GET, get_values(f, vr, op->n, buf))) {
            return 0;
        }
        for (i = 0; i < op->n; ++i) {
            sig[slot[i]] = buf[i];
        }
        return 1;
    case SMFC_CM_SET:
        for (i = 0; i < op->n; ++i) {
            buf[i] = sig[slot[i]];
        }
        return checked(rs, op->comp, CALL_SET, set_values(f, vr, op->n, buf));
    case SMFC_CM_SOURCE: {
        const double *src = sys->sources + (size_t)rs->k * sys->n_sources;
        for (i = 0; i < op->n; ++i) {
            sig[slot[i]] = src[vr[i]];
        }
        return 1;
    }
    case SMFC_CM_RECORD: {
        double *row = rows + (size_t)rs->k * sys->n_record;
        for (i = 0; i < sys->n_record; ++i) {
            row[i] = sig[sys->record[i]];
        }
        for (i = 0; i < sys->n_check; ++i) {
            if (!isfinite(sig[sys->check[i]])) {
                rs->res->status = SMFC_CM_NONFINITE;
                rs->res->step = rs->k;
                return 0;
            }
        }
        return rs->k < sys->steps;
    }
    case SMFC_CM_COPY:
        for (i = 0; i < op->n; ++i) {
            sig[slot[i]] = sig[vr[i]];
        }
        return 1;
    case SMFC_CM_CHANNEL: {
        const double *src = sys->sources + (size_t)rs->k * sys->n_sources;
        double mode = src[vr[1]];
        if (mode == 0.0) {
            sig[slot[1]] = 1.0 * sig[slot[0]] + src[vr[0]]; /* out = in + add(t) */
            sig[slot[2]] = sig[slot[1]];
        } else if (mode == 1.0) {
            sig[slot[1]] = src[vr[2]]; /* stuck at the fault's value */
        } else {
            sig[slot[1]] = sig[slot[2]]; /* held at the last output before the fault */
        }
        return 1;
    }
    default: { /* SMFC_CM_STEP: to the next grid point, as fmpy and fmusim send it */
        double h = time_at(sys, rs->k + 1) - t;
        int status;
        if (!(h > 0.0)) {
            h = sys->h;
        }
        status = do_step(f, t, h);
        return status == (int)fmi2OK ? 1 : fail(rs, op->comp, CALL_STEP, status);
    }
    }
}

/* ---- checks and the runs ------------------------------------------------------------------- */
static int entries_ok(const smfc_cm_system *sys, const smfc_cm_op *op)
{
    unsigned i;
    if (op->n > sys->n_entries || op->first > sys->n_entries - op->n) {
        return 0;
    }
    for (i = op->first; i < op->first + op->n; ++i) {
        int column = op->kind == SMFC_CM_SOURCE || op->kind == SMFC_CM_CHANNEL;
        if (sys->slot[i] >= sys->n_slots || (column && sys->vr[i] >= sys->n_sources)
            || (op->kind == SMFC_CM_COPY && sys->vr[i] >= sys->n_slots)) {
            return 0;
        }
    }
    return 1;
}

/* 0 with a message when `sys` is not a well-formed system; *max_n: the longest operation. */
static int system_ok(const smfc_cm_system *sys, unsigned *max_n, char *why, size_t n_why)
{
    unsigned i;
    unsigned records = 0;
    *max_n = 1;
    if (!(sys->h > 0.0) || !isfinite(sys->h) || sys->n_slots == 0 || sys->n_init > sys->n_ops) {
        (void)snprintf(why, n_why, "invalid system: step size or signal count");
        return 0;
    }
    for (i = 0; i < sys->n_ops; ++i) {
        const smfc_cm_op *op = &sys->ops[i];
        int on_comp = op->kind == SMFC_CM_GET || op->kind == SMFC_CM_SET
            || op->kind == SMFC_CM_STEP;
        int in_init = i < sys->n_init;
        if (op->kind < SMFC_CM_GET || op->kind > SMFC_CM_CHANNEL
            || (op->kind == SMFC_CM_CHANNEL && op->n != 3)
            || (in_init && (op->kind == SMFC_CM_RECORD || op->kind == SMFC_CM_STEP))
            || (on_comp && (op->comp >= sys->n_components || sys->fmus[op->comp] == NULL))
            || !entries_ok(sys, op)) {
            (void)snprintf(why, n_why, "invalid system: operation %u", i);
            return 0;
        }
        records += op->kind == SMFC_CM_RECORD ? 1U : 0U;
        *max_n = op->n > *max_n ? op->n : *max_n;
    }
    for (i = 0; i < sys->n_record; ++i) {
        records += sys->record[i] >= sys->n_slots ? 2U : 0U;
    }
    for (i = 0; i < sys->n_check; ++i) {
        records += sys->check[i] >= sys->n_slots ? 2U : 0U;
    }
    if (records != 1) {
        (void)snprintf(why, n_why, "invalid system: one record operation and recorded or "
                                   "checked slots below %u are needed", sys->n_slots);
        return 0;
    }
    return 1;
}

static int starts_ok(const smfc_cm_system *sys, const smfc_cm_start *start)
{
    unsigned i;
    for (i = 0; i < start->n; ++i) {
        if (start->comp[i] >= sys->n_components) {
            return 0;
        }
    }
    return 1;
}

static void run_one(const smfc_cm_system *sys, const smfc_cm_start *start, double *rows,
                    smfc_cm_result *res, double *sig, double *buf)
{
    run_state rs;
    unsigned c;
    unsigned started = 0;
    int going = 1;
    rs.sys = sys;
    rs.res = res;
    rs.k = 0;
    memset(sig, 0, sys->n_slots * sizeof *sig);
    for (c = 0; c < sys->n_components && going; ++c) {
        going = start_component(&rs, c, start);
        started = c + 1;
    }
    for (c = 0; c < sys->n_init && going; ++c) {
        going = execute(&rs, &sys->ops[c], time_at(sys, 0), sig, buf, rows);
    }
    while (going) {
        double t = time_at(sys, rs.k);
        unsigned i;
        for (i = sys->n_init; i < sys->n_ops && going; ++i) {
            going = execute(&rs, &sys->ops[i], t, sig, buf, rows);
        }
        rs.k += 1;
    }
    if (res->status == SMFC_CM_OK) {
        res->step = sys->steps;
    }
    for (c = 0; c < started; ++c) {
        free_instance(sys->fmus[c], res->status == SMFC_CM_OK);
    }
}

unsigned smfc_cm_run(const smfc_cm_system *sys, unsigned n_runs, const smfc_cm_start *starts,
                     double *records, smfc_cm_result *results)
{
    unsigned max_n;
    unsigned r;
    unsigned ok = 0;
    char why[SMFC_CM_MSG];
    double *sig = NULL;
    double *buf = NULL;
    size_t per_run = (size_t)(sys->steps + 1) * sys->n_record;
    int valid = system_ok(sys, &max_n, why, sizeof why);
    if (valid) {
        sig = (double *)calloc(sys->n_slots, sizeof *sig);
        buf = (double *)calloc(max_n, sizeof *buf);
        if (sig == NULL || buf == NULL) {
            (void)snprintf(why, sizeof why, "out of memory");
            valid = 0;
        }
    }
    for (r = 0; r < n_runs; ++r) {
        smfc_cm_result *res = &results[r];
        memset(res, 0, sizeof *res);
        if (!valid || !starts_ok(sys, &starts[r])) {
            res->status = SMFC_CM_INVALID;
            (void)snprintf(res->message, sizeof res->message, "%s",
                           valid ? "invalid start values: unknown component" : why);
            continue;
        }
        run_one(sys, &starts[r], records + r * per_run, res, sig, buf);
        ok += res->status == SMFC_CM_OK ? 1U : 0U;
    }
    free(sig);
    free(buf);
    return ok;
}
