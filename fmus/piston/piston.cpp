// piston.fmu: first-order piston theory on the wetted surface, a cheap linear aerodynamic unit that is
// exact by construction (the reference for tests and quick looks).
//
// At each surface point p (outward normal n0 into the fluid, area A, mode shapes phi_k, normal changes
// dn_k, free-stream direction e):
//     p - p_inf = rho a_inf ( sum_k qdot_k (phi_k . n0) - V sum_k q_k (e . dn_k) ),   V = Mach a_inf
// (the normal velocity of the moving, turning wall, docs/design.md "Transpiration wall"), and
//     fa_k = - sum_p (p - p_inf) A (n0 . phi_k)
// which is fa = rho a_inf (V S q - W qdot), S_kj = sum A (n0.phi_k)(e.dn_j), W_kj = sum A (n0.phi_k)(n0.phi_j).
// Inputs q[i], qdot[i]; output fa[i]; parameters rho (tunable), mach and a_inf. No internal state.
#include <cmath>
#include <memory>

#include <Eigen/Dense>

#include "aero_interface.h"
#include "unit.h"
#include "unit_data.hpp"

namespace {

using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Piston {
    int n = 0;
    MatrixXd S, W;  // per unit rho a_inf: fa = rho a_inf (V S q - W qdot)
    AeroInterface aero{};  // q, qdot, fa, rho
    int vr_mach = 0, vr_a_inf = 0;
};

void* load(UnitBuilder* b, const DataFile* data, const Logger* log) {
    return aeroarma::guarded_load("piston", log, [&]() -> void* {
        long n, points;
        if (data_file_integer(data, "N", 1, 10000, &n, log) != 0 ||
            data_file_integer(data, "points", 1, 100000000, &points, log) != 0)
            return nullptr;
        VectorXd area, normal, phi, dnormal, flow;
        double mach, a_inf, rho;
        if (!aeroarma::read_record(data, "area", points, area, log) ||
            !aeroarma::read_record(data, "normal", 3 * points, normal, log) ||
            !aeroarma::read_record(data, "phi", 3 * points * n, phi, log) ||
            !aeroarma::read_record(data, "dnormal", 3 * points * n, dnormal, log) ||
            !aeroarma::read_record(data, "flow_direction", 3, flow, log) ||
            data_file_reals(data, "mach", 1, &mach, log) != 0 || data_file_reals(data, "a_inf", 1, &a_inf, log) != 0 ||
            data_file_reals(data, "rho", 1, &rho, log) != 0)
            return nullptr;
        auto self = std::make_unique<Piston>();
        self->n = (int)n;
        // per point: n0 . phi_k and e . dn_k, then the two area-weighted products
        MatrixXd normal_shape(points, n), turn(points, n);
        for (long p = 0; p < points; p++)
            for (long k = 0; k < n; k++) {
                const double* ph = phi.data() + 3 * (p * n + k);
                const double* dn = dnormal.data() + 3 * (p * n + k);
                const double* n0 = normal.data() + 3 * p;
                normal_shape(p, k) = n0[0] * ph[0] + n0[1] * ph[1] + n0[2] * ph[2];
                turn(p, k) = flow[0] * dn[0] + flow[1] * dn[1] + flow[2] * dn[2];
            }
        self->S = normal_shape.transpose() * area.asDiagonal() * turn;
        self->W = normal_shape.transpose() * area.asDiagonal() * normal_shape;
        const double inf = HUGE_VAL;
        if (aero_interface_declare(b, n, rho, &self->aero) != 0) return nullptr;
        self->vr_mach = unit_add_real(b, "mach", CAUSALITY_PARAMETER, VARIABILITY_FIXED, mach, 1.0, inf);
        self->vr_a_inf = unit_add_real(b, "a_inf", CAUSALITY_PARAMETER, VARIABILITY_FIXED, a_inf, 1e-300, inf);
        if (self->vr_mach < 0 || self->vr_a_inf < 0) return nullptr;
        unit_set_internal_size(b, 0);
        return self.release();
    });
}

void unload(void* self) { delete static_cast<Piston*>(self); }

int initialize(void* p, UnitState* s, const Logger* log) {
    auto* self = static_cast<Piston*>(p);
    const double mach = s->values[self->vr_mach];
    if (mach < 1.2)
        log_warning(log, "piston: Mach %g is low for piston theory, which holds for M^2 >> 1", mach);
    log_event(log, "piston: %d modes, Mach %g, a_inf %g m/s, rho %g kg/m^3", self->n, mach,
              s->values[self->vr_a_inf], s->values[self->aero.rho]);
    return 0;
}

int compute_outputs(void* p, UnitState* s, const Logger*) {
    auto* self = static_cast<Piston*>(p);
    const double rho = s->values[self->aero.rho], a_inf = s->values[self->vr_a_inf];
    const double speed = s->values[self->vr_mach] * a_inf;
    Map<const VectorXd> q(s->values + self->aero.q, self->n), qdot(s->values + self->aero.qdot, self->n);
    Map<VectorXd> fa(s->values + self->aero.fa, self->n);
    fa.noalias() = (rho * a_inf * speed) * (self->S * q);
    fa.noalias() -= (rho * a_inf) * (self->W * qdot);
    return 0;
}

int do_step(void*, UnitState*, double, const Logger*) { return 0; }  // quasi-steady: nothing to advance

int depends(const void* p, int output_vr, int input_vr) {
    const auto* self = static_cast<const Piston*>(p);
    // fa[k] depends on q[j] where S(k, j) != 0 and on qdot[j] where W(k, j) != 0 (S, W are column-major)
    return aero_depends_pattern(&self->aero, output_vr, input_vr, self->S.data(), self->W.data());
}

}  // namespace

extern "C" const UnitApi unit_api = {"piston", load, unload, initialize, compute_outputs, do_step, depends};
