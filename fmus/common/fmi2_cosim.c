/* fmi2_cosim.c: the one FMI 2.0 Co-Simulation layer shared by every aeroarma unit: its entry points.
 *
 * It owns the call sequence (the CS state machine of FMI 2.0, section 4.2.4), every argument check,
 * value-reference lookup, time keeping (time = start + step count x step size), lazy direct
 * feedthrough and logging. The unit behind it (unit.h) only loads its data, computes outputs and
 * advances its state. The variable table is in variables.c, the FMU state in fmu_state.c; the three
 * share instance.h. Nothing here is global or mutable: any number of instances may live in one process.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "instance.h"
#include "resource_uri.h"

/* ---- helpers -------------------------------------------------------------------------------------------- */

const char *phase_name(int phase) {
    switch (phase) {
    case PHASE_INSTANTIATED: return "instantiated";
    case PHASE_INITIALIZATION: return "initialization mode";
    case PHASE_STEP_COMPLETE: return "step complete";
    case PHASE_STEP_FAILED: return "step failed";
    case PHASE_TERMINATED: return "terminated";
    case PHASE_ERROR: return "error";
    default: return "fatal";
    }
}

/* The call-sequence check every entry point starts with. */
int instance_allowed(Instance *inst, const char *function, int phases) {
    if (!inst) return 0;
    log_call(&inst->log, "%s", function);
    if (inst->now.phase & phases) return 1;
    log_error(&inst->log, "%s may not be called in state '%s'", function, phase_name(inst->now.phase));
    return 0;
}

/* Every fmi2Error ends the simulation (FMI 2.0, 2.1.3): only SetFMUstate, Reset and FreeInstance help. */
static fmi2Status fail(Instance *inst) {
    if (inst->now.phase & (PHASE_INSTANTIATED | PHASE_INITIALIZATION | PHASE_STEP_COMPLETE)) inst->now.phase = PHASE_ERROR;
    return fmi2Error;
}

static double current_time(const Instance *inst) {
    return inst->now.start_time + (double)inst->now.step_count * inst->now.step_size;
}

static void set_start_values(Instance *inst) {
    size_t i;
    for (i = 0; i < inst->builder.n_variables; i++) inst->now.values[i] = inst->builder.variables[i].start;
    memset(inst->now.internal, 0, inst->builder.n_internal * sizeof(double));
    inst->now.start_time = 0.0;
    inst->now.step_size = 0.0;
    inst->now.step_count = 0;
    inst->now.outputs_valid = 0;
}


static UnitState unit_state(Instance *inst) {
    UnitState s;
    s.values = inst->now.values;
    s.internal = inst->now.internal;
    s.time = current_time(inst);
    return s;
}

/* ---- finite values: every Real output after each computation, the internal state after each change --- */

/* 0 if every Real output is finite; else -1 with the first one that is not named (by `function`, at
   the current time). The outputs are computed from finite inputs and parameters (fmi2SetReal refuses
   others), so a non-finite one is the unit's arithmetic overflowing: a refusal, never fmi2OK. */
static int check_outputs(Instance *inst, const char *function) {
    size_t i;
    for (i = 0; i < inst->n_real_outputs; i++) {
        const size_t vr = inst->real_outputs[i];
        const double x = inst->now.values[vr];
        if (!isfinite(x)) {
            log_error(&inst->log, "%s: %s = %g at t = %.10g s: the output is not finite (the inputs or parameters "
                      "overflow the unit's arithmetic)", function, inst->builder.variables[vr].name, x,
                      current_time(inst));
            return -1;
        }
    }
    return 0;
}

/* 0 if the unit's internal state (what its next step and outputs use) is finite; else -1, naming the
   first value that is not and what made it: the step from t by h, or (h = 0) the initialization at t. */
static int check_internal(Instance *inst, const char *function, double t, double h) {
    size_t i;
    for (i = 0; i < inst->builder.n_internal; i++) {
        const double x = inst->now.internal[i];
        if (!isfinite(x)) {
            char name[96];
            internal_value_name(&inst->builder, i, name, sizeof name);
            if (h > 0.0)
                log_error(&inst->log, "%s: %s = %g after the step from t = %.10g s by %.10g s: the unit's state is "
                          "not finite", function, name, x, t, h);
            else
                log_error(&inst->log, "%s: %s = %g at t = %.10g s after initialization: the unit's state is not "
                          "finite", function, name, x, t);
            return -1;
        }
    }
    return 0;
}

static int initialize_unit(Instance *inst, const char *function);

static int ensure_outputs(Instance *inst, const char *function) {
    UnitState s = unit_state(inst);
    /* Outputs asked for in initialization mode (masters that iterate connections there) must
       already reflect the parameters: q = q0 before exitInitializationMode. */
    if (inst->now.phase == PHASE_INITIALIZATION && inst->now.needs_initialize) {
        if (initialize_unit(inst, function) != 0) return -1;
        inst->now.needs_initialize = 0;
    }
    if (inst->now.outputs_valid) return 0;
    if (unit_api.compute_outputs(inst->unit, &s, &inst->log) != 0) return -1;
    if (check_outputs(inst, function) != 0) return -1;
    inst->now.outputs_valid = 1;
    return 0;
}

static const Variable *lookup(Instance *inst, const char *function, fmi2ValueReference vr, VarType type) {
    const Variable *v;
    if (vr >= inst->builder.n_variables) {
        log_error(&inst->log, "%s: unknown value reference %u (this unit has %zu variables)", function, vr,
                  inst->builder.n_variables);
        return NULL;
    }
    v = &inst->builder.variables[vr];
    if (v->type != type) {
        log_error(&inst->log, "%s: variable '%s' (value reference %u) is a %s", function, v->name, vr,
                  v->type == VAR_REAL ? "Real" : "Integer");
        return NULL;
    }
    return v;
}

static int check_arrays(Instance *inst, const char *function, const void *vr, size_t nvr, const void *value) {
    if (nvr > 0 && (!vr || !value)) {
        log_error(&inst->log, "%s: %s is NULL with nvr = %zu", function, !vr ? "vr[]" : "value[]", nvr);
        return 0;
    }
    return 1;
}

static int settable(Instance *inst, const char *function, const Variable *v, double value) {
    int phase = inst->now.phase;
    if (v->causality == CAUSALITY_OUTPUT) {
        log_error(&inst->log, "%s: '%s' is an output and cannot be set", function, v->name);
        return 0;
    }
    if (v->causality == CAUSALITY_PARAMETER && v->variability == VARIABILITY_FIXED &&
        !(phase & (PHASE_INSTANTIATED | PHASE_INITIALIZATION))) {
        log_error(&inst->log, "%s: parameter '%s' is fixed and cannot be changed after initialization", function,
                  v->name);
        return 0;
    }
    if (!isfinite(value)) {
        log_error(&inst->log, "%s: the value of '%s' is not finite (%g) at t = %.10g s", function, v->name, value,
                  current_time(inst));
        return 0;
    }
    if (value < v->min || value > v->max) {
        log_error(&inst->log, "%s: '%s' = %.17g is outside its range [%g, %g] at t = %.10g s", function, v->name,
                  value, v->min, v->max, current_time(inst));
        return 0;
    }
    return 1;
}

/* ---- inquire, instantiate, free ------------------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }


fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *inst;
    char resource_dir[4096];
    size_t i;
    (void)visible;

    /* All memory comes from calloc/free (canNotUseMemoryManagementFunctions="true"): the callbacks
       may be NULL but for the logger. */
    if (!functions) return NULL;
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    snprintf(inst->instance_name, sizeof inst->instance_name, "%s", instanceName ? instanceName : "");
    inst->log.callback = functions->logger;
    inst->log.environment = functions->componentEnvironment;
    inst->log.instance_name = inst->instance_name;
    /* warnings (a limit hit, a doubtful parameter) are sent even without debug logging: a user must
       see them; fmi2SetDebugLogging can still turn them off */
    inst->log.categories = LOG_CATEGORY_WARNING | (loggingOn ? LOG_CATEGORY_ERROR | LOG_CATEGORY_EVENTS : 0);
    inst->log.last_error = inst->last_error;
    inst->log.last_error_size = sizeof inst->last_error;
    inst->now.phase = PHASE_INSTANTIATED;

    if (!instanceName || !*instanceName) {
        log_error(&inst->log, "fmi2Instantiate: instanceName is NULL or empty");
        goto fail;
    }
    if (fmuType != fmi2CoSimulation) {
        log_error(&inst->log, "fmi2Instantiate: unit '%s' supports only fmi2CoSimulation", unit_api.identifier);
        goto fail;
    }
    if (!fmuGUID) {
        log_error(&inst->log, "fmi2Instantiate: fmuGUID is NULL");
        goto fail;
    }
    if (resource_uri_to_path(fmuResourceLocation, resource_dir, sizeof resource_dir, &inst->log) != 0) goto fail;
    if (!(inst->unit = unit_load(&inst->builder, resource_dir, fmuGUID, &inst->log))) goto fail;
    /* the GUID matched the data file's: it and the identifier mark this unit's FMU states */
    snprintf(inst->guid, sizeof inst->guid, "%s", fmuGUID);
    inst->owner = fnv1a64(fnv1a64(FNV_OFFSET, unit_api.identifier, strlen(unit_api.identifier) + 1), inst->guid,
                          strlen(inst->guid));
    inst->now.values = (double *)calloc(inst->builder.n_variables + 1, sizeof(double));
    inst->now.internal = (double *)calloc(inst->builder.n_internal + 1, sizeof(double));
    inst->real_outputs = (size_t *)calloc(inst->builder.n_variables + 1, sizeof(size_t));
    if (!inst->now.values || !inst->now.internal || !inst->real_outputs) {
        log_error(&inst->log, "fmi2Instantiate: out of memory");
        goto fail;
    }
    for (i = 0; i < inst->builder.n_variables; i++)
        if (inst->builder.variables[i].type == VAR_REAL && inst->builder.variables[i].causality == CAUSALITY_OUTPUT)
            inst->real_outputs[inst->n_real_outputs++] = i;
    set_start_values(inst);
    log_event(&inst->log, "instantiated unit '%s' from '%s': %zu variables, %zu internal states",
              unit_api.identifier, resource_dir, inst->builder.n_variables, inst->builder.n_internal);
    return inst;
fail:
    fmi2FreeInstance(inst);
    return NULL;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst) return;
    if (inst->unit) unit_api.unload(inst->unit);
    unit_builder_free(&inst->builder);
    free(inst->now.values);
    free(inst->now.internal);
    free(inst->real_outputs);
    free(inst);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Instance *inst = (Instance *)c;
    size_t i, k;
    if (!instance_allowed(inst, "fmi2SetDebugLogging", ANY_PHASE)) return fmi2Error;
    if (nCategories > 0 && !categories) {
        log_error(&inst->log, "fmi2SetDebugLogging: categories is NULL with nCategories = %zu", nCategories);
        return fmi2Error;
    }
    if (!loggingOn) {
        inst->log.categories = 0;
        return fmi2OK;
    }
    if (nCategories == 0) {
        inst->log.categories = LOG_CATEGORY_ALL;
        return fmi2OK;
    }
    inst->log.categories = 0;
    for (i = 0; i < nCategories; i++) {
        int known = 0;
        for (k = 0; k < sizeof log_category_names / sizeof *log_category_names; k++)
            if (categories[i] && strcmp(categories[i], log_category_names[k]) == 0) {
                inst->log.categories |= 1u << k;
                known = 1;
            }
        if (!known) {
            log_error(&inst->log, "fmi2SetDebugLogging: unknown log category '%s'",
                      categories[i] ? categories[i] : "(null)");
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* ---- initialization, termination, reset ----------------------------------------------------------------- */

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Instance *inst = (Instance *)c;
    (void)toleranceDefined;
    (void)tolerance;
    if (!instance_allowed(inst, "fmi2SetupExperiment", PHASE_INSTANTIATED)) return fmi2Error;
    if (!isfinite(startTime) || (stopTimeDefined && (!isfinite(stopTime) || stopTime < startTime))) {
        log_error(&inst->log, "fmi2SetupExperiment: invalid times startTime = %g, stopTime = %g", startTime,
                  stopTime);
        return fmi2Error;
    }
    inst->now.start_time = startTime;
    inst->stop_time = stopTime;
    inst->stop_time_defined = stopTimeDefined;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2EnterInitializationMode", PHASE_INSTANTIATED)) return fmi2Error;
    inst->now.phase = PHASE_INITIALIZATION;
    inst->now.needs_initialize = 1;
    return fmi2OK;
}

static int initialize_unit(Instance *inst, const char *function) {
    UnitState s = unit_state(inst);
    inst->now.outputs_valid = 0;
    if (unit_api.initialize(inst->unit, &s, &inst->log) != 0) return -1;
    return check_internal(inst, function, current_time(inst), 0.0);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    const char *function = "fmi2ExitInitializationMode";
    if (!instance_allowed(inst, function, PHASE_INITIALIZATION)) return fmi2Error;
    /* initialized once, here unless already done for outputs asked for since the last change
       (ensure_outputs): initializing again would only repeat it */
    if (inst->now.needs_initialize && initialize_unit(inst, function) != 0) return fail(inst);
    inst->now.needs_initialize = 0;
    if (ensure_outputs(inst, function) != 0) return fail(inst);
    inst->now.phase = PHASE_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2Terminate", PHASE_STEP_COMPLETE | PHASE_STEP_FAILED)) return fmi2Error;
    /* "the final values of all variables can be inquired": outputs at the last communication point */
    if (inst->now.phase == PHASE_STEP_COMPLETE && ensure_outputs(inst, "fmi2Terminate") != 0) return fail(inst);
    inst->now.phase = PHASE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2Reset", ANY_PHASE & ~PHASE_FATAL)) return fmi2Error;
    set_start_values(inst);
    inst->now.phase = PHASE_INSTANTIATED;
    return fmi2OK;
}

/* ---- get and set ---------------------------------------------------------------------------------------- */

/* Outputs are computed on demand (direct feedthrough) during initialization and after a step. */
static fmi2Status get_values(Instance *inst, const char *function, const fmi2ValueReference vr[], size_t nvr,
                             VarType type, fmi2Real *reals, fmi2Integer *integers) {
    size_t i;
    if (!instance_allowed(inst, function, PHASES_GET)) return fmi2Error;
    if (!check_arrays(inst, function, vr, nvr, type == VAR_REAL ? (void *)reals : (void *)integers))
        return fail(inst);
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, function, vr[i], type);
        if (!v) return fail(inst);
        if (v->causality == CAUSALITY_OUTPUT && (inst->now.phase & (PHASE_INITIALIZATION | PHASE_STEP_COMPLETE)) &&
            ensure_outputs(inst, function) != 0)
            return fail(inst);
        /* in the error state the values may be those a failed computation left: never returned as fmi2OK */
        if (!isfinite(inst->now.values[vr[i]])) {
            log_error(&inst->log, "%s: %s = %g at t = %.10g s is not finite (the instance is in state '%s')",
                      function, v->name, inst->now.values[vr[i]], current_time(inst), phase_name(inst->now.phase));
            return fail(inst);
        }
        if (type == VAR_REAL)
            reals[i] = inst->now.values[vr[i]];
        else
            integers[i] = (fmi2Integer)inst->now.values[vr[i]];
    }
    return fmi2OK;
}

static fmi2Status set_values(Instance *inst, const char *function, const fmi2ValueReference vr[], size_t nvr,
                             VarType type, const fmi2Real *reals, const fmi2Integer *integers) {
    size_t i;
    if (!instance_allowed(inst, function, PHASES_SET)) return fmi2Error;
    if (!check_arrays(inst, function, vr, nvr, type == VAR_REAL ? (const void *)reals : (const void *)integers))
        return fail(inst);
    /* Check all first, so that a rejected call changes nothing. */
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, function, vr[i], type);
        double value = type == VAR_REAL ? reals[i] : (double)integers[i];
        if (!v || !settable(inst, function, v, value)) return fail(inst);
    }
    for (i = 0; i < nvr; i++) inst->now.values[vr[i]] = type == VAR_REAL ? reals[i] : (double)integers[i];
    if (nvr > 0) inst->now.outputs_valid = 0;
    if (nvr > 0 && (inst->now.phase & (PHASE_INSTANTIATED | PHASE_INITIALIZATION))) inst->now.needs_initialize = 1;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return get_values((Instance *)c, "fmi2GetReal", vr, nvr, VAR_REAL, value, NULL);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    return get_values((Instance *)c, "fmi2GetInteger", vr, nvr, VAR_INTEGER, NULL, value);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    return set_values((Instance *)c, "fmi2SetReal", vr, nvr, VAR_REAL, value, NULL);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    return set_values((Instance *)c, "fmi2SetInteger", vr, nvr, VAR_INTEGER, NULL, value);
}

/* No Boolean or String variables exist in these units: any reference is unknown (or the call is empty). */
static fmi2Status no_variables_of_type(Instance *inst, const char *function, int phases,
                                       const fmi2ValueReference vr[], size_t nvr) {
    if (!instance_allowed(inst, function, phases)) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    if (!vr) {
        log_error(&inst->log, "%s: vr[] is NULL with nvr = %zu", function, nvr);
        return fail(inst);
    }
    log_error(&inst->log, "%s: value reference %u is not a variable of this type (unit '%s' has none)", function,
              vr[0], unit_api.identifier);
    return fail(inst);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    (void)value;
    return no_variables_of_type((Instance *)c, "fmi2GetBoolean", PHASES_GET, vr, nvr);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)value;
    return no_variables_of_type((Instance *)c, "fmi2GetString", PHASES_GET, vr, nvr);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    (void)value;
    return no_variables_of_type((Instance *)c, "fmi2SetBoolean", PHASES_SET, vr, nvr);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)value;
    return no_variables_of_type((Instance *)c, "fmi2SetString", PHASES_SET, vr, nvr);
}

/* ---- not provided --------------------------------------------------------------------------------------- */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    Instance *inst = (Instance *)c;
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    if (!instance_allowed(inst, "fmi2GetDirectionalDerivative", ANY_PHASE)) return fmi2Error;
    log_error(&inst->log, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative=false)");
    return fmi2Error;
}

/* ---- stepping ------------------------------------------------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    (void)vr, (void)nvr, (void)order, (void)value;
    if (!instance_allowed(inst, "fmi2SetRealInputDerivatives", ANY_PHASE)) return fmi2Error;
    log_error(&inst->log, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    (void)vr, (void)nvr, (void)order, (void)value;
    if (!instance_allowed(inst, "fmi2GetRealOutputDerivatives", ANY_PHASE)) return fmi2Error;
    log_error(&inst->log, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=0)");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *inst = (Instance *)c;
    UnitState s;
    double t, tolerance;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!instance_allowed(inst, "fmi2DoStep", PHASE_STEP_COMPLETE)) return fmi2Error;
    t = current_time(inst);
    if (!isfinite(communicationStepSize) || communicationStepSize <= 0.0) {
        log_error(&inst->log, "fmi2DoStep: communicationStepSize = %g at t = %.10g s must be positive and finite",
                  communicationStepSize, t);
        return fail(inst);
    }
    /* a step that does not move the time (below its resolution) or moves it past the largest double */
    if (!(t + communicationStepSize > t) || !isfinite(t + communicationStepSize)) {
        log_error(&inst->log, "fmi2DoStep: communicationStepSize = %g at t = %.10g s %s", communicationStepSize, t,
                  isfinite(t + communicationStepSize) ? "does not advance the time (below its resolution)"
                                                      : "takes the time past the largest number");
        return fail(inst);
    }
    /* Masters accumulate time in floating point: accept round-off up to a thousandth of a step. */
    tolerance = 1e-3 * (inst->now.step_size > 0.0 ? inst->now.step_size : communicationStepSize);
    if (!isfinite(currentCommunicationPoint) || fabs(currentCommunicationPoint - t) > tolerance) {
        log_error(&inst->log, "fmi2DoStep: currentCommunicationPoint = %.17g but the unit is at t = %.17g",
                  currentCommunicationPoint, t);
        return fail(inst);
    }
    if (inst->stop_time_defined && t + communicationStepSize > inst->stop_time + tolerance) {
        log_error(&inst->log, "fmi2DoStep: a step to t = %.17g passes the stopTime %.17g of fmi2SetupExperiment",
                  t + communicationStepSize, inst->stop_time);
        return fail(inst);
    }
    if (ensure_outputs(inst, "fmi2DoStep") != 0) return fail(inst);
    s = unit_state(inst);
    if (unit_api.do_step(inst->unit, &s, communicationStepSize, &inst->log) != 0) return fail(inst);
    if (check_internal(inst, "fmi2DoStep", t, communicationStepSize) != 0) return fail(inst);
    /* Keep time as a step count; a new step size starts a new count at the current time. A step
       within 1e-9 relative of the current one is the same step (masters that keep time in integer
       nanoseconds send step sizes that jitter by ~1e-13). */
    if (!(fabs(communicationStepSize - inst->now.step_size) <= 1e-9 * inst->now.step_size)) {
        inst->now.start_time = t;
        inst->now.step_count = 0;
        inst->now.step_size = communicationStepSize;
    }
    inst->now.step_count++;
    inst->now.outputs_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2CancelStep", ANY_PHASE)) return fmi2Error;
    log_error(&inst->log, "fmi2CancelStep: no asynchronous step is pending (steps are synchronous)");
    return fmi2Error;
}

/* ---- status --------------------------------------------------------------------------------------------- */

#define PHASES_STATUS (PHASE_STEP_COMPLETE | PHASE_STEP_FAILED | PHASE_TERMINATED | PHASE_ERROR)

static fmi2Status unknown_status(Instance *inst, const char *function, fmi2StatusKind s) {
    log_error(&inst->log, "%s: status kind %d is not available from this function", function, (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2GetStatus", PHASES_STATUS)) return fmi2Error;
    if (!value) {
        log_error(&inst->log, "fmi2GetStatus: value is NULL");
        return fmi2Error;
    }
    if (s != fmi2DoStepStatus) return unknown_status(inst, "fmi2GetStatus", s);
    *value = inst->now.phase == PHASE_ERROR ? fmi2Error : fmi2OK; /* steps never pend */
    return fmi2OK;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2GetRealStatus", PHASES_STATUS)) return fmi2Error;
    if (!value) {
        log_error(&inst->log, "fmi2GetRealStatus: value is NULL");
        return fmi2Error;
    }
    if (s != fmi2LastSuccessfulTime) return unknown_status(inst, "fmi2GetRealStatus", s);
    *value = current_time(inst);
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    Instance *inst = (Instance *)c;
    (void)value;
    if (!instance_allowed(inst, "fmi2GetIntegerStatus", PHASES_STATUS)) return fmi2Error;
    return unknown_status(inst, "fmi2GetIntegerStatus", s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2GetBooleanStatus", PHASES_STATUS)) return fmi2Error;
    if (!value) {
        log_error(&inst->log, "fmi2GetBooleanStatus: value is NULL");
        return fmi2Error;
    }
    if (s != fmi2Terminated) return unknown_status(inst, "fmi2GetBooleanStatus", s);
    *value = fmi2False; /* the units never ask to end the simulation */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2GetStringStatus", PHASES_STATUS)) return fmi2Error;
    if (!value) {
        log_error(&inst->log, "fmi2GetStringStatus: value is NULL");
        return fmi2Error;
    }
    if (s != fmi2PendingStatus) return unknown_status(inst, "fmi2GetStringStatus", s);
    *value = "no step is pending";
    return fmi2OK;
}
