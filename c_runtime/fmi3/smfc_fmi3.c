/* smfc_fmi3.c -- the FMI 3.0 co-simulation adapter of every smfc_fmi FMU.
 *
 * Exports every function of fmi3Functions.h. Names are unprefixed unless the build defines
 * FMI3_FUNCTION_PREFIX (opt-in, for static linking): a shared library built from the
 * sources by `fmpy compile` or any CMake build loads without extra flags. The functions map
 * onto the same version-neutral core as FMI 2 (../fmu/smfc_fmu_core.h). Supported: Float64
 * and Float32 get/set (time is the independent variable, read-only), initialization, doStep,
 * Terminate, Reset, FMU states and their serialisation, logging. Everything else (Model
 * Exchange, Scheduled Execution, event mode, clocks, configuration mode, derivatives,
 * integer / boolean / string / binary variables) logs the reason and returns fmi3Error.
 * Memory comes from calloc/free; no globals: instances of one binary share nothing.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "smfc_fmu_core.h"
#include "smfc_fmu_config.h"

typedef struct {
    smfc_fmu core; /* first member: the core's logger casts back */
    fmi3LogMessageCallback log_message;
    fmi3InstanceEnvironment env;
} Instance;

#define CORE(inst) ((inst) != NULL ? &((Instance *)(inst))->core : NULL)
#define ERR(x) ((fmi3Status)(x))

static void log_fmi3(const smfc_fmu *c, int status, const char *category, const char *message)
{
    const Instance *inst = (const Instance *)c;
    if (inst->log_message != NULL) {
        inst->log_message(inst->env, (fmi3Status)status, category, message);
    }
}

static void *zalloc(size_t n, size_t size)
{
    return calloc(n, size);
}

/* nValues must be the number of values of the variables: one per scalar, the size of each
 * array (c may be NULL: the core refuses a NULL instance, and logs nothing for it) */
static int bad_shape(smfc_fmu *c, const char *fn, const fmi3ValueReference vr[], size_t nvr,
                     size_t nvalues, const void *values)
{
    const size_t want = smfc_fmu_value_count(vr, nvr);
    if (want != nvalues) {
        (void)smfc_fmu_fail(c, "%s: nValues = %lu but the %lu value references take %lu values",
                            fn, (unsigned long)nvalues, (unsigned long)nvr, (unsigned long)want);
        return 1;
    }
    if (nvr > 0 && values == NULL) {
        (void)smfc_fmu_fail(c, "%s: values is NULL", fn);
        return 1;
    }
    return 0;
}

/* ---- inquiry, logging ------------------------------------------------------------------- */
const char *fmi3GetVersion(void)
{
    return fmi3Version;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    return ERR(smfc_fmu_set_debug_logging(CORE(instance), "fmi3SetDebugLogging",
                                          loggingOn != fmi3False, nCategories, categories));
}

/* ---- creation and destruction ----------------------------------------------------------- */
static void early_log(fmi3LogMessageCallback log, fmi3InstanceEnvironment env, const char *msg)
{
    if (log != NULL) {
        log(env, fmi3Error, "logStatusError", msg);
    }
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    early_log(logMessage, instanceEnvironment,
              "fmi3InstantiateModelExchange: this FMU supports co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    Instance *inst;
    char shown[120], msg[400];
    (void)visible;
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate; /* providesIntermediateUpdate = false: never called */
    if (instanceName == NULL || instanceName[0] == '\0') {
        early_log(logMessage, instanceEnvironment,
                  "fmi3InstantiateCoSimulation: missing instance name");
        return NULL;
    }
    if (instantiationToken == NULL || strcmp(instantiationToken, SMFC_FMU_TOKEN) != 0) {
        smfc_fmu_printable(instantiationToken, shown, sizeof shown);
        (void)snprintf(msg, sizeof msg,
                       "fmi3InstantiateCoSimulation: instantiationToken %s does not match the "
                       "FMU's %s", shown, SMFC_FMU_TOKEN);
        early_log(logMessage, instanceEnvironment, msg);
        return NULL;
    }
    if (eventModeUsed) {
        early_log(logMessage, instanceEnvironment,
                  "fmi3InstantiateCoSimulation: eventModeUsed = true, but hasEventMode = false");
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (inst == NULL) {
        early_log(logMessage, instanceEnvironment, "fmi3InstantiateCoSimulation: out of memory");
        return NULL;
    }
    inst->log_message = logMessage;
    inst->env = instanceEnvironment;
    inst->core.log = log_fmi3;
    inst->core.alloc = zalloc;
    inst->core.release = free;
    if (!smfc_fmu_init(&inst->core, instanceName, loggingOn != fmi3False)) {
        early_log(logMessage, instanceEnvironment, "fmi3InstantiateCoSimulation: out of memory");
        smfc_fmu_destroy(&inst->core);
        free(inst);
        return NULL;
    }
    smfc_fmu_logf(&inst->core, SMFC_OK, SMFC_CAT_EVENTS, "instantiated (instantiationToken %s)",
                  SMFC_FMU_TOKEN);
    if (earlyReturnAllowed) {
        smfc_fmu_logf(&inst->core, SMFC_OK, SMFC_CAT_EVENTS,
                      "earlyReturnAllowed: doStep never returns early");
    }
    if (nRequiredIntermediateVariables > 0) {
        smfc_fmu_logf(&inst->core, SMFC_WARNING, SMFC_CAT_WARNING,
                      "%lu required intermediate variables ignored (no intermediate update)",
                      (unsigned long)nRequiredIntermediateVariables);
    }
    smfc_fmu_log_resources(&inst->core, resourcePath);
    return inst;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName,
                                               fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    early_log(logMessage, instanceEnvironment,
              "fmi3InstantiateScheduledExecution: this FMU supports co-simulation only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    Instance *inst = (Instance *)instance;
    if (inst == NULL) {
        return;
    }
    smfc_fmu_destroy(&inst->core);
    free(inst);
}

/* ---- initialisation, termination, reset ------------------------------------------------- */
fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    smfc_fmu *c = CORE(instance);
    int st;
    (void)toleranceDefined; /* fixed-step models: the tolerance is not used */
    (void)tolerance;
    st = smfc_fmu_setup(c, "fmi3EnterInitializationMode", startTime, stopTimeDefined != fmi3False,
                        stopTime);
    if (st != SMFC_OK) {
        return ERR(st);
    }
    return ERR(smfc_fmu_enter_init(c, "fmi3EnterInitializationMode"));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    return ERR(smfc_fmu_exit_init(CORE(instance), "fmi3ExitInitializationMode"));
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    return ERR(smfc_fmu_unsupported(CORE(instance), "fmi3EnterEventMode (hasEventMode = false)"));
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    return ERR(smfc_fmu_terminate(CORE(instance), "fmi3Terminate"));
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    return ERR(smfc_fmu_reset(CORE(instance), "fmi3Reset"));
}

/* ---- Float64 and Float32 ---------------------------------------------------------------- */
/* One core call for both types: of its last two arguments (F64, F32) exactly one is `values`,
 * the other NULL, and that selects the FMI type. CONST is `const` for the setters. */
#define FLOAT_ACCESS(fn, core_fn, CONST, T, F64, F32)                                         \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],          \
                  size_t nValueReferences, CONST T values[], size_t nValues)                  \
    {                                                                                         \
        smfc_fmu *c = CORE(instance);                                                         \
        if (bad_shape(c, #fn, valueReferences, nValueReferences, nValues, values)) {          \
            return fmi3Error;                                                                 \
        }                                                                                     \
        return ERR(core_fn(c, #fn, valueReferences, nValueReferences, F64, F32));             \
    }

FLOAT_ACCESS(fmi3GetFloat32, smfc_fmu_get, , fmi3Float32, NULL, values)
FLOAT_ACCESS(fmi3GetFloat64, smfc_fmu_get, , fmi3Float64, values, NULL)
FLOAT_ACCESS(fmi3SetFloat32, smfc_fmu_set, const, fmi3Float32, NULL, values)
FLOAT_ACCESS(fmi3SetFloat64, smfc_fmu_set, const, fmi3Float64, values, NULL)

/* ---- types this FMU has no variables of -------------------------------------------------- */
#define NO_VARIABLES(fn)                                                                      \
    (void)values;                                                                             \
    (void)nValues;                                                                            \
    return ERR(smfc_fmu_no_variables(CORE(instance), #fn, valueReferences, nValueReferences))

#define GETTER(fn, T)                                                                         \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],          \
                  size_t nValueReferences, T values[], size_t nValues)                        \
    {                                                                                         \
        NO_VARIABLES(fn);                                                                     \
    }
#define SETTER(fn, T)                                                                         \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],          \
                  size_t nValueReferences, const T values[], size_t nValues)                  \
    {                                                                                         \
        NO_VARIABLES(fn);                                                                     \
    }

GETTER(fmi3GetInt8, fmi3Int8)
GETTER(fmi3GetUInt8, fmi3UInt8)
GETTER(fmi3GetInt16, fmi3Int16)
GETTER(fmi3GetUInt16, fmi3UInt16)
GETTER(fmi3GetInt32, fmi3Int32)
GETTER(fmi3GetUInt32, fmi3UInt32)
GETTER(fmi3GetInt64, fmi3Int64)
GETTER(fmi3GetUInt64, fmi3UInt64)
GETTER(fmi3GetBoolean, fmi3Boolean)
GETTER(fmi3GetString, fmi3String)
SETTER(fmi3SetInt8, fmi3Int8)
SETTER(fmi3SetUInt8, fmi3UInt8)
SETTER(fmi3SetInt16, fmi3Int16)
SETTER(fmi3SetUInt16, fmi3UInt16)
SETTER(fmi3SetInt32, fmi3Int32)
SETTER(fmi3SetUInt32, fmi3UInt32)
SETTER(fmi3SetInt64, fmi3Int64)
SETTER(fmi3SetUInt64, fmi3UInt64)
SETTER(fmi3SetBoolean, fmi3Boolean)
SETTER(fmi3SetString, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues)
{
    (void)valueSizes;
    NO_VARIABLES(fmi3GetBinary);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    (void)valueSizes;
    NO_VARIABLES(fmi3SetBinary);
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[])
{
    (void)values;
    return ERR(smfc_fmu_no_variables(CORE(instance), "fmi3GetClock", valueReferences,
                                     nValueReferences));
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[])
{
    (void)values;
    return ERR(smfc_fmu_no_variables(CORE(instance), "fmi3SetClock", valueReferences,
                                     nValueReferences));
}

/* ---- dependencies, FMU state, derivatives ------------------------------------------------ */
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)valueReference;
    (void)nDependencies;
    return ERR(smfc_fmu_unsupported(CORE(instance), "fmi3GetNumberOfVariableDependencies "
                                                    "(providesPerElementDependencies = false)"));
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    return ERR(smfc_fmu_unsupported(CORE(instance), "fmi3GetVariableDependencies "
                                                    "(providesPerElementDependencies = false)"));
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return ERR(smfc_fmu_get_state(CORE(instance), "fmi3GetFMUState", FMUState));
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    return ERR(smfc_fmu_set_state(CORE(instance), "fmi3SetFMUState", FMUState));
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return ERR(smfc_fmu_free_state(CORE(instance), "fmi3FreeFMUState", FMUState));
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    return ERR(smfc_fmu_serialized_size(CORE(instance), "fmi3SerializedFMUStateSize", FMUState,
                                        size));
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size)
{
    return ERR(smfc_fmu_serialize(CORE(instance), "fmi3SerializeFMUState", FMUState,
                                  serializedState, size));
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState)
{
    return ERR(smfc_fmu_deserialize(CORE(instance), "fmi3DeserializeFMUState", serializedState,
                                    size, FMUState));
}

/* providesDirectionalDerivatives = providesAdjointDerivatives = false */
#define NO_DERIVATIVES(fn)                                                                    \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference unknowns[],                 \
                  size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns,        \
                  const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],          \
                  size_t nSensitivity)                                                        \
    {                                                                                         \
        (void)unknowns;                                                                       \
        (void)nUnknowns;                                                                      \
        (void)knowns;                                                                         \
        (void)nKnowns;                                                                        \
        (void)seed;                                                                           \
        (void)nSeed;                                                                          \
        (void)sensitivity;                                                                    \
        (void)nSensitivity;                                                                   \
        return ERR(smfc_fmu_unsupported(CORE(instance), #fn));                                \
    }

NO_DERIVATIVES(fmi3GetDirectionalDerivative)
NO_DERIVATIVES(fmi3GetAdjointDerivative)

/* ---- configuration mode, clocks, event mode ---------------------------------------------- */
#define UNSUPPORTED(fn, why) return ERR(smfc_fmu_unsupported(CORE(instance), #fn " " why))

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    UNSUPPORTED(fmi3EnterConfigurationMode, "(no structural parameters)");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    UNSUPPORTED(fmi3ExitConfigurationMode, "(no structural parameters)");
}

/* the two setters of clock values as fractions (counters / resolutions) */
#define SET_FRACTION(fn)                                                                      \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],          \
                  size_t nValueReferences, const fmi3UInt64 counters[],                       \
                  const fmi3UInt64 resolutions[])                                             \
    {                                                                                         \
        (void)valueReferences;                                                                \
        (void)nValueReferences;                                                               \
        (void)counters;                                                                       \
        (void)resolutions;                                                                    \
        UNSUPPORTED(fn, "(no clocks)");                                                       \
    }

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    (void)qualifiers;
    UNSUPPORTED(fmi3GetIntervalDecimal, "(no clocks)");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    UNSUPPORTED(fmi3GetIntervalFraction, "(no clocks)");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    UNSUPPORTED(fmi3GetShiftDecimal, "(no clocks)");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    UNSUPPORTED(fmi3GetShiftFraction, "(no clocks)");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    UNSUPPORTED(fmi3SetIntervalDecimal, "(no clocks)");
}

SET_FRACTION(fmi3SetIntervalFraction)

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    UNSUPPORTED(fmi3SetShiftDecimal, "(no clocks)");
}

SET_FRACTION(fmi3SetShiftFraction)

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    UNSUPPORTED(fmi3EvaluateDiscreteStates, "(no event mode)");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate;
    (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined;
    (void)nextEventTime;
    UNSUPPORTED(fmi3UpdateDiscreteStates, "(no event mode)");
}

/* ---- model exchange: not provided ---------------------------------------------------------- */
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    UNSUPPORTED(fmi3EnterContinuousTimeMode, "(co-simulation only)");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    UNSUPPORTED(fmi3CompletedIntegratorStep, "(co-simulation only)");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    (void)time;
    UNSUPPORTED(fmi3SetTime, "(co-simulation only)");
}

/* the Model Exchange functions on a vector of continuous states or event indicators */
#define NO_VECTOR(fn, CONST)                                                                  \
    fmi3Status fn(fmi3Instance instance, CONST fmi3Float64 values[], size_t nValues)          \
    {                                                                                         \
        (void)values;                                                                         \
        (void)nValues;                                                                        \
        UNSUPPORTED(fn, "(co-simulation only)");                                              \
    }

NO_VECTOR(fmi3SetContinuousStates, const)
NO_VECTOR(fmi3GetContinuousStateDerivatives, )
NO_VECTOR(fmi3GetEventIndicators, )
NO_VECTOR(fmi3GetContinuousStates, )
NO_VECTOR(fmi3GetNominalsOfContinuousStates, )

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    (void)nEventIndicators;
    UNSUPPORTED(fmi3GetNumberOfEventIndicators, "(co-simulation only)");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    (void)nContinuousStates;
    UNSUPPORTED(fmi3GetNumberOfContinuousStates, "(co-simulation only)");
}

/* ---- co-simulation ------------------------------------------------------------------------- */
fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    UNSUPPORTED(fmi3EnterStepMode, "(no event mode: ExitInitializationMode enters Step Mode)");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    UNSUPPORTED(fmi3GetOutputDerivatives, "(maxOutputDerivativeOrder = 0)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    smfc_fmu *c = CORE(instance);
    int st;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL) {
        return fmi3Error;
    }
    if (eventHandlingNeeded == NULL || terminateSimulation == NULL || earlyReturn == NULL ||
        lastSuccessfulTime == NULL) {
        return ERR(smfc_fmu_fail(c, "fmi3DoStep: an output argument is NULL"));
    }
    st = smfc_fmu_do_step(c, "fmi3DoStep", currentCommunicationPoint, communicationStepSize);
    *eventHandlingNeeded = fmi3False;
    *earlyReturn = fmi3False;
    *terminateSimulation = st == SMFC_DISCARD ? fmi3True : fmi3False;
    *lastSuccessfulTime = c->d.last_successful_time;
    return ERR(st);
}

/* ---- scheduled execution: not provided ----------------------------------------------------- */
fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference;
    (void)activationTime;
    UNSUPPORTED(fmi3ActivateModelPartition, "(co-simulation only)");
}
