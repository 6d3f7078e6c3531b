// arma.fmu: the identified ARX surrogate of the aerodynamics (DESIGN.md, "ARMA").
//
//   fhat(k) = sum_{i=1..na} A_i fhat(k-i) + sum_{i=0..nb-1} B_i q(k-i),   fa(k) = rho (fhat(k) + f0 / rho_hat)
//
// Inputs q[i] and qdot[i] (qdot is part of the common aerodynamic interface; the surrogate does not
// use it and declares no dependency on it), outputs fa[i], parameter rho (tunable between steps).
// Internal state x_a = [fhat(k-1) .. fhat(k-na); q(k-1) .. q(k-nb+1)]. The model is tied to the step
// it was identified with: any other step size is refused.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include <Eigen/Dense>

#include "aero_interface.h"
#include "unit.h"
#include "unit_data.hpp"

namespace {

using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Arma {
    int n = 0, na = 0, nb = 0;
    MatrixXd C;        // [A_1 .. A_na  B_1 .. B_{nb-1}], N x N(na + nb - 1)
    MatrixXd D;        // B_0
    VectorXd f0;       // steady generalized force at the training density
    double rho_hat = 0.0, dt = 0.0;
    AeroInterface aero{};  // q, qdot, fa, rho
    VectorXd fhat, scratch;
};

int history_size(const Arma* a) { return a->n * (a->na + a->nb - 1); }

void* load(UnitBuilder* b, const DataFile* data, const Logger* log) {
    return aeroarma::guarded_load("arma", log, [&]() -> void* {
        long n, na, nb;
        if (data_file_integer(data, "N", 1, 10000, &n, log) != 0 ||
            data_file_integer(data, "na", 0, 1000, &na, log) != 0 || data_file_integer(data, "nb", 1, 1000, &nb, log) != 0)
            return nullptr;
        auto self = std::make_unique<Arma>();
        self->n = (int)n;
        self->na = (int)na;
        self->nb = (int)nb;
        // A: na blocks, B: nb blocks, each N x N row-major, in the order A_1..A_na, B_0..B_{nb-1}
        VectorXd A, B, f0;
        double rho_hat, dt;
        if (!aeroarma::read_record(data, "A", na * n * n, A, log) || !aeroarma::read_record(data, "B", nb * n * n, B, log) ||
            !aeroarma::read_record(data, "f0", n, f0, log) || data_file_reals(data, "rho_hat", 1, &rho_hat, log) != 0 ||
            data_file_reals(data, "dt", 1, &dt, log) != 0)
            return nullptr;
        if (!(rho_hat > 0.0) || !(dt > 0.0)) {
            log_error(log, "data file '%s': rho_hat = %g and dt = %g must be positive", data_file_path(data), rho_hat,
                      dt);
            return nullptr;
        }
        auto block = [n](const VectorXd& v, long i) {  // block i of a row-major stack, as an Eigen matrix
            return Map<const MatrixXd>(v.data() + i * n * n, n, n).transpose();
        };
        self->C.resize(n, history_size(self.get()));
        for (long i = 0; i < na; i++) self->C.block(0, i * n, n, n) = block(A, i);
        for (long i = 1; i < nb; i++) self->C.block(0, (na + i - 1) * n, n, n) = block(B, i);
        self->D = block(B, 0);
        self->f0 = f0;
        self->rho_hat = rho_hat;
        self->dt = dt;
        if (aero_interface_declare(b, n, rho_hat, &self->aero) != 0) return nullptr;
        unit_set_internal_size(b, history_size(self.get()));
        char name[48];  // x_a = [fhat(k-1) .. fhat(k-na); q(k-1) .. q(k-nb+1)], named for the generic layer's checks
        for (long i = 1; i <= na; i++) {
            std::snprintf(name, sizeof name, "fhat(k-%ld)", i);
            if (unit_name_internal(b, (size_t)((i - 1) * n), (size_t)n, name) != 0) return nullptr;
        }
        for (long i = 1; i < nb; i++) {
            std::snprintf(name, sizeof name, "q(k-%ld)", i);
            if (unit_name_internal(b, (size_t)((na + i - 1) * n), (size_t)n, name) != 0) return nullptr;
        }
        self->fhat.resize(n);
        self->scratch.resize(history_size(self.get()));
        return self.release();
    });
}

void unload(void* self) { delete static_cast<Arma*>(self); }

int initialize(void* p, UnitState* s, const Logger* log) {
    auto* self = static_cast<Arma*>(p);
    std::memset(s->internal, 0, history_size(self) * sizeof(double));  // at rest: the steady flow
    log_event(log, "arma: N = %d, na = %d, nb = %d, rho = %g (trained at %g), dt = %g", self->n, self->na, self->nb,
              s->values[self->aero.rho], self->rho_hat, self->dt);
    return 0;
}

void scaled_force(Arma* self, const UnitState* s) {
    Map<const VectorXd> x(s->internal, history_size(self)), q(s->values + self->aero.q, self->n);
    self->fhat.noalias() = self->D * q;
    if (x.size()) self->fhat.noalias() += self->C * x;
}

int compute_outputs(void* p, UnitState* s, const Logger*) {
    auto* self = static_cast<Arma*>(p);
    const double rho = s->values[self->aero.rho];
    scaled_force(self, s);
    Map<VectorXd>(s->values + self->aero.fa, self->n) = rho * (self->fhat + self->f0 / self->rho_hat);
    return 0;
}

int do_step(void* p, UnitState* s, double h, const Logger* log) {
    auto* self = static_cast<Arma*>(p);
    const int n = self->n, na = self->na, nb = self->nb;
    if (std::fabs(h - self->dt) > 1e-9 * self->dt) {
        log_error(log, "arma: communicationStepSize = %.17g, but the surrogate was identified with dt = %.17g", h,
                  self->dt);
        return -1;
    }
    if (history_size(self) == 0) return 0;
    scaled_force(self, s);
    // shift the histories: [fhat(k), fhat(k-1) .. ; q(k), q(k-1) ..]
    double* x = s->internal;
    double* y = self->scratch.data();
    const double* q = s->values + self->aero.q;
    if (na > 0) {
        std::memcpy(y, self->fhat.data(), n * sizeof(double));
        std::memcpy(y + n, x, (size_t)(na - 1) * n * sizeof(double));
    }
    if (nb > 1) {
        std::memcpy(y + na * n, q, n * sizeof(double));
        std::memcpy(y + (na + 1) * n, x + na * n, (size_t)(nb - 2) * n * sizeof(double));
    }
    std::memcpy(x, y, history_size(self) * sizeof(double));
    return 0;
}

int depends(const void* p, int output_vr, int input_vr) {
    const auto* self = static_cast<const Arma*>(p);
    return aero_depends(&self->aero, output_vr, input_vr, AERO_ON_Q);  // q only, not qdot
}

}  // namespace

extern "C" const UnitApi unit_api = {"arma", load, unload, initialize, compute_outputs, do_step, depends};
