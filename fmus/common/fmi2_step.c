/* fmi2_step.c: the FMI 2.0 entry points of the step (FMI 2.0, 4.2.2 and 4.2.3).
 *
 * doStep checks its step against the instance's time (kept as start + step count x step size, with a
 * master's round-off tolerated) and the experiment's stop time, computes the outputs the step starts
 * from, has the unit advance and checks its state; steps are synchronous, so cancelStep has nothing
 * to cancel and the status inquiries report no pending step.
 */
#include <math.h>

#include "fmi2Functions.h"
#include "instance.h"

/* ---- stepping ------------------------------------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *inst = (Instance *)c;
    UnitState s;
    double t, tolerance;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!instance_allowed(inst, "fmi2DoStep", PHASE_STEP_COMPLETE)) return fmi2Error;
    t = instance_time(inst);
    if (!isfinite(communicationStepSize) || communicationStepSize <= 0.0) {
        log_error(&inst->log, "fmi2DoStep: communicationStepSize = %g at t = %.10g s must be positive and finite",
                  communicationStepSize, t);
        return instance_fail(inst);
    }
    /* a step that does not move the time (below its resolution) or moves it past the largest double */
    if (!(t + communicationStepSize > t) || !isfinite(t + communicationStepSize)) {
        log_error(&inst->log, "fmi2DoStep: communicationStepSize = %g at t = %.10g s %s", communicationStepSize, t,
                  isfinite(t + communicationStepSize) ? "does not advance the time (below its resolution)"
                                                      : "takes the time past the largest number");
        return instance_fail(inst);
    }
    /* Masters accumulate time in floating point: accept round-off up to a thousandth of a step. */
    tolerance = 1e-3 * (inst->now.step_size > 0.0 ? inst->now.step_size : communicationStepSize);
    if (!isfinite(currentCommunicationPoint) || fabs(currentCommunicationPoint - t) > tolerance) {
        log_error(&inst->log, "fmi2DoStep: currentCommunicationPoint = %.17g but the unit is at t = %.17g",
                  currentCommunicationPoint, t);
        return instance_fail(inst);
    }
    if (inst->stop_time_defined && t + communicationStepSize > inst->stop_time + tolerance) {
        log_error(&inst->log, "fmi2DoStep: a step to t = %.17g passes the stopTime %.17g of fmi2SetupExperiment",
                  t + communicationStepSize, inst->stop_time);
        return instance_fail(inst);
    }
    if (instance_ensure_outputs(inst, "fmi2DoStep") != 0) return instance_fail(inst);
    s = instance_unit_state(inst);
    if (unit_api.do_step(inst->unit, &s, communicationStepSize, &inst->log) != 0) return instance_fail(inst);
    if (instance_check_internal(inst, "fmi2DoStep", t, communicationStepSize) != 0) return instance_fail(inst);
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
    *value = instance_time(inst);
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
