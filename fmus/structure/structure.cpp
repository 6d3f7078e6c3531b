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
#include <cfloat>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>

#include "modal_discretization.hpp"
#include "unit.h"
#include "unit_data.hpp"

namespace {

using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Structure {
    int n = 0, nc = 0;
    MatrixXd M, C, K, P, Bc;
    Eigen::VectorXi commanded;  // 0-based coordinate driven by command j (for its limits)
    VectorXd stroke, rate_limit;
    int vr_f = 0, vr_q = 0, vr_qdot = 0, vr_q0 = 0, vr_qdot0 = 0, vr_hold = 0;
    int vr_command = 0, vr_stroke_steps = 0, vr_rate_steps = 0;
    aeroarma::ModalDiscretization discrete;  // for the step size in use (derived, not state)
    VectorXd next, slope, command;           // scratch for the update (no allocation per step)
};

// internal layout: [ x_s (2n) | f_prev (n) | h_prev | has_history | stroke steps | rate steps | at a stop before ]
inline double* state_x(UnitState* s) { return s->internal; }
inline double* previous_force(UnitState* s, int n) { return s->internal + 2 * n; }
inline double& previous_step(UnitState* s, int n) { return s->internal[3 * n]; }
inline double& has_history(UnitState* s, int n) { return s->internal[3 * n + 1]; }
inline double& stroke_steps(UnitState* s, int n) { return s->internal[3 * n + 2]; }
inline double& rate_steps(UnitState* s, int n) { return s->internal[3 * n + 3]; }
inline double& stopped_before(UnitState* s, int n) { return s->internal[3 * n + 4]; }

// nc, the command input matrix, which coordinate each command drives, and the actuators' limits
bool read_actuators(Structure* self, const DataFile* data, const Logger* log) {
    long nc;
    if (data_file_integer(data, "nc", 0, self->n, &nc, log) != 0) return false;
    self->nc = (int)nc;
    if (!aeroarma::read_matrix(data, "force_input", self->n, self->n, self->P, log)) return false;
    if (nc == 0) {
        self->Bc.setZero(self->n, 0);
        return true;
    }
    VectorXd commanded;
    if (!aeroarma::read_matrix(data, "command_input", self->n, nc, self->Bc, log) ||
        !aeroarma::read_record(data, "commanded", nc, commanded, log) ||
        !aeroarma::read_record(data, "stroke", nc, self->stroke, log) ||
        !aeroarma::read_record(data, "rate_limit", nc, self->rate_limit, log))
        return false;
    self->commanded.resize(nc);
    for (long j = 0; j < nc; j++) {
        const double c = commanded[j];
        if (!(c >= 1 && c <= self->n && c == std::floor(c))) {
            log_error(log, "data file '%s': commanded[%ld] = %g is not a coordinate 1..%d", data_file_path(data), j + 1,
                      c, self->n);
            return false;
        }
        if (!(self->stroke[j] > 0.0) || !(self->rate_limit[j] > 0.0)) {
            log_error(log, "data file '%s': actuator %ld has stroke %g and rate limit %g; both must be positive",
                      data_file_path(data), j + 1, self->stroke[j], self->rate_limit[j]);
            return false;
        }
        self->commanded[j] = (int)c - 1;
    }
    // each command drives its own coordinate only, and that coordinate takes no force
    for (long j = 0; j < nc; j++) {
        const int c = self->commanded[j];
        for (long k = 0; k < j; k++)
            if (self->commanded[k] == c) {
                log_error(log, "data file '%s': commands %ld and %ld both drive coordinate %d", data_file_path(data),
                          k + 1, j + 1, c + 1);
                return false;
            }
        for (int r = 0; r < self->n; r++) {
            if (r != c && self->Bc(r, j) != 0.0) {
                log_error(log, "data file '%s': command_input column %ld acts on coordinate %d, not only on its "
                          "commanded coordinate %d", data_file_path(data), j + 1, r + 1, c + 1);
                return false;
            }
            if (self->P(c, r) != 0.0) {
                log_error(log, "data file '%s': force_input row %d must be zero: coordinate %d is commanded",
                          data_file_path(data), c + 1, c + 1);
                return false;
            }
        }
    }
    return true;
}

void* load(UnitBuilder* b, const DataFile* data, const Logger* log) {
    return aeroarma::guarded_load("structure", log, [&]() -> void* {
        long n, hold;
        if (data_file_integer(data, "N", 1, 10000, &n, log) != 0 || data_file_integer(data, "hold", 1, 2, &hold, log) != 0)
            return nullptr;
        auto self = std::make_unique<Structure>();
        self->n = (int)n;
        if (!aeroarma::read_square(data, "M", n, self->M, log) || !aeroarma::read_square(data, "C", n, self->C, log) ||
            !aeroarma::read_square(data, "K", n, self->K, log) || !read_actuators(self.get(), data, log))
            return nullptr;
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
        if (self->nc > 0) {
            self->vr_command = unit_add_real_array(b, "delta_cmd", self->nc, CAUSALITY_INPUT, VARIABILITY_CONTINUOUS,
                                                   0.0, -inf, inf);
            self->vr_stroke_steps = unit_add_integer(b, "stroke_limit_steps", CAUSALITY_OUTPUT, VARIABILITY_DISCRETE,
                                                     0, 0, 2147483647, nullptr);
            self->vr_rate_steps = unit_add_integer(b, "rate_limit_steps", CAUSALITY_OUTPUT, VARIABILITY_DISCRETE, 0, 0,
                                                   2147483647, nullptr);
            if (self->vr_command < 0 || self->vr_stroke_steps < 0 || self->vr_rate_steps < 0) return nullptr;
        }
        unit_set_internal_size(b, 3 * (size_t)n + 5);
        const size_t m = (size_t)n;  // the internal layout above, named for the generic layer's checks
        if (unit_name_internal(b, 0, m, "state q") != 0 || unit_name_internal(b, m, m, "state qdot") != 0 ||
            unit_name_internal(b, 2 * m, m, "previous f") != 0 || unit_name_internal(b, 3 * m, 1, "previous step") != 0 ||
            unit_name_internal(b, 3 * m + 1, 4, "history and limit counters") != 0)
            return nullptr;
        self->next.resize(2 * n);
        self->slope.resize(n);
        self->command.resize(self->nc);
        return self.release();
    });
}

void unload(void* self) { delete static_cast<Structure*>(self); }

int initialize(void* p, UnitState* s, const Logger* log) {
    auto* self = static_cast<Structure*>(p);
    const int n = self->n;
    try {  // only to check M now, with a clear message, rather than at the first step
        MatrixXd A, B;
        aeroarma::modal_state_space(self->M, self->C, self->K, A, B);
    } catch (const std::exception& e) {
        log_error(log, "structure: %s", e.what());
        return -1;
    }
    std::memcpy(state_x(s), s->values + self->vr_q0, n * sizeof(double));
    std::memcpy(state_x(s) + n, s->values + self->vr_qdot0, n * sizeof(double));
    std::memset(previous_force(s, n), 0, n * sizeof(double));
    previous_step(s, n) = has_history(s, n) = stroke_steps(s, n) = rate_steps(s, n) = stopped_before(s, n) = 0.0;
    log_event(log, "structure: %d modes (%d commanded), hold %s", n, self->nc,
              s->values[self->vr_hold] == 1 ? "zoh" : "foh");
    return 0;
}

int compute_outputs(void* p, UnitState* s, const Logger*) {
    auto* self = static_cast<Structure*>(p);
    std::memcpy(s->values + self->vr_q, state_x(s), 2 * self->n * sizeof(double));  // q then qdot
    if (self->nc > 0) {
        s->values[self->vr_stroke_steps] = stroke_steps(s, self->n);
        s->values[self->vr_rate_steps] = rate_steps(s, self->n);
    }
    return 0;
}

// The command clipped to each actuator's stroke; counts and (first time) logs a clip.
void clip_command(Structure* self, UnitState* s, const Logger* log, bool& clipped) {
    for (int j = 0; j < self->nc; j++) {
        const double u = s->values[self->vr_command + j], limit = self->stroke[j];
        self->command[j] = std::fmax(-limit, std::fmin(limit, u));
        if (self->command[j] != u) {
            if (stroke_steps(s, self->n) == 0.0)
                log_warning(log, "structure: t = %g s: delta_cmd[%d] = %g is beyond the stroke limit %g: clipped",
                            s->time, j + 1, u, limit);
            clipped = true;
        }
    }
}

// The actuators' position (hard stop) and rate limits on the new state.
void apply_limits(Structure* self, UnitState* s, double h, const Logger* log, bool& stroke_hit) {
    const int n = self->n;
    double* x = state_x(s);
    bool rate_hit = false;
    for (int j = 0; j < self->nc; j++) {
        const int c = self->commanded[j];
        double &position = x[c], &rate = x[n + c];
        if (std::fabs(rate) > self->rate_limit[j]) {
            if (rate_steps(s, n) == 0.0)
                log_warning(log, "structure: t = %g s: actuator %d rate %g is beyond its limit %g: clipped",
                            s->time + h, j + 1, rate, self->rate_limit[j]);
            rate = std::copysign(self->rate_limit[j], rate);
            rate_hit = true;
        }
        if (std::fabs(position) > self->stroke[j]) {
            if (stopped_before(s, n) == 0.0)
                log_warning(log, "structure: t = %g s: actuator %d position %g is at its stop %g", s->time + h, j + 1,
                            position, self->stroke[j]);
            stopped_before(s, n) = 1.0;
            position = std::copysign(self->stroke[j], position);
            if (rate * position > 0.0) rate = 0.0;  // a stop takes no further travel outward
            stroke_hit = true;
        }
    }
    if (rate_hit) rate_steps(s, n) += 1.0;
}

int do_step(void* p, UnitState* s, double h, const Logger* log) {
    auto* self = static_cast<Structure*>(p);
    const int n = self->n;
    // the same step within 1e-9 relative: no re-discretization for a master's round-off
    if (!(std::fabs(self->discrete.dt - h) <= 1e-9 * h)) {
        try {
            // a step over which the fastest mode turns by more than 1/eps (|A|_1 h) has no digit of its
            // phase left: a step of 1e300 s is refused, not discretized into noise
            MatrixXd A, B;
            aeroarma::modal_state_space(self->M, self->C, self->K, A, B);
            const double turn = h * A.cwiseAbs().colwise().sum().maxCoeff();
            if (!(turn <= 1.0 / DBL_EPSILON)) {
                log_error(log, "structure: fmi2DoStep at t = %.10g s: communicationStepSize = %g is too long: the "
                          "modes turn by |A| h = %.3g over it, past the precision of a double (%.3g)", s->time, h,
                          turn, 1.0 / DBL_EPSILON);
                return -1;
            }
            self->discrete = aeroarma::discretize(self->M, self->C, self->K, self->P, self->Bc, h);
        } catch (const std::exception& e) {
            log_error(log, "structure: cannot discretize with step %g: %s", h, e.what());
            return -1;
        }
        const auto& d = self->discrete;
        if (!d.G.allFinite() || !d.H.allFinite() || !d.R.allFinite() || !d.Hu.allFinite()) {
            self->discrete = aeroarma::ModalDiscretization();  // not kept for the next step
            log_error(log, "structure: fmi2DoStep at t = %.10g s: communicationStepSize = %g is too long: the discrete "
                      "state space (the exponential of the modes over the step) is not finite", s->time, h);
            return -1;
        }
        log_event(log, "structure: discretized for step size %.17g", h);
    }
    Map<VectorXd> x(state_x(s), 2 * n), f_prev(previous_force(s, n), n);
    Map<const VectorXd> f(s->values + self->vr_f, n);
    self->next.noalias() = self->discrete.G * x;
    self->next.noalias() += self->discrete.H * f;
    if (s->values[self->vr_hold] == 2 && has_history(s, n) != 0.0) {  // the line through f(k-1) and f(k)
        self->slope = (f - f_prev) / previous_step(s, n);
        self->next.noalias() += self->discrete.R * self->slope;
    }
    bool stroke_hit = false;
    if (self->nc > 0) {
        clip_command(self, s, log, stroke_hit);
        self->next.noalias() += self->discrete.Hu * self->command;
    }
    x = self->next;
    if (self->nc > 0) apply_limits(self, s, h, log, stroke_hit);
    if (stroke_hit) stroke_steps(s, n) += 1.0;
    f_prev = f;
    previous_step(s, n) = h;
    has_history(s, n) = 1.0;
    return 0;
}

int depends(const void*, int, int) { return 0; }  // q, qdot are states: no direct feedthrough

}  // namespace

extern "C" const UnitApi unit_api = {"structure", load, unload, initialize, compute_outputs, do_step, depends};
