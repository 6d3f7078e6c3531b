// aeroelastic.fmu: the identified aeroelastic system as one unit, the modal structure and the ARX
// surrogate of the aerodynamics coupled inside by the exact feedthrough order of docs/design.md
// ("Co-simulation timing"), so that any master, a Jacobi one included, gets the two-unit answer.
//
// At t_k the outputs are functions of the state alone (no direct feedthrough from any input):
//
//     q(k), qdot(k)  from x_s(k)
//     fa(k)  = rho (C_a x_a(k) + D_a q(k) + f0 / rho_hat)
//     y(k)   = Y q(k)                      (the physical outputs: deflections, twists at named points)
//
// and doStep(t_k, dt) takes the structure from x_s(k) to x_s(k+1) under f(k) = fa(k) + f_ext(k) with the
// hold of the case (zoh, or foh through f(k-1) and f(k)) and the commands delta_cmd(k), then shifts the
// ARX history with q(k) and fhat(k): exactly what structure.fmu and arma.fmu do when a master steps them
// in the order of docs/design.md. The structure and the surrogate are modal_structure.hpp's and
// arx_surrogate.hpp's, the code of those two units. Tied to the identification step dt.
#include <cmath>
#include <cstring>
#include <memory>

#include <Eigen/Dense>

#include "arx_surrogate.hpp"
#include "modal_structure.hpp"
#include "unit.h"
#include "unit_data.hpp"

namespace {

using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr const char* WHO = "aeroelastic";

struct Aeroelastic {
    aeroarma::ModalStructure structure{WHO};
    aeroarma::ArxSurrogate arx{WHO};
    long m = 0;   // physical outputs
    MatrixXd Y;   // m x N: y = Y q
    int vr_f_ext = 0, vr_q = 0, vr_fa = 0, vr_y = 0, vr_rho = 0, vr_q0 = 0, vr_hold = 0;  // q, qdot; q0, qdot0
    int vr_command = 0, vr_counters = 0;  // with actuators: delta_cmd, stroke_limit_steps and rate_limit_steps
    VectorXd force, q_now;  // scratch: f(k) = fa(k) + f_ext(k), and q(k) kept across the structure's step
};

// the internal state: [ the structure's block | the ARX history ]
double* history(const Aeroelastic* self, UnitState* s) { return s->internal + self->structure.internal_size(); }

// A physical output's name: a structured FMI name (letters, digits, '_' and '.' between identifiers)
// that no other variable of the unit has. NULL if fine, else the reason.
const char* bad_output_name(const char* name) {
    static const char* taken[] = {"rho", "hold", "stroke_limit_steps", "rate_limit_steps"};
    const std::size_t length = std::strlen(name);
    if (length == 0 || length >= 64) return "must have 1 to 63 characters";
    for (const char* other : taken)
        if (std::strcmp(name, other) == 0) return "is the name of another variable of the unit";
    bool start = true;  // at the start of an identifier
    for (const char* c = name; *c; c++) {
        const bool letter = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || *c == '_';
        const bool digit = *c >= '0' && *c <= '9';
        if (*c == '.') {
            if (start) return "has an empty identifier between dots";
            start = true;
        } else if (letter || (digit && !start)) {
            start = false;
        } else {
            return "must be identifiers (a letter or '_', then letters, digits, '_') joined by '.'";
        }
    }
    return start ? "has an empty identifier between dots" : nullptr;
}

// The physical outputs: their count, names (a text record) and matrix Y, declared as Real outputs.
bool read_outputs(Aeroelastic* self, UnitBuilder* b, const DataFile* data, const Logger* log) {
    const int n = self->structure.n;
    if (data_file_integer(data, "outputs", 0, 10000, &self->m, log) != 0 ||
        !aeroarma::read_matrix(data, "output_matrix", self->m, n, self->Y, log))
        return false;
    const long names = data_file_word_count(data, "output_names", log);
    if (names < 0) return false;
    if (names != self->m) {
        log_error(log, "data file '%s': record 'output_names' has %ld names, expected %ld", data_file_path(data), names,
                  self->m);
        return false;
    }
    const double inf = HUGE_VAL;
    for (long i = 0; i < self->m; i++) {
        const char* name = data_file_word(data, "output_names", (std::size_t)i, log);
        if (!name) return false;
        if (const char* why = bad_output_name(name)) {
            log_error(log, "data file '%s': output_names[%ld] = '%s' %s", data_file_path(data), i + 1, name, why);
            return false;
        }
        for (long k = 0; k < i; k++)
            if (std::strcmp(name, data_file_word(data, "output_names", (std::size_t)k, log)) == 0) {
                log_error(log, "data file '%s': output_names[%ld] and [%ld] are both '%s'", data_file_path(data), k + 1,
                          i + 1, name);
                return false;
            }
        const int vr = unit_add_real(b, name, CAUSALITY_OUTPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
        if (vr < 0) return false;
        if (i == 0) self->vr_y = vr;
    }
    return true;
}

void* load(UnitBuilder* b, const DataFile* data, const Logger* log) {
    return aeroarma::guarded_load(WHO, log, [&]() -> void* {
        auto self = std::make_unique<Aeroelastic>();
        auto& structure = self->structure;
        if (!structure.read(data, log) || !self->arx.read(data, log)) return nullptr;
        const int n = structure.n;
        const double inf = HUGE_VAL;
        self->vr_f_ext = unit_add_real_array(b, "f_ext", n, CAUSALITY_INPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
        if (self->vr_f_ext < 0 || structure.declare_state(b, self->vr_q) != 0) return nullptr;
        self->vr_fa = unit_add_real_array(b, "fa", n, CAUSALITY_OUTPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
        if (self->vr_fa < 0 || !read_outputs(self.get(), b, data, log) ||
            structure.declare_actuators(b, self->vr_command, self->vr_counters) != 0)
            return nullptr;
        self->vr_rho = unit_add_real(b, "rho", CAUSALITY_PARAMETER, VARIABILITY_TUNABLE, self->arx.rho_hat, 0.0, inf);
        if (self->vr_rho < 0 || structure.declare_parameters(b, self->vr_q0, self->vr_hold) != 0) return nullptr;
        unit_set_internal_size(b, structure.internal_size() + self->arx.history_size());
        if (structure.name_internal(b, 0) != 0 || self->arx.name_history(b, structure.internal_size()) != 0)
            return nullptr;
        self->force.resize(n);
        self->q_now.resize(n);
        return self.release();
    });
}

void unload(void* self) { delete static_cast<Aeroelastic*>(self); }

int initialize(void* p, UnitState* s, const Logger* log) {
    auto* self = static_cast<Aeroelastic*>(p);
    if (self->structure.initialize(s->internal, s->values + self->vr_q0, log) != 0) return -1;
    std::memset(history(self, s), 0, self->arx.history_size() * sizeof(double));  // at rest: the steady flow
    const auto& a = self->arx;
    log_event(log, "aeroelastic: N = %d (%d commanded), ARX na = %d, nb = %d trained at rho = %g, rho = %g, hold %s, "
              "dt = %g, %ld physical outputs", a.n, self->structure.nc, a.na, a.nb, a.rho_hat, s->values[self->vr_rho],
              s->values[self->vr_hold] == 1 ? "zoh" : "foh", a.dt, self->m);
    return 0;
}

int compute_outputs(void* p, UnitState* s, const Logger*) {
    auto* self = static_cast<Aeroelastic*>(p);
    const int n = self->structure.n;
    const double* x = self->structure.state(s->internal);
    std::memcpy(s->values + self->vr_q, x, 2 * n * sizeof(double));  // q then qdot
    self->arx.force(history(self, s), x, s->values[self->vr_rho], s->values + self->vr_fa);
    if (self->m > 0) Map<VectorXd>(s->values + self->vr_y, self->m).noalias() = self->Y * Map<const VectorXd>(x, n);
    self->structure.counters(s->internal, s->values, self->vr_counters);
    return 0;
}

int do_step(void* p, UnitState* s, double h, const Logger* log) {
    auto* self = static_cast<Aeroelastic*>(p);
    const int n = self->structure.n;
    if (self->arx.check_step(h, log) != 0) return -1;
    // the outputs at t_k are current (the generic layer computes them before a step): f(k) = fa(k) + f_ext(k)
    self->force = Map<const VectorXd>(s->values + self->vr_fa, n) + Map<const VectorXd>(s->values + self->vr_f_ext, n);
    self->q_now = Map<const VectorXd>(self->structure.state(s->internal), n);
    const double* command = self->structure.nc > 0 ? s->values + self->vr_command : nullptr;
    if (self->structure.step(s->internal, self->force.data(), command, s->values[self->vr_hold] == 2, s->time, h,
                             log) != 0)
        return -1;  // nothing changed: the structure refuses before it updates
    self->arx.shift(history(self, s), self->q_now.data());
    return 0;
}

int depends(const void*, int, int) { return 0; }  // every output is a function of the state: no feedthrough

}  // namespace

extern "C" const UnitApi unit_api = {WHO, load, unload, initialize, compute_outputs, do_step, depends};
