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
    int vr_f = 0, vr_q = 0, vr_qdot = 0, vr_q0 = 0, vr_qdot0 = 0, vr_hold = 0;
    int vr_command = 0, vr_stroke_steps = 0, vr_rate_steps = 0;
};

void* load(UnitBuilder* b, const DataFile* data, const Logger* log) {
    return aeroarma::guarded_load("structure", log, [&]() -> void* {
        long hold;
        auto self = std::make_unique<Structure>();
        if (!self->model.read(data, log) || data_file_integer(data, "hold", 1, 2, &hold, log) != 0) return nullptr;
        const int n = self->model.n, nc = self->model.nc;
        const double inf = HUGE_VAL;
        self->vr_f = unit_add_real_array(b, "f", n, CAUSALITY_INPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
        self->vr_q = unit_add_real_array(b, "q", n, CAUSALITY_OUTPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
        self->vr_qdot = unit_add_real_array(b, "qdot", n, CAUSALITY_OUTPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
        self->vr_q0 = unit_add_real_array(b, "q0", n, CAUSALITY_PARAMETER, VARIABILITY_FIXED, 0.0, -inf, inf);
        self->vr_qdot0 = unit_add_real_array(b, "qdot0", n, CAUSALITY_PARAMETER, VARIABILITY_FIXED, 0.0, -inf, inf);
        self->vr_hold = unit_add_integer(b, "hold", CAUSALITY_PARAMETER, VARIABILITY_FIXED, (int)hold, 1, 2, "Hold");
        if (self->vr_f < 0 || self->vr_q < 0 || self->vr_qdot < 0 || self->vr_q0 < 0 || self->vr_qdot0 < 0 ||
            self->vr_hold < 0)
            return nullptr;
        if (nc > 0) {
            self->vr_command = unit_add_real_array(b, "delta_cmd", nc, CAUSALITY_INPUT, VARIABILITY_CONTINUOUS, 0.0,
                                                   -inf, inf);
            self->vr_stroke_steps = unit_add_integer(b, "stroke_limit_steps", CAUSALITY_OUTPUT, VARIABILITY_DISCRETE,
                                                     0, 0, 2147483647, nullptr);
            self->vr_rate_steps = unit_add_integer(b, "rate_limit_steps", CAUSALITY_OUTPUT, VARIABILITY_DISCRETE, 0, 0,
                                                   2147483647, nullptr);
            if (self->vr_command < 0 || self->vr_stroke_steps < 0 || self->vr_rate_steps < 0) return nullptr;
        }
        unit_set_internal_size(b, self->model.internal_size());
        if (self->model.name_internal(b, 0) != 0) return nullptr;
        return self.release();
    });
}

void unload(void* self) { delete static_cast<Structure*>(self); }

int initialize(void* p, UnitState* s, const Logger* log) {
    auto* self = static_cast<Structure*>(p);
    if (self->model.check(log) != 0) return -1;
    self->model.initialize(s->internal, s->values + self->vr_q0, s->values + self->vr_qdot0);
    log_event(log, "structure: %d modes (%d commanded), hold %s", self->model.n, self->model.nc,
              s->values[self->vr_hold] == 1 ? "zoh" : "foh");
    return 0;
}

int compute_outputs(void* p, UnitState* s, const Logger*) {
    auto* self = static_cast<Structure*>(p);
    const auto& model = self->model;
    std::memcpy(s->values + self->vr_q, model.state(s->internal), 2 * model.n * sizeof(double));  // q then qdot
    if (model.nc > 0) {
        s->values[self->vr_stroke_steps] = model.stroke_steps(s->internal);
        s->values[self->vr_rate_steps] = model.rate_steps(s->internal);
    }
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
