// controller.fmu: a generic discrete linear controller, for any law the master designs.
//
//   x(k+1) = A x(k) + B y(k) + E u(k),   u(k) = C x(k) + D y(k)     while enabled, else u(k) = 0
//
// u(k) in the state update is the command for the step's inputs (zero while off), so an observer-based
// law (E = the plant's input matrix) keeps its estimate right while the command is off. (With D != 0
// and y set after u was read, as a Jacobi master does, it is u of the new y.)
// Inputs y[i] (the measurements) and enable (1 on, 0 off); outputs u[j] (the commands, e.g. a flap's
// delta_cmd); parameter switch_on_time [s]: before it the output is 0. The state runs from the first
// step whatever the switch (an estimator keeps tracking, so switching on does not start from a cold
// state). The matrices come from resources/controller.dat and are tied to its step dt.
#include <cmath>
#include <cstring>
#include <memory>

#include <Eigen/Dense>

#include "unit.h"
#include "unit_data.hpp"

namespace {

using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Controller {
    long nx = 0, ny = 0, nu = 0;
    MatrixXd A, B, C, D, E;
    double dt = 0.0;
    int vr_y = 0, vr_u = 0, vr_enable = 0, vr_switch_on = 0;
    VectorXd next;
};

void* load(UnitBuilder* b, const DataFile* data, const Logger* log) {
    return aeroarma::guarded_load("controller", log, [&]() -> void* {
        auto self = std::make_unique<Controller>();
        if (data_file_integer(data, "nx", 0, 100000, &self->nx, log) != 0 ||
            data_file_integer(data, "ny", 1, 100000, &self->ny, log) != 0 ||
            data_file_integer(data, "nu", 1, 100000, &self->nu, log) != 0 ||
            data_file_reals(data, "dt", 1, &self->dt, log) != 0)
            return nullptr;
        // each matrix must have the size the unit's inputs, outputs and state give it
        if (!aeroarma::read_matrix(data, "A", self->nx, self->nx, self->A, log) ||
            !aeroarma::read_matrix(data, "B", self->nx, self->ny, self->B, log) ||
            !aeroarma::read_matrix(data, "C", self->nu, self->nx, self->C, log) ||
            !aeroarma::read_matrix(data, "D", self->nu, self->ny, self->D, log) ||
            !aeroarma::read_matrix(data, "E", self->nx, self->nu, self->E, log))
            return nullptr;
        if (!(self->dt > 0.0)) {
            log_error(log, "data file '%s': dt = %g must be positive", data_file_path(data), self->dt);
            return nullptr;
        }
        const double inf = HUGE_VAL;
        self->vr_y = unit_add_real_array(b, "y", self->ny, CAUSALITY_INPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
        self->vr_u = unit_add_real_array(b, "u", self->nu, CAUSALITY_OUTPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
        self->vr_enable = unit_add_integer(b, "enable", CAUSALITY_INPUT, VARIABILITY_CONTINUOUS, 1, 0, 1, nullptr);
        self->vr_switch_on = unit_add_real(b, "switch_on_time", CAUSALITY_PARAMETER, VARIABILITY_FIXED, 0.0, -inf, inf);
        if (self->vr_y < 0 || self->vr_u < 0 || self->vr_enable < 0 || self->vr_switch_on < 0) return nullptr;
        unit_set_internal_size(b, (size_t)self->nx);
        if (unit_name_internal(b, 0, (size_t)self->nx, "state x") != 0) return nullptr;
        self->next.resize(self->nx);
        return self.release();
    });
}

void unload(void* self) { delete static_cast<Controller*>(self); }

int initialize(void* p, UnitState* s, const Logger* log) {
    auto* self = static_cast<Controller*>(p);
    std::memset(s->internal, 0, self->nx * sizeof(double));
    log_event(log, "controller: %ld states, %ld measurements, %ld commands, on from t = %g s", self->nx, self->ny,
              self->nu, s->values[self->vr_switch_on]);
    return 0;
}

int compute_outputs(void* p, UnitState* s, const Logger*) {
    auto* self = static_cast<Controller*>(p);
    Map<VectorXd> u(s->values + self->vr_u, self->nu);
    // a thousandth of a step early counts as on: the master's time may carry round-off
    const bool on = s->values[self->vr_enable] != 0.0 && s->time >= s->values[self->vr_switch_on] - 1e-3 * self->dt;
    if (!on) {
        u.setZero();
        return 0;
    }
    Map<const VectorXd> x(s->internal, self->nx), y(s->values + self->vr_y, self->ny);
    u.noalias() = self->D * y;
    if (self->nx) u.noalias() += self->C * x;
    return 0;
}

int do_step(void* p, UnitState* s, double h, const Logger* log) {
    auto* self = static_cast<Controller*>(p);
    if (std::fabs(h - self->dt) > 1e-9 * self->dt) {
        log_error(log, "controller: communicationStepSize = %.17g, but the law was designed for dt = %.17g", h,
                  self->dt);
        return -1;
    }
    if (self->nx == 0) return 0;
    Map<VectorXd> x(s->internal, self->nx);
    Map<const VectorXd> y(s->values + self->vr_y, self->ny), u(s->values + self->vr_u, self->nu);
    self->next.noalias() = self->A * x;
    self->next.noalias() += self->B * y;
    self->next.noalias() += self->E * u;
    x = self->next;
    return 0;
}

int depends(const void* p, int output_vr, int input_vr) {
    const auto* self = static_cast<const Controller*>(p);
    if (input_vr == self->vr_enable) return 1;
    if (input_vr < self->vr_y || input_vr >= self->vr_y + self->ny) return 0;
    return self->D(output_vr - self->vr_u, input_vr - self->vr_y) != 0.0;
}

}  // namespace

extern "C" const UnitApi unit_api = {"controller", load, unload, initialize, compute_outputs, do_step, depends};
