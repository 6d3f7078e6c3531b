/* fmi2_cosim.c: the one FMI 2.0 Co-Simulation layer shared by every aeroarma unit: the entry points of
 * an instance's life.
 *
 * Inquiry, instantiate and free, debug logging, the experiment, initialization mode, terminate and
 * reset: the transitions of the CS state machine (FMI 2.0, section 4.2.4) outside the step. The unit
 * behind the layer (unit.h) only loads its data, computes outputs and advances its state. What every
 * entry point does to an instance (the call-sequence check, the error state, time keeping, lazy direct
 * feedthrough) is in instance.c; the other entry points are in fmi2_values.c (get and set),
 * fmi2_step.c (the step and the status) and fmu_state.c (the FMU state), the variable table in
 * variables.c; all share instance.h. Nothing here is global or mutable: any number of instances may
 * live in one process.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "instance.h"
#include "resource_uri.h"

/* The variables' start values, time zero and no step yet: a new instance, or one reset. */
static void set_start_values(Instance *inst) {
    size_t i;
    for (i = 0; i < inst->builder.n_variables; i++) inst->now.values[i] = inst->builder.variables[i].start;
    memset(inst->now.internal, 0, inst->builder.n_internal * sizeof(double));
    inst->now.start_time = 0.0;
    inst->now.step_size = 0.0;
    inst->now.step_count = 0;
    inst->now.outputs_valid = 0;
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

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    const char *function = "fmi2ExitInitializationMode";
    if (!instance_allowed(inst, function, PHASE_INITIALIZATION)) return fmi2Error;
    /* initialized once, here unless already done for outputs asked for since the last change
       (instance_ensure_outputs): initializing again would only repeat it */
    if (inst->now.needs_initialize && instance_initialize_unit(inst, function) != 0) return instance_fail(inst);
    inst->now.needs_initialize = 0;
    if (instance_ensure_outputs(inst, function) != 0) return instance_fail(inst);
    inst->now.phase = PHASE_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2Terminate", PHASE_STEP_COMPLETE | PHASE_STEP_FAILED)) return fmi2Error;
    /* "the final values of all variables can be inquired": outputs at the last communication point */
    if (inst->now.phase == PHASE_STEP_COMPLETE && instance_ensure_outputs(inst, "fmi2Terminate") != 0)
        return instance_fail(inst);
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
