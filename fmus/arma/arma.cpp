// arma.fmu: the identified ARX surrogate of the aerodynamics (docs/design.md, "The surrogate (ARX)").
//
//   fhat(k) = sum_{i=1..na} A_i fhat(k-i) + sum_{i=0..nb-1} B_i q(k-i),   fa(k) = rho (fhat(k) + f0 / rho_hat)
//
// Inputs q[i] and qdot[i] (qdot is part of the common aerodynamic interface; the surrogate does not
// use it and declares no dependency on it), outputs fa[i], parameter rho (tunable between steps).
// Internal state x_a = [fhat(k-1) .. fhat(k-na); q(k-1) .. q(k-nb+1)]. The model is tied to the step
// it was identified with: any other step size is refused. The model and its recursion are
// arx_surrogate.hpp's, which aeroelastic.fmu shares.
#include <cstring>
#include <memory>

#include "aero_interface.h"
#include "arx_surrogate.hpp"
#include "unit.h"
#include "unit_data.hpp"

namespace {

struct Arma {
    aeroarma::ArxSurrogate model{"arma"};
    AeroInterface aero{};  // q, qdot, fa, rho
};

void* load(UnitBuilder* b, const DataFile* data, const Logger* log) {
    return aeroarma::guarded_load("arma", log, [&]() -> void* {
        auto self = std::make_unique<Arma>();
        if (!self->model.read(data, log)) return nullptr;
        if (aero_interface_declare(b, self->model.n, self->model.rho_hat, &self->aero) != 0) return nullptr;
        unit_set_internal_size(b, self->model.history_size());
        if (self->model.name_history(b, 0) != 0) return nullptr;
        return self.release();
    });
}

void unload(void* self) { delete static_cast<Arma*>(self); }

int initialize(void* p, UnitState* s, const Logger* log) {
    auto* self = static_cast<Arma*>(p);
    const auto& m = self->model;
    std::memset(s->internal, 0, m.history_size() * sizeof(double));  // at rest: the steady flow
    log_event(log, "arma: N = %d, na = %d, nb = %d, rho = %g (trained at %g), dt = %g", m.n, m.na, m.nb,
              s->values[self->aero.rho], m.rho_hat, m.dt);
    return 0;
}

int compute_outputs(void* p, UnitState* s, const Logger*) {
    auto* self = static_cast<Arma*>(p);
    self->model.force(s->internal, s->values + self->aero.q, s->values[self->aero.rho], s->values + self->aero.fa);
    return 0;
}

int do_step(void* p, UnitState* s, double h, const Logger* log) {
    auto* self = static_cast<Arma*>(p);
    if (self->model.check_step(h, log) != 0) return -1;
    self->model.shift(s->internal, s->values + self->aero.q);
    return 0;
}

int depends(const void* p, int output_vr, int input_vr) {
    const auto* self = static_cast<const Arma*>(p);
    return aero_depends(&self->aero, output_vr, input_vr, AERO_ON_Q);  // q only, not qdot
}

}  // namespace

extern "C" const UnitApi unit_api = {"arma", load, unload, initialize, compute_outputs, do_step, depends};
