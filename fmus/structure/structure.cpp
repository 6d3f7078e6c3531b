// structure.fmu: the modal structure M q'' + C q' + K q = P f + Bc u as an exact discrete state space.
//
// Inputs f[i] (total generalized force), outputs q[i], qdot[i], parameters q0[i], qdot0[i] (initial
// state) and hold (1 = zoh, the paper's; 2 = foh, the force extrapolated along the line through
// f(k-1) and f(k)). Internal state: x_s = [q; qdot], the previous force, the previous step length and
// whether they exist (at the first step, or after a reset, there is no history and the first-order
// hold falls back to a constant force). The step size may change between steps: the unit
// re-discretizes (and logs it), and the extrapolation uses the previous step's real length.
//
// Commanded coordinates (a control surface and its actuator, nc >= 1): P removes the force from their
// rows, and the command inputs delta_cmd[j] drive them through Bc, held constant over a step (the
// output of a digital controller). Each actuator has a stroke limit (the command is clipped to it, and
// so is the position, at a hard stop) and a rate limit (the rate is clipped at communication points);
// a hit is logged the first time and counted in the outputs stroke_limit_steps and rate_limit_steps.
//
// The model and its step are modal_structure.hpp's, which aeroelastic.fmu shares.
#include <cmath>
#include <cstring>
#include <memory>

#include "modal_structure.hpp"
#include "unit.h"
#include "unit_data.hpp"

namespace {

struct Structure {
    aeroarma::ModalStructure model{"structure"};
    int vr_f = 0, vr_q = 0, vr_q0 = 0, vr_hold = 0;  // q then qdot, q0 then qdot0
    int vr_command = 0, vr_counters = 0;  // with actuators: delta_cmd, stroke_limit_steps and rate_limit_steps
};

void* load(UnitBuilder* b, const DataFile* data, const Logger* log) {
    return aeroarma::guarded_load("structure", log, [&]() -> void* {
        auto self = std::make_unique<Structure>();
        auto& model = self->model;
        if (!model.read(data, log)) return nullptr;
        self->vr_f = unit_add_real_array(b, "f", model.n, CAUSALITY_INPUT, VARIABILITY_CONTINUOUS, 0.0, -HUGE_VAL,
                                         HUGE_VAL);
        if (self->vr_f < 0 || model.declare_state(b, self->vr_q) != 0 ||
            model.declare_parameters(b, self->vr_q0, self->vr_hold) != 0 ||
            model.declare_actuators(b, self->vr_command, self->vr_counters) != 0)
            return nullptr;
        unit_set_internal_size(b, model.internal_size());
        if (model.name_internal(b, 0) != 0) return nullptr;
        return self.release();
    });
}

void unload(void* self) { delete static_cast<Structure*>(self); }

int initialize(void* p, UnitState* s, const Logger* log) {
    auto* self = static_cast<Structure*>(p);
    if (self->model.initialize(s->internal, s->values + self->vr_q0, log) != 0) return -1;
    log_event(log, "structure: %d modes (%d commanded), hold %s", self->model.n, self->model.nc,
              s->values[self->vr_hold] == 1 ? "zoh" : "foh");
    return 0;
}

int compute_outputs(void* p, UnitState* s, const Logger*) {
    auto* self = static_cast<Structure*>(p);
    const auto& model = self->model;
    std::memcpy(s->values + self->vr_q, model.state(s->internal), 2 * model.n * sizeof(double));  // q then qdot
    model.counters(s->internal, s->values, self->vr_counters);
    return 0;
}

int do_step(void* p, UnitState* s, double h, const Logger* log) {
    auto* self = static_cast<Structure*>(p);
    const double* command = self->model.nc > 0 ? s->values + self->vr_command : nullptr;
    return self->model.step(s->internal, s->values + self->vr_f, command, s->values[self->vr_hold] == 2, s->time, h,
                            log);
}

int depends(const void*, int, int) { return 0; }  // q, qdot are states: no direct feedthrough

}  // namespace

extern "C" const UnitApi unit_api = {"structure", load, unload, initialize, compute_outputs, do_step, depends};
