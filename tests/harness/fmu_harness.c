/* fmu_harness.c -- drives one FMU's C sources (linked statically) through a call script read
 * on stdin; built with -fsanitize=address,undefined by tests/test_fmu_fuzz.py. Compile with
 * -DHARNESS_FMI=2 or 3 and the FMU's sources/ on the include path.
 *
 * One command per line (tokens separated by blanks), S = instance slot 0..3, K = FMU-state
 * slot 0..7, B = blob slot 0..3:
 *   inst S MODE LOG RES   instantiate; MODE 0 right token, 1 wrong token, 2 NULL token,
 *                         3 wrong FMU type / Model Exchange, 4 no logger (FMI 2) / NULL name;
 *                         RES "-" = NULL, else the resource location hex-encoded
 *   free S | enter S | exit S | term S | reset S | status S | unsup S | other S
 *   setup S T0 STOPDEF STOP
 *   log S ON N CAT...     (CAT "NULL" passes a NULL entry)
 *   set S TYPE N VR VAL...  / get S TYPE N VR...   (TYPE f64 | f32)
 *   setnull S N / getnull S N / shape S N M  (NULL arrays; FMI 3: nValues M != N)
 *   step S T H
 *   gst S K | gstnew S K | sst S K | fst S K | ser S K B | des S B K | flip B POS BYTE | trunc B N
 *   nullinst              (every function with a NULL instance)
 * Output: one line per command, "<cmd> <status>", and "LOG ..." lines from the logger. The
 * harness exits non-zero when an invariant breaks: a Get or doStep reported OK/Warning with
 * a non-finite value (exit 2), a log message in an undeclared category (3), the logger called
 * for a freed instance (4), a malformed script (5).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if HARNESS_FMI == 2
#include "fmi2Functions.h"
#include "smfc_fmu_config.h"
typedef fmi2Component Inst;
typedef fmi2FMUstate State;
#define FMI_(f) fmi2##f /* an FMI function of the same name and arguments in both versions */
#elif HARNESS_FMI == 3
#include "fmi3Functions.h"
#include "smfc_fmu_config.h"
typedef fmi3Instance Inst;
typedef fmi3FMUState State;
#define FMI_(f) fmi3##f
#else
#error "define HARNESS_FMI as 2 or 3"
#endif

#define N_SLOTS 4
#define N_STATES 8
#define N_BLOBS 4
#define MAX_N 64

typedef struct {
    int alive;
    int slot;
} Env;

static Env envs[N_SLOTS];
static Inst insts[N_SLOTS];
static State states[N_STATES];
static unsigned char *blobs[N_BLOBS];
static size_t blob_size[N_BLOBS];
static int line_no;
static double now[N_SLOTS]; /* the harness's idea of each instance's time */
static const char *const declared[] = {"logEvents", "logStatusWarning", "logStatusDiscard",
                                       "logStatusError", "logAll"};

static void die(int code, const char *why)
{
    printf("FAIL %d line %d: %s\n", code, line_no, why);
    fflush(stdout);
    exit(code);
}

static void check_log(const Env *env, const char *category, const char *message)
{
    size_t i;
    int ok = 0;
    if (env == NULL || !env->alive) {
        die(4, "logger called for a freed or unknown instance");
    }
    if (category == NULL || message == NULL) {
        die(3, "NULL category or message");
    }
    for (i = 0; i < sizeof declared / sizeof declared[0]; i++) {
        ok |= strcmp(category, declared[i]) == 0;
    }
    if (!ok) {
        die(3, "undeclared log category");
    }
}

#if HARNESS_FMI == 2
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    check_log((const Env *)env, category, buf);
    printf("LOG %d %s %s: %s\n", (int)status, category, name ? name : "?", buf);
}
#else
static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message)
{
    check_log((const Env *)env, category, message);
    printf("LOG %d %s: %s\n", (int)status, category, message);
}
#endif

static char *tok(void)
{
    char *t = strtok(NULL, " \t\r\n");
    if (t == NULL) {
        die(5, "missing argument");
    }
    return t;
}

static int slot_arg(int n)
{
    int s = atoi(tok());
    if (s < 0 || s >= n) {
        die(5, "slot out of range");
    }
    return s;
}

static double num(void)
{
    return strtod(tok(), NULL);
}

/* a time argument: a number, or "now" (+ offset) = the slot's tracked time */
static double time_arg(int s)
{
    char *t = tok();
    if (strncmp(t, "now", 3) == 0) {
        return now[s] + (t[3] != '\0' ? strtod(t + 3, NULL) : 0.0);
    }
    return strtod(t, NULL);
}

static char *hex_decode(const char *hex)
{
    size_t n = strlen(hex) / 2, i;
    char *out = (char *)malloc(n + 1);
    for (i = 0; i < n; i++) {
        unsigned v;
        sscanf(hex + 2 * i, "%2x", &v);
        out[i] = (char)v;
    }
    out[n] = '\0';
    return out;
}

static void release(int s)
{
    if (insts[s] != NULL) {
#if HARNESS_FMI == 2
        fmi2FreeInstance(insts[s]);
#else
        fmi3FreeInstance(insts[s]);
#endif
        insts[s] = NULL;
    }
    envs[s].alive = 0;
}

#if HARNESS_FMI == 2
static const fmi2CallbackFunctions callbacks_template = {logger, calloc, free, NULL, NULL};
static fmi2CallbackFunctions callbacks[N_SLOTS];
#endif

static void instantiate(int s, int mode, int log_on, const char *res)
{
    const char *token = mode == 0 ? SMFC_FMU_TOKEN : mode == 1 ? "{not-the-token}" : NULL;
    release(s);
    now[s] = 0.0;
    envs[s].alive = 1;
    envs[s].slot = s;
#if HARNESS_FMI == 2
    callbacks[s] = callbacks_template;
    callbacks[s].componentEnvironment = &envs[s];
    if (mode == 4) {
        callbacks[s].logger = NULL;
    }
    insts[s] = fmi2Instantiate("inst", mode == 3 ? fmi2ModelExchange : fmi2CoSimulation,
                               mode >= 3 ? SMFC_FMU_TOKEN : token, res, &callbacks[s], fmi2False,
                               log_on ? fmi2True : fmi2False);
#else
    if (mode == 3) {
        insts[s] = fmi3InstantiateModelExchange("inst", SMFC_FMU_TOKEN, res, fmi3False,
                                                log_on ? fmi3True : fmi3False, &envs[s], logger);
    } else {
        insts[s] = fmi3InstantiateCoSimulation(mode == 4 ? NULL : "inst",
                                               mode == 4 ? SMFC_FMU_TOKEN : token, res,
                                               fmi3False, log_on ? fmi3True : fmi3False,
                                               fmi3False, fmi3False, NULL, 0, &envs[s], logger,
                                               NULL);
    }
#endif
    if ((mode == 0) != (insts[s] != NULL)) {
        die(6, mode == 0 ? "instantiate failed with the right token" :
                           "instantiate succeeded with a bad argument");
    }
    if (insts[s] == NULL) {
        envs[s].alive = 0;
    }
    printf("inst %s\n", insts[s] != NULL ? "ok" : "NULL");
}

static int do_set(Inst c, int f32, size_t n, const unsigned *vr, const double *v)
{
#if HARNESS_FMI == 2
    (void)f32;
    return (int)fmi2SetReal(c, vr, n, v);
#else
    if (f32) {
        float f[MAX_N];
        size_t i;
        for (i = 0; i < n; i++) {
            /* out-of-range doubles become +-inf (a float conversion would be undefined) */
            f[i] = isnan(v[i]) ? (float)v[i] : fabs(v[i]) > 3.4e38 ? (v[i] > 0 ? HUGE_VALF : -HUGE_VALF) : (float)v[i];
        }
        return (int)fmi3SetFloat32(c, vr, n, f, n);
    }
    return (int)fmi3SetFloat64(c, vr, n, v, n);
#endif
}

static int do_get(Inst c, int f32, size_t n, const unsigned *vr, double *v)
{
#if HARNESS_FMI == 2
    (void)f32;
    return (int)fmi2GetReal(c, vr, n, v);
#else
    if (f32) {
        float f[MAX_N];
        size_t i;
        int st = (int)fmi3GetFloat32(c, vr, n, f, n);
        for (i = 0; i < n; i++) {
            v[i] = (double)f[i];
        }
        return st;
    }
    return (int)fmi3GetFloat64(c, vr, n, v, n);
#endif
}

static void print_statuses(const char *name, const int *r, size_t n)
{
    size_t i;
    printf("%s", name);
    for (i = 0; i < n; i++) {
        printf(" %d", r[i]);
    }
    printf("\n");
}

static void unsupported(Inst c)
{
    unsigned vr[1] = {1};
    double d[1] = {0.0};
    int r[40];
    size_t n = 0;
#if HARNESS_FMI == 2
    fmi2Integer ord[1] = {1};
    fmi2Status st;
    r[n++] = (int)fmi2GetDirectionalDerivative(c, vr, 1, vr, 1, d, d);
    r[n++] = (int)fmi2SetRealInputDerivatives(c, vr, 1, ord, d);
    r[n++] = (int)fmi2GetRealOutputDerivatives(c, vr, 1, ord, d);
    r[n++] = (int)fmi2CancelStep(c);
    r[n++] = (int)fmi2GetStatus(c, fmi2DoStepStatus, &st);
    r[n++] = (int)fmi2GetIntegerStatus(c, fmi2DoStepStatus, ord);
    r[n++] = (int)fmi2GetStringStatus(c, fmi2PendingStatus, NULL);
    print_statuses("unsup", r, n);
#else
    fmi3Boolean b[6];
    fmi3Float64 t;
    fmi3UInt64 u[2];
    fmi3IntervalQualifier q[1];
    size_t cnt;
    fmi3Int32 ord[1] = {1};
    r[n++] = (int)fmi3EnterEventMode(c);
    r[n++] = (int)fmi3GetDirectionalDerivative(c, vr, 1, vr, 1, d, 1, d, 1);
    r[n++] = (int)fmi3GetAdjointDerivative(c, vr, 1, vr, 1, d, 1, d, 1);
    r[n++] = (int)fmi3EnterConfigurationMode(c);
    r[n++] = (int)fmi3ExitConfigurationMode(c);
    r[n++] = (int)fmi3GetIntervalDecimal(c, vr, 1, d, q);
    r[n++] = (int)fmi3GetIntervalFraction(c, vr, 1, u, u + 1, q);
    r[n++] = (int)fmi3GetShiftDecimal(c, vr, 1, d);
    r[n++] = (int)fmi3GetShiftFraction(c, vr, 1, u, u + 1);
    r[n++] = (int)fmi3SetIntervalDecimal(c, vr, 1, d);
    r[n++] = (int)fmi3SetIntervalFraction(c, vr, 1, u, u + 1);
    r[n++] = (int)fmi3SetShiftDecimal(c, vr, 1, d);
    r[n++] = (int)fmi3SetShiftFraction(c, vr, 1, u, u + 1);
    r[n++] = (int)fmi3EvaluateDiscreteStates(c);
    r[n++] = (int)fmi3UpdateDiscreteStates(c, b, b + 1, b + 2, b + 3, b + 4, &t);
    r[n++] = (int)fmi3EnterContinuousTimeMode(c);
    r[n++] = (int)fmi3CompletedIntegratorStep(c, fmi3True, b, b + 1);
    r[n++] = (int)fmi3SetTime(c, 1.0);
    r[n++] = (int)fmi3SetContinuousStates(c, d, 1);
    r[n++] = (int)fmi3GetContinuousStateDerivatives(c, d, 1);
    r[n++] = (int)fmi3GetEventIndicators(c, d, 1);
    r[n++] = (int)fmi3GetContinuousStates(c, d, 1);
    r[n++] = (int)fmi3GetNominalsOfContinuousStates(c, d, 1);
    r[n++] = (int)fmi3GetNumberOfEventIndicators(c, &cnt);
    r[n++] = (int)fmi3GetNumberOfContinuousStates(c, &cnt);
    r[n++] = (int)fmi3EnterStepMode(c);
    r[n++] = (int)fmi3GetOutputDerivatives(c, vr, 1, ord, d, 1);
    r[n++] = (int)fmi3ActivateModelPartition(c, 1, 0.0);
    r[n++] = (int)fmi3GetNumberOfVariableDependencies(c, 1, &cnt);
    r[n++] = (int)fmi3GetVariableDependencies(c, 1, &cnt, vr, &cnt, NULL, 1);
    print_statuses("unsup", r, n);
#endif
}

static void other_types(Inst c)
{
    unsigned vr[1] = {1};
#if HARNESS_FMI == 2
    fmi2Integer i[1] = {0};
    fmi2Boolean b[1] = {0};
    fmi2String s[1] = {"x"};
    int r[7];
    r[0] = (int)fmi2GetInteger(c, vr, 1, i);
    r[1] = (int)fmi2SetInteger(c, vr, 1, i);
    r[2] = (int)fmi2GetBoolean(c, vr, 1, b);
    r[3] = (int)fmi2SetBoolean(c, vr, 1, b);
    r[4] = (int)fmi2GetString(c, vr, 1, s);
    r[5] = (int)fmi2SetString(c, vr, 1, s);
    r[6] = (int)fmi2GetInteger(c, vr, 0, i);
    print_statuses("other", r, 7);
#else
    fmi3Int8 i8[1] = {0};
    fmi3UInt64 u64[1] = {0};
    fmi3Boolean b[1] = {0};
    fmi3String s[1] = {"x"};
    fmi3Binary bin[1] = {NULL};
    size_t sz[1] = {0};
    fmi3Clock clk[1] = {0};
    int r[10];
    r[0] = (int)fmi3GetInt8(c, vr, 1, i8, 1);
    r[1] = (int)fmi3SetUInt64(c, vr, 1, u64, 1);
    r[2] = (int)fmi3GetBoolean(c, vr, 1, b, 1);
    r[3] = (int)fmi3SetBoolean(c, vr, 1, b, 1);
    r[4] = (int)fmi3GetString(c, vr, 1, s, 1);
    r[5] = (int)fmi3SetString(c, vr, 1, s, 1);
    r[6] = (int)fmi3GetBinary(c, vr, 1, sz, bin, 1);
    r[7] = (int)fmi3SetBinary(c, vr, 1, sz, (const fmi3Binary *)bin, 1);
    r[8] = (int)fmi3GetClock(c, vr, 1, clk);
    r[9] = (int)fmi3GetInt8(c, vr, 0, i8, 0);
    print_statuses("other", r, 10);
#endif
}

static void null_instance(void)
{
    double d[1];
    unsigned vr[1] = {1};
    State st = NULL;
    size_t n;
#if HARNESS_FMI == 2
    fmi2Boolean b;
    int r[14];
    r[0] = (int)fmi2SetDebugLogging(NULL, fmi2True, 0, NULL);
    r[1] = (int)fmi2SetupExperiment(NULL, 0, 0.0, 0.0, 0, 0.0);
    r[2] = (int)fmi2EnterInitializationMode(NULL);
    r[3] = (int)fmi2ExitInitializationMode(NULL);
    r[4] = (int)fmi2Terminate(NULL);
    r[5] = (int)fmi2Reset(NULL);
    r[6] = (int)fmi2GetReal(NULL, vr, 1, d);
    r[7] = (int)fmi2SetReal(NULL, vr, 1, d);
    r[8] = (int)fmi2DoStep(NULL, 0.0, 0.1, 1);
    r[9] = (int)fmi2GetFMUstate(NULL, &st);
    r[10] = (int)fmi2SerializedFMUstateSize(NULL, st, &n);
    r[11] = (int)fmi2GetBooleanStatus(NULL, fmi2Terminated, &b);
    r[12] = (int)fmi2GetRealStatus(NULL, fmi2LastSuccessfulTime, d);
    r[13] = (int)fmi2CancelStep(NULL);
    print_statuses("nullinst", r, 14);
    fmi2FreeInstance(NULL);
#else
    fmi3Boolean b[3];
    int r[12];
    r[0] = (int)fmi3SetDebugLogging(NULL, fmi3True, 0, NULL);
    r[1] = (int)fmi3EnterInitializationMode(NULL, 0, 0.0, 0.0, 0, 0.0);
    r[2] = (int)fmi3ExitInitializationMode(NULL);
    r[3] = (int)fmi3Terminate(NULL);
    r[4] = (int)fmi3Reset(NULL);
    r[5] = (int)fmi3GetFloat64(NULL, vr, 1, d, 1);
    r[6] = (int)fmi3SetFloat64(NULL, vr, 1, d, 1);
    r[7] = (int)fmi3DoStep(NULL, 0.0, 0.1, fmi3True, b, b + 1, b + 2, d);
    r[8] = (int)fmi3GetFMUState(NULL, &st);
    r[9] = (int)fmi3SerializedFMUStateSize(NULL, st, &n);
    r[10] = (int)fmi3EnterEventMode(NULL);
    r[11] = (int)fmi3GetInt32(NULL, vr, 1, NULL, 1);
    print_statuses("nullinst", r, 12);
    fmi3FreeInstance(NULL);
#endif
}

static void check_finite(int status, size_t n, const double *v, const char *what)
{
    size_t i;
    if (status > 1) {
        return;
    }
    for (i = 0; i < n; i++) {
        if (!isfinite(v[i])) {
            die(2, what);
        }
    }
}

int main(void)
{
    char line[8192];
    while (fgets(line, sizeof line, stdin) != NULL) {
        char *cmd = strtok(line, " \t\r\n");
        line_no++;
        if (cmd == NULL || cmd[0] == '#') {
            continue;
        }
        if (strcmp(cmd, "inst") == 0) {
            int s = slot_arg(N_SLOTS), mode = atoi(tok()), on = atoi(tok());
            char *res = tok();
            char *decoded = strcmp(res, "-") == 0 ? NULL : hex_decode(res);
            instantiate(s, mode, on, decoded);
            free(decoded);
        } else if (strcmp(cmd, "flip") == 0) {
            int b = slot_arg(N_BLOBS);
            size_t pos = (size_t)atol(tok());
            int byte = atoi(tok());
            if (blobs[b] != NULL && blob_size[b] > 0) {
                blobs[b][pos % blob_size[b]] ^= (unsigned char)byte;
            }
            printf("flip\n");
        } else if (strcmp(cmd, "trunc") == 0) {
            int b = slot_arg(N_BLOBS);
            size_t n = (size_t)atol(tok());
            if (n < blob_size[b]) {
                blob_size[b] = n;
            }
            printf("trunc\n");
        } else if (strcmp(cmd, "nullinst") == 0) {
            null_instance();
        } else {
            int s = slot_arg(N_SLOTS);
            Inst c = insts[s];
            if (c == NULL) {
                printf("%s skipped\n", cmd); /* consume the rest of the line */
                continue;
            }
            if (strcmp(cmd, "free") == 0) {
                release(s);
                printf("free\n");
            } else if (strcmp(cmd, "setup") == 0) {
                double t0 = num();
                int def = atoi(tok());
                double stop = num();
                now[s] = t0;
#if HARNESS_FMI == 2
                printf("setup %d\n", (int)fmi2SetupExperiment(c, 0, 0.0, t0, def, stop));
#else
                /* FMI 3 has no SetupExperiment: enter Initialization Mode with these */
                printf("setup %d\n", (int)fmi3EnterInitializationMode(c, 0, 0.0, t0, def, stop));
#endif
            } else if (strcmp(cmd, "enter") == 0) {
#if HARNESS_FMI == 2
                printf("enter %d\n", (int)fmi2EnterInitializationMode(c));
#else
                printf("enter %d\n", (int)fmi3EnterInitializationMode(c, 0, 0.0, now[s], 0, 0.0));
#endif
            } else if (strcmp(cmd, "exit") == 0) {
                printf("exit %d\n", (int)FMI_(ExitInitializationMode)(c));
            } else if (strcmp(cmd, "term") == 0) {
                printf("term %d\n", (int)FMI_(Terminate)(c));
            } else if (strcmp(cmd, "reset") == 0) {
                now[s] = 0.0;
                printf("reset %d\n", (int)FMI_(Reset)(c));
            } else if (strcmp(cmd, "log") == 0) {
                int on = atoi(tok());
                size_t n = (size_t)atoi(tok()), i;
                const char *cats[MAX_N];
                if (n > MAX_N) {
                    die(5, "too many categories");
                }
                for (i = 0; i < n; i++) {
                    char *t = tok();
                    cats[i] = strcmp(t, "NULL") == 0 ? NULL : t;
                }
#if HARNESS_FMI == 2
                printf("log %d\n", (int)fmi2SetDebugLogging(c, on, n, n ? cats : NULL));
#else
                printf("log %d\n", (int)fmi3SetDebugLogging(c, on, n, n ? cats : NULL));
#endif
            } else if (strcmp(cmd, "set") == 0 || strcmp(cmd, "get") == 0) {
                int f32 = strcmp(tok(), "f32") == 0;
                size_t n = (size_t)atoi(tok()), i;
                unsigned vr[MAX_N];
                double v[MAX_N];
                int st;
                if (n > MAX_N) {
                    die(5, "too many values");
                }
                for (i = 0; i < n; i++) {
                    vr[i] = (unsigned)strtoul(tok(), NULL, 10);
                    if (cmd[0] == 's') {
                        v[i] = num();
                    }
                }
                if (cmd[0] == 's') {
                    printf("set %d\n", do_set(c, f32, n, vr, v));
                } else {
                    st = do_get(c, f32, n, vr, v);
                    check_finite(st, n, v, "Get reported OK/Warning with a non-finite value");
                    printf("get %d", st);
                    for (i = 0; i < n && st <= 1; i++) {
                        printf(" %.17g", v[i]);
                    }
                    printf("\n");
                }
            } else if (strcmp(cmd, "setnull") == 0 || strcmp(cmd, "getnull") == 0) {
                size_t n = (size_t)atoi(tok());
                unsigned vr[1] = {1};
                double v[1] = {0.0};
                if (cmd[0] == 's') {
#if HARNESS_FMI == 2
                    int a = (int)fmi2SetReal(c, NULL, n, v);
                    printf("setnull %d %d\n", a, (int)fmi2SetReal(c, vr, n, NULL));
#else
                    int a = (int)fmi3SetFloat64(c, NULL, n, v, n);
                    printf("setnull %d %d\n", a, (int)fmi3SetFloat64(c, vr, n, NULL, n));
#endif
                } else {
#if HARNESS_FMI == 2
                    int a = (int)fmi2GetReal(c, NULL, n, v);
                    printf("getnull %d %d\n", a, (int)fmi2GetReal(c, vr, n, NULL));
#else
                    int a = (int)fmi3GetFloat64(c, NULL, n, v, n);
                    printf("getnull %d %d\n", a, (int)fmi3GetFloat64(c, vr, n, NULL, n));
#endif
                }
            } else if (strcmp(cmd, "shape") == 0) {
                size_t n = (size_t)atoi(tok()), m = (size_t)atoi(tok());
                unsigned vr[MAX_N];
                double v[MAX_N];
                size_t i;
                if (n > MAX_N || m > MAX_N) {
                    die(5, "too many values");
                }
                for (i = 0; i < MAX_N; i++) {
                    vr[i] = (unsigned)i;
                    v[i] = 0.0;
                }
#if HARNESS_FMI == 2
                int a = (int)fmi2GetReal(c, vr, n, v);
                (void)m;
                check_finite(a, n, v, "Get reported OK/Warning with a non-finite value");
                printf("shape %d\n", a);
#else
                int a = (int)fmi3GetFloat64(c, vr, n, v, m);
                check_finite(a, n, v, "Get reported OK/Warning with a non-finite value");
                printf("shape %d %d\n", a, (int)fmi3SetFloat64(c, vr, n, v, m));
#endif
            } else if (strcmp(cmd, "step") == 0) {
                double t = time_arg(s), h = num();
#if HARNESS_FMI == 2
                int st = (int)fmi2DoStep(c, t, h, fmi2True);
                if (st <= 1) {
                    now[s] = t + h;
                }
                printf("step %d\n", st);
#else
                fmi3Boolean ev = 7, term = 7, early = 7;
                fmi3Float64 last = NAN;
                int st = (int)fmi3DoStep(c, t, h, fmi3True, &ev, &term, &early, &last);
                if (st <= 1) {
                    now[s] = t + h;
                }
                if (st <= 2) {
                    check_finite(0, 1, &last, "doStep: lastSuccessfulTime not finite");
                }
                printf("step %d %d %d %d %.17g\n", st, (int)ev, (int)term, (int)early, last);
#endif
            } else if (strcmp(cmd, "status") == 0) {
#if HARNESS_FMI == 2
                fmi2Real last = NAN;
                fmi2Boolean term = 7;
                int a = (int)fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &last);
                int b = (int)fmi2GetBooleanStatus(c, fmi2Terminated, &term);
                check_finite(a, 1, &last, "lastSuccessfulTime not finite");
                printf("status %d %d %.17g %d\n", a, b, a == 0 ? last : 0.0, b == 0 ? term : 0);
#else
                unsigned vr[1] = {SMFC_FMU_TIME_VR};
                double t = NAN;
                int a = (int)fmi3GetFloat64(c, vr, 1, &t, 1);
                check_finite(a, 1, &t, "time not finite");
                printf("status %d %.17g\n", a, a <= 1 ? t : 0.0);
#endif
            } else if (strcmp(cmd, "unsup") == 0) {
                unsupported(c);
            } else if (strcmp(cmd, "other") == 0) {
                other_types(c);
            } else if (strcmp(cmd, "gst") == 0 || strcmp(cmd, "gstnew") == 0) {
                int k = slot_arg(N_STATES);
                if (cmd[3] == 'n') {
                    states[k] = NULL; /* a fresh state (the old one stays with its instance) */
                }
#if HARNESS_FMI == 2
                printf("%s %d\n", cmd, (int)fmi2GetFMUstate(c, &states[k]));
#else
                printf("%s %d\n", cmd, (int)fmi3GetFMUState(c, &states[k]));
#endif
            } else if (strcmp(cmd, "sst") == 0) {
                int k = slot_arg(N_STATES);
#if HARNESS_FMI == 2
                printf("sst %d\n", (int)fmi2SetFMUstate(c, states[k]));
#else
                printf("sst %d\n", (int)fmi3SetFMUState(c, states[k]));
#endif
            } else if (strcmp(cmd, "fst") == 0) {
                int k = slot_arg(N_STATES);
#if HARNESS_FMI == 2
                printf("fst %d\n", (int)fmi2FreeFMUstate(c, &states[k]));
#else
                printf("fst %d\n", (int)fmi3FreeFMUState(c, &states[k]));
#endif
            } else if (strcmp(cmd, "ser") == 0) {
                int k = slot_arg(N_STATES), b = slot_arg(N_BLOBS), st;
                size_t n = 0;
#if HARNESS_FMI == 2
                st = (int)fmi2SerializedFMUstateSize(c, states[k], &n);
#else
                st = (int)fmi3SerializedFMUStateSize(c, states[k], &n);
#endif
                if (st == 0) {
                    free(blobs[b]);
                    blobs[b] = (unsigned char *)malloc(n);
                    blob_size[b] = n;
#if HARNESS_FMI == 2
                    st = (int)fmi2SerializeFMUstate(c, states[k], (fmi2Byte *)blobs[b], n);
#else
                    st = (int)fmi3SerializeFMUState(c, states[k], blobs[b], n);
#endif
                }
                printf("ser %d %lu\n", st, (unsigned long)n);
            } else if (strcmp(cmd, "des") == 0) {
                int b = slot_arg(N_BLOBS), k = slot_arg(N_STATES);
#if HARNESS_FMI == 2
                printf("des %d\n", (int)fmi2DeSerializeFMUstate(c, (const fmi2Byte *)blobs[b],
                                                               blob_size[b], &states[k]));
#else
                printf("des %d\n", (int)fmi3DeserializeFMUState(c, blobs[b], blob_size[b],
                                                               &states[k]));
#endif
            } else {
                die(5, "unknown command");
            }
        }
        fflush(stdout);
    }
    {
        int s, b;
        for (s = 0; s < N_SLOTS; s++) {
            release(s);
        }
        for (b = 0; b < N_BLOBS; b++) {
            free(blobs[b]);
        }
    }
    printf("END\n");
    return 0;
}
