// modal_structure.cpp: the modal structure's discrete model and actuators (modal_structure.hpp).
#include "modal_structure.hpp"

#include <cfloat>
#include <cmath>
#include <cstring>
#include <exception>

#include "unit_data.hpp"

namespace aeroarma {

using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// the block's layout (modal_structure.hpp)
namespace {
inline double* previous_force(double* b, int n) { return b + 2 * n; }
inline double& previous_step(double* b, int n) { return b[3 * n]; }
inline double& has_history(double* b, int n) { return b[3 * n + 1]; }
inline double& stroke_count(double* b, int n) { return b[3 * n + 2]; }
inline double& rate_count(double* b, int n) { return b[3 * n + 3]; }
inline double& stopped_before(double* b, int n) { return b[3 * n + 4]; }
}  // namespace

bool ModalStructure::read(const DataFile* data, const Logger* log) {
    long count;
    long start;
    if (data_file_integer(data, "N", 1, 10000, &count, log) != 0 ||
        data_file_integer(data, "hold", 1, 2, &start, log) != 0)
        return false;
    n = (int)count;
    hold = (int)start;
    if (!read_square(data, "M", n, M, log) || !read_square(data, "C", n, C, log) ||
        !read_square(data, "K", n, K, log) || !read_actuators(data, log))
        return false;
    next_.resize(2 * n);
    slope_.resize(n);
    command_.resize(nc);
    return true;
}

// nc, the command input matrix, which coordinate each command drives, and the actuators' limits
bool ModalStructure::read_actuators(const DataFile* data, const Logger* log) {
    long count;
    if (data_file_integer(data, "nc", 0, n, &count, log) != 0) return false;
    nc = (int)count;
    if (!read_matrix(data, "force_input", n, n, P, log)) return false;
    if (nc == 0) {
        Bc.setZero(n, 0);
        return true;
    }
    VectorXd drives;
    if (!read_matrix(data, "command_input", n, nc, Bc, log) || !read_record(data, "commanded", nc, drives, log) ||
        !read_record(data, "stroke", nc, stroke, log) || !read_record(data, "rate_limit", nc, rate_limit, log))
        return false;
    commanded.resize(nc);
    for (long j = 0; j < nc; j++) {
        const double c = drives[j];
        if (!(c >= 1 && c <= n && c == std::floor(c))) {
            log_error(log, "data file '%s': commanded[%ld] = %g is not a coordinate 1..%d", data_file_path(data), j + 1,
                      c, n);
            return false;
        }
        if (!(stroke[j] > 0.0) || !(rate_limit[j] > 0.0)) {
            log_error(log, "data file '%s': actuator %ld has stroke %g and rate limit %g; both must be positive",
                      data_file_path(data), j + 1, stroke[j], rate_limit[j]);
            return false;
        }
        commanded[j] = (int)c - 1;
    }
    // each command drives its own coordinate only, and that coordinate takes no force
    for (long j = 0; j < nc; j++) {
        const int c = commanded[j];
        for (long k = 0; k < j; k++)
            if (commanded[k] == c) {
                log_error(log, "data file '%s': commands %ld and %ld both drive coordinate %d", data_file_path(data),
                          k + 1, j + 1, c + 1);
                return false;
            }
        for (int r = 0; r < n; r++) {
            if (r != c && Bc(r, j) != 0.0) {
                log_error(log, "data file '%s': command_input column %ld acts on coordinate %d, not only on its "
                          "commanded coordinate %d", data_file_path(data), j + 1, r + 1, c + 1);
                return false;
            }
            if (P(c, r) != 0.0) {
                log_error(log, "data file '%s': force_input row %d must be zero: coordinate %d is commanded",
                          data_file_path(data), c + 1, c + 1);
                return false;
            }
        }
    }
    return true;
}

int ModalStructure::name_internal(UnitBuilder* b, std::size_t first) const {
    const std::size_t m = (std::size_t)n;
    if (unit_name_internal(b, first, m, "state q") != 0 || unit_name_internal(b, first + m, m, "state qdot") != 0 ||
        unit_name_internal(b, first + 2 * m, m, "previous f") != 0 ||
        unit_name_internal(b, first + 3 * m, 1, "previous step") != 0 ||
        unit_name_internal(b, first + 3 * m + 1, 4, "history and limit counters") != 0)
        return -1;
    return 0;
}

int ModalStructure::declare_state(UnitBuilder* b, int& vr_q) const {
    vr_q = unit_add_real_array(b, "q", n, CAUSALITY_OUTPUT, VARIABILITY_CONTINUOUS, 0.0, -HUGE_VAL, HUGE_VAL);
    const int qdot = unit_add_real_array(b, "qdot", n, CAUSALITY_OUTPUT, VARIABILITY_CONTINUOUS, 0.0, -HUGE_VAL,
                                         HUGE_VAL);
    return vr_q < 0 || qdot != vr_q + n ? -1 : 0;
}

int ModalStructure::declare_parameters(UnitBuilder* b, int& vr_q0, int& vr_hold) const {
    vr_q0 = unit_add_real_array(b, "q0", n, CAUSALITY_PARAMETER, VARIABILITY_FIXED, 0.0, -HUGE_VAL, HUGE_VAL);
    const int qdot0 = unit_add_real_array(b, "qdot0", n, CAUSALITY_PARAMETER, VARIABILITY_FIXED, 0.0, -HUGE_VAL,
                                          HUGE_VAL);
    vr_hold = unit_add_integer(b, "hold", CAUSALITY_PARAMETER, VARIABILITY_FIXED, hold, 1, 2, "Hold");
    return vr_q0 < 0 || qdot0 != vr_q0 + n || vr_hold < 0 ? -1 : 0;
}

int ModalStructure::declare_actuators(UnitBuilder* b, int& vr_command, int& vr_counters) const {
    if (nc == 0) return 0;
    vr_command = unit_add_real_array(b, "delta_cmd", nc, CAUSALITY_INPUT, VARIABILITY_CONTINUOUS, 0.0, -HUGE_VAL,
                                     HUGE_VAL);
    vr_counters = unit_add_integer(b, "stroke_limit_steps", CAUSALITY_OUTPUT, VARIABILITY_DISCRETE, 0, 0, 2147483647,
                                   nullptr);
    const int rate = unit_add_integer(b, "rate_limit_steps", CAUSALITY_OUTPUT, VARIABILITY_DISCRETE, 0, 0, 2147483647,
                                      nullptr);
    return vr_command < 0 || vr_counters < 0 || rate != vr_counters + 1 ? -1 : 0;
}

void ModalStructure::counters(const double* block, double* values, int vr_counters) const {
    if (nc == 0) return;
    values[vr_counters] = block[3 * n + 2];      // stroke steps
    values[vr_counters + 1] = block[3 * n + 3];  // rate steps
}

int ModalStructure::initialize(double* block, const double* q0_qdot0, const Logger* log) const {
    try {  // only to check M now, with a clear message, rather than at the first step
        MatrixXd A, B;
        modal_state_space(M, C, K, A, B);
    } catch (const std::exception& e) {
        log_error(log, "%s: %s", who_, e.what());
        return -1;
    }
    std::memcpy(block, q0_qdot0, 2 * n * sizeof(double));
    std::memset(previous_force(block, n), 0, n * sizeof(double));
    previous_step(block, n) = has_history(block, n) = stroke_count(block, n) = rate_count(block, n) =
        stopped_before(block, n) = 0.0;
    return 0;
}

// The discrete state space for step h, unless the cached one is for the same step within 1e-9
// relative (no re-discretization for a master's round-off).
int ModalStructure::rediscretize(double t, double h, const Logger* log) {
    if (std::fabs(discrete_.dt - h) <= 1e-9 * h) return 0;
    try {
        // a step over which the fastest mode turns by more than 1/eps (|A|_1 h) has no digit of its
        // phase left: a step of 1e300 s is refused, not discretized into noise
        MatrixXd A, B;
        modal_state_space(M, C, K, A, B);
        const double turn = h * A.cwiseAbs().colwise().sum().maxCoeff();
        if (!(turn <= 1.0 / DBL_EPSILON)) {
            log_error(log, "%s: " FMI_NAME_DO_STEP " at t = %.10g s: communicationStepSize = %g is too long: "
                      "the modes turn by |A| h = %.3g over it, past the precision of a double (%.3g)", who_, t, h, turn,
                      1.0 / DBL_EPSILON);
            return -1;
        }
        discrete_ = discretize(M, C, K, P, Bc, h);
    } catch (const std::exception& e) {
        log_error(log, "%s: cannot discretize with step %g: %s", who_, h, e.what());
        return -1;
    }
    const auto& d = discrete_;
    if (!d.G.allFinite() || !d.H.allFinite() || !d.R.allFinite() || !d.Hu.allFinite()) {
        discrete_ = ModalDiscretization();  // not kept for the next step
        log_error(log, "%s: " FMI_NAME_DO_STEP " at t = %.10g s: communicationStepSize = %g is too long: "
                  "the discrete state space (the exponential of the modes over the step) is not finite", who_, t, h);
        return -1;
    }
    log_event(log, "%s: discretized for step size %.17g", who_, h);
    return 0;
}

// The command clipped to each actuator's stroke; counts and (first time) logs a clip.
void ModalStructure::clip_command(double* block, const double* u, double t, const Logger* log, bool& clipped) {
    for (int j = 0; j < nc; j++) {
        const double limit = stroke[j];
        command_[j] = std::fmax(-limit, std::fmin(limit, u[j]));
        if (command_[j] != u[j]) {
            if (stroke_count(block, n) == 0.0)
                log_warning(log, "%s: t = %g s: delta_cmd[%d] = %g is beyond the stroke limit %g: clipped", who_, t,
                            j + 1, u[j], limit);
            clipped = true;
        }
    }
}

// The actuators' position (hard stop) and rate limits on the new state.
void ModalStructure::apply_limits(double* block, double t, double h, const Logger* log, bool& stroke_hit) {
    double* x = block;
    bool rate_hit = false;
    for (int j = 0; j < nc; j++) {
        const int c = commanded[j];
        double &position = x[c], &rate = x[n + c];
        if (std::fabs(rate) > rate_limit[j]) {
            if (rate_count(block, n) == 0.0)
                log_warning(log, "%s: t = %g s: actuator %d rate %g is beyond its limit %g: clipped", who_, t + h,
                            j + 1, rate, rate_limit[j]);
            rate = std::copysign(rate_limit[j], rate);
            rate_hit = true;
        }
        if (std::fabs(position) > stroke[j]) {
            if (stopped_before(block, n) == 0.0)
                log_warning(log, "%s: t = %g s: actuator %d position %g is at its stop %g", who_, t + h, j + 1,
                            position, stroke[j]);
            stopped_before(block, n) = 1.0;
            position = std::copysign(stroke[j], position);
            if (rate * position > 0.0) rate = 0.0;  // a stop takes no further travel outward
            stroke_hit = true;
        }
    }
    if (rate_hit) rate_count(block, n) += 1.0;
}

int ModalStructure::step(double* block, const double* force, const double* u, bool first_order, double t, double h,
                         const Logger* log) {
    if (rediscretize(t, h, log) != 0) return -1;
    Map<VectorXd> x(block, 2 * n), f_prev(previous_force(block, n), n);
    Map<const VectorXd> f(force, n);
    next_.noalias() = discrete_.G * x;
    next_.noalias() += discrete_.H * f;
    if (first_order && has_history(block, n) != 0.0) {  // the line through f(k-1) and f(k)
        slope_ = (f - f_prev) / previous_step(block, n);
        next_.noalias() += discrete_.R * slope_;
    }
    bool stroke_hit = false;
    if (nc > 0) {
        clip_command(block, u, t, log, stroke_hit);
        next_.noalias() += discrete_.Hu * command_;
    }
    x = next_;
    if (nc > 0) apply_limits(block, t, h, log, stroke_hit);
    if (stroke_hit) stroke_count(block, n) += 1.0;
    f_prev = f;
    previous_step(block, n) = h;
    has_history(block, n) = 1.0;
    return 0;
}

}  // namespace aeroarma
