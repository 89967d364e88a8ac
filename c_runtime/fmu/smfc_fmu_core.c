/* smfc_fmu_core.c -- the version-neutral core of every smfc_fmi FMU (see smfc_fmu_core.h).
 *
 * Model independent: compiled with one model (smfc_fmu_model.h) and a generated
 * smfc_fmu_config.h. No globals except constant tables: instances share nothing.
 */
#include <ctype.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "smfc_fmu_core.h"
#include "smfc_fmu_config.h"

const char *const smfc_fmu_category_names[SMFC_N_CATS] = {
    "logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError", "logAll"
};
#define CAT_MASK_ALL ((1u << SMFC_N_CATS) - 1u)

static const smfc_fmu_var vars[SMFC_FMU_N_VARS] = SMFC_FMU_VARS;
static const int vr_index[SMFC_FMU_VR_COUNT] = SMFC_FMU_VR_INDEX;
#ifdef SMFC_FMU_VR_SIZES
/* FMI 3 arrays: the elements of an array variable are the table's variables at consecutive
 * value references from the array's; size per value reference (1 for a scalar, 0 for an
 * element after the first, which is not an FMI variable) */
static const unsigned short vr_sizes[SMFC_FMU_VR_COUNT] = SMFC_FMU_VR_SIZES;
#define VR_SIZE(vr) ((vr) < SMFC_FMU_VR_COUNT ? (size_t)vr_sizes[vr] : 1u)
#else
#define VR_SIZE(vr) ((void)(vr), (size_t)1u)
#endif

/* index of the independent variable `time` in lookups (FMI 3) */
#define IDX_TIME ((size_t)-1)
/* at most this many live FMU states per instance */
#define MAX_STATES 4096u

struct smfc_fmu_state {
    unsigned long long magic;
    smfc_fmu_state *next;
    unsigned lifecycle; /* the SMFC_ST_* state it was saved in: part of the FMU state */
    smfc_fmu_dynamic d;
    ModelData *model;
};
#define STATE_MAGIC 0x5354415445464d53ull /* "SMFSTATE" */

/* ---- logging ---------------------------------------------------------------------------- */
static void vlog(const smfc_fmu *c, int status, int cat, const char *fmt, va_list ap)
{
    char buf[600];
    int always = status >= SMFC_DISCARD;
    if (c == NULL || c->log == NULL) {
        return;
    }
    if (!always && !(c->log_mask & ((1u << cat) | (1u << SMFC_CAT_ALL)))) {
        return;
    }
    (void)vsnprintf(buf, sizeof buf, fmt, ap);
    c->log(c, status, smfc_fmu_category_names[cat], buf);
}

void smfc_fmu_logf(const smfc_fmu *c, int status, int category, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vlog(c, status, category, fmt, ap);
    va_end(ap);
}

int smfc_fmu_fail(const smfc_fmu *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vlog(c, SMFC_ERROR, SMFC_CAT_ERROR, fmt, ap);
    va_end(ap);
    return SMFC_ERROR;
}

static const char *state_name(unsigned s)
{
    switch (s) {
    case SMFC_ST_INSTANTIATED: return "Instantiated";
    case SMFC_ST_INIT: return "Initialization Mode";
    case SMFC_ST_STEP: return "Step Mode";
    case SMFC_ST_DISCARDED: return "step discarded";
    case SMFC_ST_TERMINATED: return "Terminated";
    default: return "unknown";
    }
}

/* 1 if s is exactly one state of the state machine */
static int known_state(unsigned long long s)
{
    return s != 0 && (s & (s - 1)) == 0 && (s & SMFC_ST_ANY) == s;
}

int smfc_fmu_bad_call(const smfc_fmu *c, const char *fn, unsigned allowed)
{
    if (c == NULL) {
        return 1;
    }
    if (!(c->state & allowed)) {
        (void)smfc_fmu_fail(c, "%s: not allowed in state %s", fn, state_name(c->state));
        return 1;
    }
    return 0;
}

int smfc_fmu_unsupported(const smfc_fmu *c, const char *fn)
{
    if (c == NULL) {
        return SMFC_ERROR;
    }
    return smfc_fmu_fail(c, "%s is not supported by this FMU", fn);
}

void smfc_fmu_printable(const char *text, char *out, size_t n)
{
    size_t i = 0;
    if (n == 0) {
        return;
    }
    if (text == NULL) {
        text = "(null)";
    }
    while (*text != '\0' && i + 4 < n) {
        unsigned char ch = (unsigned char)*text++;
        out[i++] = (ch >= 0x20u && ch < 0x7fu) ? (char)ch : '?';
    }
    if (*text != '\0' && i + 3 < n) {
        out[i++] = '.';
        out[i++] = '.';
        out[i++] = '.';
    }
    out[i] = '\0';
}

/* ---- resource location ------------------------------------------------------------------ */
static int hex_value(int ch)
{
    if (ch >= '0' && ch <= '9') {
        return ch - '0';
    }
    if (ch >= 'a' && ch <= 'f') {
        return ch - 'a' + 10;
    }
    if (ch >= 'A' && ch <= 'F') {
        return ch - 'A' + 10;
    }
    return -1;
}

int smfc_fmu_resource_path(const char *location, char *out, size_t n)
{
    const char *p;
    size_t len = 0;
    int uri = 0;
    if (location == NULL || out == NULL || n < 2 || location[0] == '\0') {
        return 0;
    }
    if (strncmp(location, "file:", 5) == 0 || strncmp(location, "FILE:", 5) == 0) {
        uri = 1;
        p = location + 5;
        if (p[0] == '/' && p[1] == '/') { /* authority: empty or localhost */
            p += 2;
            if (strncmp(p, "localhost/", 10) == 0) {
                p += 9;
            } else if (p[0] != '/') {
                return 0; /* a remote host */
            }
        }
        if (p[0] != '/') {
            return 0; /* file:relative is not a location */
        }
#if defined(_WIN32)
        if (isalpha((unsigned char)p[1]) && p[2] == ':') {
            p++; /* file:///C:/x -> C:/x */
        }
#endif
    } else {
        const char *colon = strchr(location, ':');
        const char *slash = strchr(location, '/');
        /* scheme://... other than file: is not supported; "C:\x" is a native path */
        if (colon != NULL && colon - location > 1 && (slash == NULL || colon < slash)) {
            return 0;
        }
        p = location;
    }
    while (*p != '\0') {
        unsigned char ch = (unsigned char)*p;
        if (uri && ch == '%') {
            int hi = hex_value(p[1]), lo = hi < 0 ? -1 : hex_value(p[2]);
            if (hi < 0 || lo < 0 || (hi == 0 && lo == 0)) {
                return 0; /* malformed escape or an encoded NUL */
            }
            ch = (unsigned char)(hi * 16 + lo);
            p += 3;
        } else if (uri && (ch == '?' || ch == '#')) {
            break; /* query or fragment: not part of the path */
        } else {
            p++;
        }
        if (ch < 0x20u || ch == 0x7fu) {
            return 0; /* control characters: garbage */
        }
        if (len + 2 >= n) {
            return 0; /* too long */
        }
        out[len++] = (char)ch;
    }
    if (len == 0) {
        return 0;
    }
    if (out[len - 1] != '/' && out[len - 1] != '\\') {
        out[len++] = '/';
    }
    out[len] = '\0';
    return 1;
}

void smfc_fmu_log_resources(const smfc_fmu *c, const char *location)
{
    char path[1024], shown[160];
    if (smfc_fmu_resource_path(location, path, sizeof path)) {
        smfc_fmu_logf(c, SMFC_OK, SMFC_CAT_EVENTS, "resources: %s (not used by this FMU)", path);
    } else {
        smfc_fmu_printable(location, shown, sizeof shown);
        smfc_fmu_logf(c, SMFC_WARNING, SMFC_CAT_WARNING,
                      "resource location \"%s\" is not usable; ignored (this FMU needs no "
                      "resources)", shown);
    }
}

/* ---- instance --------------------------------------------------------------------------- */
static double time_tol(double t)
{
    return 1e-9 * (fabs(t) > 1.0 ? fabs(t) : 1.0);
}

static void apply_start_values(smfc_fmu *c)
{
    size_t i;
    memset(c->model, 0, model_data_size);
    model_reset(c->model);
    for (i = 0; i < SMFC_FMU_N_VARS; i++) {
        if (vars[i].has_start) {
            model_set_real(c->model, i, vars[i].start);
        }
    }
    memset(&c->d, 0, sizeof c->d);
    c->d.dirty = 1;
}

int smfc_fmu_init(smfc_fmu *c, const char *instance_name, int logging_on)
{
    size_t n = strlen(instance_name) + 1;
    c->name = (char *)c->alloc(n, 1);
    c->model = (ModelData *)c->alloc(1, model_data_size);
    c->scratch = (ModelData *)c->alloc(1, model_data_size);
    if (c->name == NULL || c->model == NULL || c->scratch == NULL) {
        return 0;
    }
    memcpy(c->name, instance_name, n);
    c->log_mask = logging_on ? CAT_MASK_ALL : 0u;
    c->state = SMFC_ST_INSTANTIATED;
    c->states = NULL;
    c->n_states = 0;
    apply_start_values(c);
    return 1;
}

static void release_state(const smfc_fmu *c, smfc_fmu_state *s)
{
    s->magic = 0;
    c->release(s->model);
    c->release(s);
}

void smfc_fmu_destroy(smfc_fmu *c)
{
    smfc_fmu_state *s = c->states;
    while (s != NULL) {
        smfc_fmu_state *next = s->next;
        release_state(c, s);
        s = next;
    }
    c->states = NULL;
    c->n_states = 0;
    if (c->scratch != NULL) {
        c->release(c->scratch);
    }
    if (c->model != NULL) {
        c->release(c->model);
    }
    if (c->name != NULL) {
        c->release(c->name);
    }
    c->scratch = NULL;
    c->model = NULL;
    c->name = NULL;
}

int smfc_fmu_set_debug_logging(smfc_fmu *c, const char *fn, int on, size_t n,
                               const char *const categories[])
{
    unsigned mask;
    size_t i;
    int k;
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_ANY)) {
        return SMFC_ERROR;
    }
    if (n == 0) {
        c->log_mask = on ? CAT_MASK_ALL : 0u;
        return SMFC_OK;
    }
    if (categories == NULL) {
        return smfc_fmu_fail(c, "%s: categories is NULL", fn);
    }
    mask = c->log_mask;
    for (i = 0; i < n; i++) {
        for (k = 0; k < SMFC_N_CATS; k++) {
            if (categories[i] != NULL && strcmp(categories[i], smfc_fmu_category_names[k]) == 0) {
                break;
            }
        }
        if (k == SMFC_N_CATS) {
            char shown[80];
            smfc_fmu_printable(categories[i], shown, sizeof shown);
            return smfc_fmu_fail(c, "%s: unknown log category \"%s\"", fn, shown);
        }
        if (on) {
            mask |= 1u << k;
        } else {
            mask &= ~(1u << k);
        }
    }
    c->log_mask = mask;
    return SMFC_OK;
}

/* ---- initialisation, termination, reset ------------------------------------------------- */
int smfc_fmu_setup(smfc_fmu *c, const char *fn, double t_start, int stop_defined,
                   double t_stop)
{
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_INSTANTIATED)) {
        return SMFC_ERROR;
    }
    if (!isfinite(t_start)) {
        return smfc_fmu_fail(c, "%s: startTime %g is not finite", fn, t_start);
    }
    if (stop_defined && !(t_stop >= t_start)) {
        return smfc_fmu_fail(c, "%s: stopTime %.17g < startTime %.17g", fn, t_stop, t_start);
    }
    /* FMI 2.0 fmi2SetupExperiment, FMI 3.0 fmi3EnterInitializationMode: computing past a
     * defined stopTime is an error (doStep checks it, with the time tolerance) */
    c->d.t_start = t_start;
    c->d.time = t_start;
    c->d.stop_defined = stop_defined != 0 && isfinite(t_stop); /* +inf: no stop */
    c->d.t_stop = stop_defined ? t_stop : 0.0;
    return SMFC_OK;
}

int smfc_fmu_enter_init(smfc_fmu *c, const char *fn)
{
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_INSTANTIATED)) {
        return SMFC_ERROR;
    }
    c->state = SMFC_ST_INIT;
    c->d.time = c->d.t_start;
    c->d.dirty = 1;
    return SMFC_OK;
}

int smfc_fmu_exit_init(smfc_fmu *c, const char *fn)
{
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_INIT)) {
        return SMFC_ERROR;
    }
    model_start(c->model, c->d.t_start);
    c->d.time = c->d.t_start;
    c->d.last_successful_time = c->d.t_start;
    c->d.dirty = 1;
    c->state = SMFC_ST_STEP;
    smfc_fmu_logf(c, SMFC_OK, SMFC_CAT_EVENTS, "initialized at t = %.17g", c->d.t_start);
    return SMFC_OK;
}

int smfc_fmu_terminate(smfc_fmu *c, const char *fn)
{
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_STEP | SMFC_ST_DISCARDED)) {
        return SMFC_ERROR;
    }
    c->state = SMFC_ST_TERMINATED;
    return SMFC_OK;
}

int smfc_fmu_reset(smfc_fmu *c, const char *fn)
{
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_ANY)) {
        return SMFC_ERROR;
    }
    apply_start_values(c);
    c->state = SMFC_ST_INSTANTIATED;
    smfc_fmu_logf(c, SMFC_OK, SMFC_CAT_EVENTS, "reset: start values restored");
    return SMFC_OK;
}

/* ---- values ----------------------------------------------------------------------------- */
static int lookup(const smfc_fmu *c, const char *fn, unsigned int vr, int want_f32,
                  size_t *index)
{
    const smfc_fmu_var *v;
#ifdef SMFC_FMU_TIME_VR
    if (vr == SMFC_FMU_TIME_VR) {
        if (want_f32) {
            (void)smfc_fmu_fail(c, "%s: time (vr %u) is a Float64", fn, vr);
            return 0;
        }
        *index = IDX_TIME;
        return 1;
    }
#endif
    if (vr >= SMFC_FMU_VR_COUNT || vr_index[vr] < 0) {
        (void)smfc_fmu_fail(c, "%s: unknown value reference %u", fn, vr);
        return 0;
    }
    *index = (size_t)vr_index[vr];
    v = &vars[*index];
    if ((v->type == SMFC_FMU_FLOAT32) != (want_f32 != 0)) {
        (void)smfc_fmu_fail(c, "%s: %s (vr %u) is a %s", fn, v->name, vr,
                            v->type == SMFC_FMU_FLOAT32 ? "Float32" : "Float64");
        return 0;
    }
    return 1;
}

/* vr names an FMI variable (a scalar or an array), not an element after an array's first */
static int array_head(const smfc_fmu *c, const char *fn, unsigned int vr)
{
    if (VR_SIZE(vr) == 0u) {
        (void)smfc_fmu_fail(c, "%s: unknown value reference %u", fn, vr);
        return 0;
    }
    return 1;
}

size_t smfc_fmu_value_count(const unsigned int vr[], size_t n)
{
    size_t i, total = 0;
    if (vr == NULL) {
        return n;
    }
    for (i = 0; i < n; i++) { /* an element that is no variable counts 1: set/get refuse it */
        total += VR_SIZE(vr[i]) > 0u ? VR_SIZE(vr[i]) : 1u;
    }
    return total;
}

int smfc_fmu_no_variables(const smfc_fmu *c, const char *fn, const unsigned int vr[], size_t n)
{
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_ANY)) {
        return SMFC_ERROR;
    }
    if (n == 0) {
        return SMFC_OK;
    }
    if (vr == NULL) {
        return smfc_fmu_fail(c, "%s: valueReferences is NULL", fn);
    }
    return smfc_fmu_fail(c, "%s: unknown value reference %u (this FMU has no variables of "
                            "this type)", fn, vr[0]);
}

/* may x be set into the variable at value reference vr (logged if not) */
static int settable(smfc_fmu *c, const char *fn, unsigned int vr, double x, int want_f32)
{
    const smfc_fmu_var *v;
    size_t idx = 0;
    if (!lookup(c, fn, vr, want_f32, &idx)) {
        return 0;
    }
    if (idx == IDX_TIME) {
        (void)smfc_fmu_fail(c, "%s: time is the independent variable; it cannot be set", fn);
        return 0;
    }
    v = &vars[idx];
    if (!isfinite(x)) {
        (void)smfc_fmu_fail(c, "%s: %s = %g is not finite", fn, v->name, x);
        return 0;
    }
    switch (v->kind) {
    case SMFC_FMU_OUTPUT:
        (void)smfc_fmu_fail(c, "%s: %s is a calculated output", fn, v->name);
        return 0;
    case SMFC_FMU_PARAMETER_FIXED:
    case SMFC_FMU_LOCAL:
        if (c->state == SMFC_ST_STEP) {
            (void)smfc_fmu_fail(c, "%s: %s is not tunable after initialization", fn, v->name);
            return 0;
        }
        break;
    case SMFC_FMU_PARAMETER_TUNABLE:
    case SMFC_FMU_INPUT:
    default:
        break;
    }
    if (v->kind != SMFC_FMU_INPUT && (x < v->min || x > v->max)) {
        (void)smfc_fmu_fail(c, "%s: %s = %.17g is outside [%.17g, %.17g]", fn, v->name, x,
                            v->min, v->max);
        return 0;
    }
    return 1;
}

/* set the checked value x of the variable at value reference vr (an input is clamped) */
static int set_one(smfc_fmu *c, const char *fn, unsigned int vr, double x)
{
    const size_t idx = (size_t)vr_index[vr];
    const smfc_fmu_var *v = &vars[idx];
    int status = SMFC_OK;
    if (x < v->min || x > v->max) { /* only inputs get here */
        double clamped = x < v->min ? v->min : v->max;
        smfc_fmu_logf(c, SMFC_WARNING, SMFC_CAT_WARNING,
                      "%s: input %s = %.17g is outside [%.17g, %.17g]; clamped to %.17g",
                      fn, v->name, x, v->min, v->max, clamped);
        x = clamped;
        status = SMFC_WARNING;
    }
    model_set_real(c->model, idx, x);
    return status;
}

int smfc_fmu_set(smfc_fmu *c, const char *fn, const unsigned int vr[], size_t n,
                 const double *f64, const float *f32)
{
    size_t i, k, j;
    int status = SMFC_OK;
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_INSTANTIATED | SMFC_ST_INIT | SMFC_ST_STEP)) {
        return SMFC_ERROR;
    }
    if (n == 0) {
        return SMFC_OK;
    }
    if (vr == NULL || (f64 == NULL && f32 == NULL)) {
        return smfc_fmu_fail(c, "%s: NULL array", fn);
    }
    /* check everything first so that a rejected call changes nothing; value j is element k
     * of variable i */
    for (i = 0, j = 0; i < n; i++) {
        if (!array_head(c, fn, vr[i])) {
            return SMFC_ERROR;
        }
        for (k = 0; k < VR_SIZE(vr[i]); k++, j++) {
            const double x = f64 != NULL ? f64[j] : (double)f32[j];
            if (!settable(c, fn, vr[i] + (unsigned int)k, x, f32 != NULL)) {
                return SMFC_ERROR;
            }
        }
    }
    for (i = 0, j = 0; i < n; i++) {
        for (k = 0; k < VR_SIZE(vr[i]); k++, j++) {
            const double x = f64 != NULL ? f64[j] : (double)f32[j];
            if (set_one(c, fn, vr[i] + (unsigned int)k, x) != SMFC_OK) {
                status = SMFC_WARNING;
            }
        }
    }
    c->d.dirty = 1;
    return status;
}

/* the value of the variable at value reference vr (checked), into f64[j] or f32[j]; Error
 * if it is not finite (logged when `report`) */
static int get_one(smfc_fmu *c, const char *fn, unsigned int vr, double *f64, float *f32,
                   size_t j, int report)
{
    size_t idx = 0;
    double x;
    (void)lookup(c, fn, vr, f32 != NULL, &idx);
    x = idx == IDX_TIME ? c->d.time : model_get_real(c->model, idx);
    if (f32 != NULL && !(fabs(x) <= (double)FLT_MAX)) {
        x = isnan(x) ? x : (x > 0 ? HUGE_VAL : -HUGE_VAL);
    }
    if (f64 != NULL) {
        f64[j] = x;
    } else {
        f32[j] = (float)x;
    }
    if (isfinite(x)) {
        return SMFC_OK;
    }
    if (report) { /* never report a NaN or an infinity as OK */
        (void)smfc_fmu_fail(c, "%s: %s is not finite (%g)", fn,
                            idx == IDX_TIME ? "time" : vars[idx].name, x);
    }
    return SMFC_ERROR;
}

int smfc_fmu_get(smfc_fmu *c, const char *fn, const unsigned int vr[], size_t n, double *f64,
                 float *f32)
{
    size_t i, k, j, idx = 0;
    int status = SMFC_OK;
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_AFTER_INIT)) {
        return SMFC_ERROR;
    }
    if (n == 0) {
        return SMFC_OK;
    }
    if (vr == NULL || (f64 == NULL && f32 == NULL)) {
        return smfc_fmu_fail(c, "%s: NULL array", fn);
    }
    for (i = 0; i < n; i++) { /* validate all first: no partial results on error */
        if (!array_head(c, fn, vr[i])) {
            return SMFC_ERROR;
        }
        for (k = 0; k < VR_SIZE(vr[i]); k++) {
            if (!lookup(c, fn, vr[i] + (unsigned int)k, f32 != NULL, &idx)) {
                return SMFC_ERROR;
            }
        }
    }
    if (c->state == SMFC_ST_INIT) {
        model_start(c->model, c->d.t_start);
        model_evaluate(c->model, c->d.time);
        c->d.dirty = 1; /* inputs may still change before ExitInitializationMode */
    } else if (c->d.dirty) {
        model_evaluate(c->model, c->d.time);
        c->d.dirty = 0;
    }
    for (i = 0, j = 0; i < n; i++) { /* value j is element k of variable i */
        for (k = 0; k < VR_SIZE(vr[i]); k++, j++) {
            if (get_one(c, fn, vr[i] + (unsigned int)k, f64, f32, j, status == SMFC_OK)
                != SMFC_OK) {
                status = SMFC_ERROR;
            }
        }
    }
    return status;
}

/* ---- stepping --------------------------------------------------------------------------- */
int smfc_fmu_do_step(smfc_fmu *c, const char *fn, double t, double h)
{
    const char *message = NULL;
    smfc_model_status st;
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_STEP)) {
        return SMFC_ERROR;
    }
    if (!(h > 0.0) || !isfinite(h)) {
        return smfc_fmu_fail(c, "%s: communication step size %.17g must be > 0 and finite", fn,
                             h);
    }
    if (!isfinite(t) || !(fabs(t - c->d.time) <= time_tol(c->d.time))) {
        return smfc_fmu_fail(c, "%s: communication point %.17g does not match the FMU time "
                                "%.17g", fn, t, c->d.time);
    }
    if (!isfinite(t + h)) {
        return smfc_fmu_fail(c, "%s: t + h = %g is not finite", fn, t + h);
    }
    if (c->d.stop_defined && t + h > c->d.t_stop + time_tol(c->d.t_stop)) {
        return smfc_fmu_fail(c, "%s: t + h = %.17g is past stopTime %.17g", fn, t + h,
                             c->d.t_stop);
    }
    memcpy(c->scratch, c->model, model_data_size);
    st = model_do_step(c->scratch, t, h, &message);
    if (st == SMFC_MODEL_OK || st == SMFC_MODEL_WARNING) {
        ModelData *tmp = c->model;
        c->model = c->scratch; /* commit */
        c->scratch = tmp;
        c->d.time = t + h;     /* the master's grid, not an accumulated sum */
        c->d.last_successful_time = c->d.time;
        c->d.dirty = 1;
        if (message != NULL) {
            if (st == SMFC_MODEL_OK) {
                smfc_fmu_logf(c, SMFC_OK, SMFC_CAT_EVENTS, "t = %.17g: %s", t, message);
            } else {
                smfc_fmu_logf(c, SMFC_WARNING, SMFC_CAT_WARNING, "t = %.17g: %s", t, message);
            }
        }
        return st == SMFC_MODEL_OK ? SMFC_OK : SMFC_WARNING;
    }
    if (st == SMFC_MODEL_DISCARD) {
        /* nothing is committed: the FMU stays at t */
        c->d.last_successful_time = c->d.time;
        c->d.terminated = 1;
        c->state = SMFC_ST_DISCARDED;
        smfc_fmu_logf(c, SMFC_DISCARD, SMFC_CAT_DISCARD,
                      "%s(%.17g, %.17g) discarded: %s; the FMU stays at t = %.17g", fn, t, h,
                      message != NULL ? message : "model failure", c->d.time);
        return SMFC_DISCARD;
    }
    return smfc_fmu_fail(c, "%s(%.17g, %.17g) failed: %s; the FMU stays at t = %.17g", fn, t,
                         h, message != NULL ? message : "model error", c->d.time);
}

/* ---- FMU states ------------------------------------------------------------------------- */
static smfc_fmu_state *find_state(const smfc_fmu *c, const void *p)
{
    smfc_fmu_state *s;
    for (s = c->states; s != NULL; s = s->next) {
        if ((const void *)s == p) {
            return s;
        }
    }
    return NULL;
}

static smfc_fmu_state *registered(const smfc_fmu *c, const char *fn, const void *p)
{
    smfc_fmu_state *s = p != NULL ? find_state(c, p) : NULL;
    if (s == NULL) {
        (void)smfc_fmu_fail(c, "%s: not an FMU state of this instance (NULL, freed or foreign)",
                            fn);
    }
    return s;
}

static smfc_fmu_state *new_state(smfc_fmu *c, const char *fn)
{
    smfc_fmu_state *s;
    if (c->n_states >= MAX_STATES) {
        (void)smfc_fmu_fail(c, "%s: more than %u FMU states are alive", fn, MAX_STATES);
        return NULL;
    }
    s = (smfc_fmu_state *)c->alloc(1, sizeof(smfc_fmu_state));
    if (s == NULL) {
        (void)smfc_fmu_fail(c, "%s: out of memory", fn);
        return NULL;
    }
    s->model = (ModelData *)c->alloc(1, model_data_size);
    if (s->model == NULL) {
        c->release(s);
        (void)smfc_fmu_fail(c, "%s: out of memory", fn);
        return NULL;
    }
    s->magic = STATE_MAGIC;
    s->next = c->states;
    c->states = s;
    c->n_states++;
    return s;
}

int smfc_fmu_get_state(smfc_fmu *c, const char *fn, void **state)
{
    smfc_fmu_state *s;
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_ANY)) {
        return SMFC_ERROR;
    }
    if (state == NULL) {
        return smfc_fmu_fail(c, "%s: FMUState is NULL", fn);
    }
    if (*state != NULL) { /* re-use a state from an earlier call */
        s = registered(c, fn, *state);
    } else {
        s = new_state(c, fn);
    }
    if (s == NULL) {
        return SMFC_ERROR;
    }
    s->lifecycle = c->state;
    s->d = c->d;
    memcpy(s->model, c->model, model_data_size);
    *state = s;
    return SMFC_OK;
}

int smfc_fmu_set_state(smfc_fmu *c, const char *fn, const void *state)
{
    const smfc_fmu_state *s;
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_ANY)) {
        return SMFC_ERROR;
    }
    s = registered(c, fn, state);
    if (s == NULL) {
        return SMFC_ERROR;
    }
    /* the FMU state includes the state-machine state (FMI 2.0 2.1.8, FMI 3.0 "Get and Set the
     * Complete FMU State"): a state saved in Step Mode and set into a fresh instance steps on */
    c->state = s->lifecycle;
    c->d = s->d;
    memcpy(c->model, s->model, model_data_size);
    c->d.dirty = 1;
    return SMFC_OK;
}

int smfc_fmu_free_state(smfc_fmu *c, const char *fn, void **state)
{
    smfc_fmu_state **pp;
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_ANY)) {
        return SMFC_ERROR;
    }
    if (state == NULL || *state == NULL) {
        return SMFC_OK;
    }
    for (pp = &c->states; *pp != NULL; pp = &(*pp)->next) {
        if ((void *)*pp == *state) {
            smfc_fmu_state *s = *pp;
            *pp = s->next;
            c->n_states--;
            release_state(c, s);
            *state = NULL;
            return SMFC_OK;
        }
    }
    return smfc_fmu_fail(c, "%s: not an FMU state of this instance (freed or foreign)", fn);
}

/* Serialised layout: magic, token hash, payload size, payload checksum (8 bytes each), then
 * the lifecycle state (8 bytes), the dynamic part and the model data. */
#define SER_MAGIC 0x3253464d43464d53ull /* "SMFCFMS2" */
#define SER_HEADER (4 * sizeof(unsigned long long))
#define SER_LIFECYCLE sizeof(unsigned long long)
#define SER_PAYLOAD (SER_LIFECYCLE + sizeof(smfc_fmu_dynamic) + model_data_size)
#define SER_SIZE (SER_HEADER + SER_PAYLOAD)

static unsigned long long fnv1a(const unsigned char *p, size_t n)
{
    unsigned long long h = 1469598103934665603ull;
    size_t i;
    for (i = 0; i < n; i++) {
        h = (h ^ p[i]) * 1099511628211ull;
    }
    return h;
}

static unsigned long long token_hash(void)
{
    const char *t = SMFC_FMU_TOKEN;
    return fnv1a((const unsigned char *)t, strlen(t));
}

int smfc_fmu_serialized_size(smfc_fmu *c, const char *fn, const void *state, size_t *size)
{
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_ANY)) {
        return SMFC_ERROR;
    }
    if (size == NULL) {
        return smfc_fmu_fail(c, "%s: size is NULL", fn);
    }
    if (registered(c, fn, state) == NULL) {
        return SMFC_ERROR;
    }
    *size = SER_SIZE;
    return SMFC_OK;
}

int smfc_fmu_serialize(smfc_fmu *c, const char *fn, const void *state, unsigned char *out,
                       size_t size)
{
    const smfc_fmu_state *s;
    unsigned long long header[4], lifecycle;
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_ANY)) {
        return SMFC_ERROR;
    }
    s = registered(c, fn, state);
    if (s == NULL) {
        return SMFC_ERROR;
    }
    if (out == NULL || size < SER_SIZE) {
        return smfc_fmu_fail(c, "%s: buffer of %lu bytes, %lu needed", fn, (unsigned long)size,
                             (unsigned long)SER_SIZE);
    }
    lifecycle = s->lifecycle;
    memcpy(out + SER_HEADER, &lifecycle, SER_LIFECYCLE);
    memcpy(out + SER_HEADER + SER_LIFECYCLE, &s->d, sizeof(smfc_fmu_dynamic));
    memcpy(out + SER_HEADER + SER_LIFECYCLE + sizeof(smfc_fmu_dynamic), s->model,
           model_data_size);
    header[0] = SER_MAGIC;
    header[1] = token_hash();
    header[2] = (unsigned long long)SER_PAYLOAD;
    header[3] = fnv1a(out + SER_HEADER, SER_PAYLOAD);
    memcpy(out, header, SER_HEADER);
    return SMFC_OK;
}

int smfc_fmu_deserialize(smfc_fmu *c, const char *fn, const unsigned char *in, size_t size,
                         void **state)
{
    unsigned long long header[4], lifecycle;
    smfc_fmu_dynamic d;
    smfc_fmu_state *s;
    size_t i;
    if (smfc_fmu_bad_call(c, fn, SMFC_ST_ANY)) {
        return SMFC_ERROR;
    }
    if (in == NULL || state == NULL || size != SER_SIZE) {
        return smfc_fmu_fail(c, "%s: expected %lu bytes, got %lu%s", fn,
                             (unsigned long)SER_SIZE, (unsigned long)size,
                             in == NULL || state == NULL ? " (NULL argument)" : "");
    }
    memcpy(header, in, SER_HEADER);
    if (header[0] != SER_MAGIC || header[1] != token_hash() ||
        header[2] != (unsigned long long)SER_PAYLOAD) {
        return smfc_fmu_fail(c, "%s: the data is not a state of this FMU", fn);
    }
    if (header[3] != fnv1a(in + SER_HEADER, SER_PAYLOAD)) {
        return smfc_fmu_fail(c, "%s: the state data is corrupted (checksum)", fn);
    }
    memcpy(&lifecycle, in + SER_HEADER, SER_LIFECYCLE);
    memcpy(&d, in + SER_HEADER + SER_LIFECYCLE, sizeof d);
    if (!known_state(lifecycle) || !isfinite(d.time) || !isfinite(d.t_start) ||
        !isfinite(d.last_successful_time) || (d.terminated != 0 && d.terminated != 1) ||
        (d.dirty != 0 && d.dirty != 1) || !isfinite(d.t_stop) ||
        (d.stop_defined != 0 && d.stop_defined != 1)) {
        return smfc_fmu_fail(c, "%s: the state data is inconsistent", fn);
    }
    /* check the model data in the scratch buffer: every settable variable finite and in
     * its range (what Set would have accepted) */
    memcpy(c->scratch, in + SER_HEADER + SER_LIFECYCLE + sizeof d, model_data_size);
    for (i = 0; i < SMFC_FMU_N_VARS; i++) {
        double x = model_get_real(c->scratch, i);
        if (vars[i].kind != SMFC_FMU_OUTPUT && !(isfinite(x) && x >= vars[i].min &&
                                                 x <= vars[i].max)) {
            return smfc_fmu_fail(c, "%s: the state data is inconsistent (%s)", fn,
                                 vars[i].name);
        }
    }
    s = *state != NULL ? find_state(c, *state) : NULL; /* re-use our own state, else new */
    if (s == NULL) {
        s = new_state(c, fn);
        if (s == NULL) {
            return SMFC_ERROR;
        }
    }
    s->lifecycle = (unsigned)lifecycle;
    s->d = d;
    memcpy(s->model, c->scratch, model_data_size);
    *state = s;
    return SMFC_OK;
}
