/* fmi2_values.c: the FMI 2.0 entry points that get and set variables (FMI 2.0, 2.1.7 and 4.2.1).
 *
 * Every argument is checked and every value reference looked up against the variable table
 * (variables.c); a set is checked whole before anything changes, and a value is refused unless it is
 * finite and in the variable's range. Outputs are computed on demand (lazy direct feedthrough,
 * instance.c). The units have no Boolean or String variables and provide no derivatives.
 */
#include <math.h>

#include "fmi2Functions.h"
#include "instance.h"

/* ---- argument checks ------------------------------------------------------------------------------------ */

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
                  instance_time(inst));
        return 0;
    }
    if (value < v->min || value > v->max) {
        log_error(&inst->log, "%s: '%s' = %.17g is outside its range [%g, %g] at t = %.10g s", function, v->name,
                  value, v->min, v->max, instance_time(inst));
        return 0;
    }
    return 1;
}

/* ---- get and set ---------------------------------------------------------------------------------------- */

/* Outputs are computed on demand (direct feedthrough) during initialization and after a step. */
static fmi2Status get_values(Instance *inst, const char *function, const fmi2ValueReference vr[], size_t nvr,
                             VarType type, fmi2Real *reals, fmi2Integer *integers) {
    size_t i;
    if (!instance_allowed(inst, function, PHASES_GET)) return fmi2Error;
    if (!check_arrays(inst, function, vr, nvr, type == VAR_REAL ? (void *)reals : (void *)integers))
        return instance_fail(inst);
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, function, vr[i], type);
        if (!v) return instance_fail(inst);
        if (v->causality == CAUSALITY_OUTPUT && (inst->now.phase & (PHASE_INITIALIZATION | PHASE_STEP_COMPLETE)) &&
            instance_ensure_outputs(inst, function) != 0)
            return instance_fail(inst);
        /* in the error state the values may be those a failed computation left: never returned as fmi2OK */
        if (!isfinite(inst->now.values[vr[i]])) {
            log_error(&inst->log, "%s: %s = %g at t = %.10g s is not finite (the instance is in state '%s')",
                      function, v->name, inst->now.values[vr[i]], instance_time(inst), phase_name(inst->now.phase));
            return instance_fail(inst);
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
        return instance_fail(inst);
    /* Check all first, so that a rejected call changes nothing. */
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, function, vr[i], type);
        double value = type == VAR_REAL ? reals[i] : (double)integers[i];
        if (!v || !settable(inst, function, v, value)) return instance_fail(inst);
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
        return instance_fail(inst);
    }
    log_error(&inst->log, "%s: value reference %u is not a variable of this type (unit '%s' has none)", function,
              vr[0], unit_api.identifier);
    return instance_fail(inst);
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

/* ---- derivatives: not provided -------------------------------------------------------------------------- */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    Instance *inst = (Instance *)c;
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    if (!instance_allowed(inst, "fmi2GetDirectionalDerivative", ANY_PHASE)) return fmi2Error;
    log_error(&inst->log, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative=false)");
    return fmi2Error;
}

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
