/* fmu_state.c: the FMU state of the generic FMI 2.0 Co-Simulation layer.
 *
 * An FMU state is a Snapshot (instance.h): the instance's two flat arrays (variable values by value
 * reference, the unit's internal state) and its time keeping and call-sequence state, copied by
 * value. A serialized state holds no pointers, so it restores into a fresh instance or process; it
 * is untrusted input when it comes back, and every field is checked.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "instance.h"

/* ---- FMU state: a deep copy by value -------------------------------------------------------------------- */

static Snapshot *new_snapshot(Instance *inst) {
    Snapshot *s = (Snapshot *)calloc(1, sizeof *s);
    if (!s) return NULL;
    s->values = (double *)calloc(inst->builder.n_variables + 1, sizeof(double));
    s->internal = (double *)calloc(inst->builder.n_internal + 1, sizeof(double));
    if (!s->values || !s->internal) {
        free(s->values);
        free(s->internal);
        free(s);
        return NULL;
    }
    return s;
}

static void copy_snapshot(Instance *inst, Snapshot *to, const Snapshot *from) {
    double *values = to->values, *internal = to->internal;
    memcpy(values, from->values, inst->builder.n_variables * sizeof(double));
    memcpy(internal, from->internal, inst->builder.n_internal * sizeof(double));
    *to = *from;
    to->values = values;
    to->internal = internal;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *inst = (Instance *)c;
    Snapshot *s;
    if (!instance_allowed(inst, "fmi2GetFMUstate", PHASES_STATE)) return fmi2Error;
    if (!FMUstate) {
        log_error(&inst->log, "fmi2GetFMUstate: FMUstate is NULL");
        return fmi2Error;
    }
    s = (Snapshot *)*FMUstate;
    if (!s && !(s = new_snapshot(inst))) {
        log_error(&inst->log, "fmi2GetFMUstate: out of memory");
        return fmi2Error;
    }
    copy_snapshot(inst, s, &inst->now);
    *FMUstate = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2SetFMUstate", PHASES_STATE)) return fmi2Error;
    if (!FMUstate) {
        log_error(&inst->log, "fmi2SetFMUstate: FMUstate is NULL");
        return fmi2Error;
    }
    copy_snapshot(inst, &inst->now, (const Snapshot *)FMUstate);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *inst = (Instance *)c;
    Snapshot *s;
    if (!instance_allowed(inst, "fmi2FreeFMUstate", ANY_PHASE)) return fmi2Error;
    if (!FMUstate) {
        log_error(&inst->log, "fmi2FreeFMUstate: FMUstate is NULL");
        return fmi2Error;
    }
    if ((s = (Snapshot *)*FMUstate) != NULL) {
        free(s->values);
        free(s->internal);
        free(s);
    }
    *FMUstate = NULL;
    return fmi2OK;
}

/* ---- serialization -------------------------------------------------------------------------------------- */

static const uint32_t STATE_MAGIC = 0x41454153u; /* "AEAS" */
static const uint32_t STATE_VERSION = 1;

/* Serialized layout: magic, version, identifier[16], n_values, n_internal (uint64), step_count (int64),
   start_time, step_size (double), outputs_valid, needs_initialize, phase (int32), then values and internal. */
typedef struct {
    uint32_t magic, version;
    char identifier[16];
    uint64_t n_values, n_internal;
    int64_t step_count;
    double start_time, step_size;
    int32_t outputs_valid, needs_initialize, phase;
} StateHeader;

/* A deserialized state is untrusted input: every field and value must be one this unit can be in. */
static int valid_snapshot(Instance *inst, const Snapshot *s) {
    const int phases = PHASE_INSTANTIATED | PHASE_INITIALIZATION | PHASE_STEP_COMPLETE | PHASE_STEP_FAILED |
                       PHASE_TERMINATED | PHASE_ERROR;
    size_t i;
    if (!(s->phase & phases) || (s->phase & (s->phase - 1)) || (s->outputs_valid & ~1) ||
        (s->needs_initialize & ~1) || s->step_count < 0 || !isfinite(s->start_time) || !isfinite(s->step_size) ||
        s->step_size < 0.0) {
        log_error(&inst->log, "fmi2DeSerializeFMUstate: corrupt state header (phase %d, step count %lld, step %g)",
                  s->phase, (long long)s->step_count, s->step_size);
        return 0;
    }
    for (i = 0; i < inst->builder.n_variables; i++) {
        const Variable *v = &inst->builder.variables[i];
        double x = s->values[i];
        if (!isfinite(x) || (v->causality != CAUSALITY_OUTPUT && (x < v->min || x > v->max))) {
            log_error(&inst->log, "fmi2DeSerializeFMUstate: corrupt state: '%s' = %g", v->name, x);
            return 0;
        }
    }
    for (i = 0; i < inst->builder.n_internal; i++)
        if (!isfinite(s->internal[i])) {
            log_error(&inst->log, "fmi2DeSerializeFMUstate: corrupt state: internal value %zu = %g", i,
                      s->internal[i]);
            return 0;
        }
    return 1;
}

static size_t serialized_size(const Instance *inst) {
    return sizeof(StateHeader) + (inst->builder.n_variables + inst->builder.n_internal) * sizeof(double);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    Instance *inst = (Instance *)c;
    if (!instance_allowed(inst, "fmi2SerializedFMUstateSize", ANY_PHASE)) return fmi2Error;
    if (!FMUstate || !size) {
        log_error(&inst->log, "fmi2SerializedFMUstateSize: %s is NULL", !FMUstate ? "FMUstate" : "size");
        return fmi2Error;
    }
    *size = serialized_size(inst);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    Instance *inst = (Instance *)c;
    const Snapshot *s = (const Snapshot *)FMUstate;
    StateHeader h;
    char *out = (char *)serializedState;
    if (!instance_allowed(inst, "fmi2SerializeFMUstate", ANY_PHASE)) return fmi2Error;
    if (!s || !serializedState) {
        log_error(&inst->log, "fmi2SerializeFMUstate: %s is NULL", !s ? "FMUstate" : "serializedState");
        return fmi2Error;
    }
    if (size < serialized_size(inst)) {
        log_error(&inst->log, "fmi2SerializeFMUstate: buffer of %zu bytes, %zu needed", size, serialized_size(inst));
        return fmi2Error;
    }
    memset(&h, 0, sizeof h);
    h.magic = STATE_MAGIC;
    h.version = STATE_VERSION;
    snprintf(h.identifier, sizeof h.identifier, "%s", unit_api.identifier);
    h.n_values = inst->builder.n_variables;
    h.n_internal = inst->builder.n_internal;
    h.step_count = s->step_count;
    h.start_time = s->start_time;
    h.step_size = s->step_size;
    h.outputs_valid = s->outputs_valid;
    h.needs_initialize = s->needs_initialize;
    h.phase = s->phase;
    memcpy(out, &h, sizeof h);
    memcpy(out + sizeof h, s->values, h.n_values * sizeof(double));
    memcpy(out + sizeof h + h.n_values * sizeof(double), s->internal, h.n_internal * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Instance *inst = (Instance *)c;
    const char *in = (const char *)serializedState;
    StateHeader h;
    Snapshot *s;
    if (!instance_allowed(inst, "fmi2DeSerializeFMUstate", ANY_PHASE)) return fmi2Error;
    if (!serializedState || !FMUstate) {
        log_error(&inst->log, "fmi2DeSerializeFMUstate: %s is NULL", !serializedState ? "serializedState" : "FMUstate");
        return fmi2Error;
    }
    if (size < sizeof h) {
        log_error(&inst->log, "fmi2DeSerializeFMUstate: %zu bytes is too short for a state header", size);
        return fmi2Error;
    }
    memcpy(&h, in, sizeof h);
    h.identifier[sizeof h.identifier - 1] = '\0';
    if (h.magic != STATE_MAGIC || h.version != STATE_VERSION || strcmp(h.identifier, unit_api.identifier) != 0) {
        log_error(&inst->log, "fmi2DeSerializeFMUstate: not a serialized state of unit '%s' (format %u)",
                  unit_api.identifier, STATE_VERSION);
        return fmi2Error;
    }
    if (h.n_values != inst->builder.n_variables || h.n_internal != inst->builder.n_internal ||
        size != serialized_size(inst)) {
        log_error(&inst->log,
                  "fmi2DeSerializeFMUstate: the state has %llu variables and %llu internal values in %zu bytes; "
                  "this instance has %zu and %zu (a state of another case?)",
                  (unsigned long long)h.n_values, (unsigned long long)h.n_internal, size, inst->builder.n_variables,
                  inst->builder.n_internal);
        return fmi2Error;
    }
    if (!(s = new_snapshot(inst))) {
        log_error(&inst->log, "fmi2DeSerializeFMUstate: out of memory");
        return fmi2Error;
    }
    memcpy(s->values, in + sizeof h, h.n_values * sizeof(double));
    memcpy(s->internal, in + sizeof h + h.n_values * sizeof(double), h.n_internal * sizeof(double));
    s->step_count = h.step_count;
    s->start_time = h.start_time;
    s->step_size = h.step_size;
    s->outputs_valid = h.outputs_valid;
    s->needs_initialize = h.needs_initialize;
    s->phase = h.phase;
    if (!valid_snapshot(inst, s)) {
        free(s->values);
        free(s->internal);
        free(s);
        return fmi2Error;
    }
    *FMUstate = s; /* an output argument: whatever it held on entry is the caller's */
    return fmi2OK;
}
