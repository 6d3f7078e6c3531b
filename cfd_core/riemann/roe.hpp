// riemann/roe.hpp: Roe's approximate Riemann solver, the upwind flux across a face of area-weighted
// normal n between the primitive states wL and wR.
#pragma once

#include <algorithm>
#include <cmath>

#include "gas.hpp"

namespace cfd {

// Roe's approximate Riemann solver with Harten's entropy fix: |lambda| < delta becomes
// (lambda^2 + delta^2) / (2 delta), delta = entropy_fix * (|u_n| + c) at the Roe average.
template <int D>
State<D> roe_flux(const State<D>& wL, const State<D>& wR, const Vec<D>& n, const Gas& gas, double entropy_fix) {
    constexpr int V = D + 2;
    const double area = norm<D>(n);
    Vec<D> e;
    for (int k = 0; k < D; k++) e[k] = n[k] / area;
    const State<D> fL = euler_flux<D>(wL, n, gas), fR = euler_flux<D>(wR, n, gas);
    const double g = gas.gamma, g1 = g - 1.0;
    const double sL = std::sqrt(wL[0]), sR = std::sqrt(wR[0]), s = sL + sR;
    double kinL = 0.0, kinR = 0.0;
    for (int k = 0; k < D; k++) {
        kinL += wL[1 + k] * wL[1 + k];
        kinR += wR[1 + k] * wR[1 + k];
    }
    const double HL = g / g1 * wL[V - 1] / wL[0] + 0.5 * kinL, HR = g / g1 * wR[V - 1] / wR[0] + 0.5 * kinR;
    Vec<D> u;
    double kin = 0.0, un = 0.0;
    for (int k = 0; k < D; k++) {
        u[k] = (sL * wL[1 + k] + sR * wR[1 + k]) / s;
        kin += u[k] * u[k];
        un += u[k] * e[k];
    }
    const double H = (sL * HL + sR * HR) / s;
    const double c = std::sqrt(std::max(g1 * (H - 0.5 * kin), 1e-300));
    const double rho = sL * sR;
    // jumps
    const double drho = wR[0] - wL[0], dp = wR[V - 1] - wL[V - 1];
    Vec<D> du;
    double dun = 0.0;
    for (int k = 0; k < D; k++) {
        du[k] = wR[1 + k] - wL[1 + k];
        dun += du[k] * e[k];
    }
    auto fixed = [&](double lambda) {
        const double delta = entropy_fix * (std::fabs(un) + c), a = std::fabs(lambda);
        return (a < delta && delta > 0.0) ? 0.5 * (lambda * lambda + delta * delta) / delta : a;
    };
    const double l1 = fixed(un - c), l2 = fixed(un), l3 = fixed(un + c);
    // wave strengths: the acoustic waves, the entropy wave, the shear waves
    const double a1 = (dp - rho * c * dun) / (2.0 * c * c);
    const double a3 = (dp + rho * c * dun) / (2.0 * c * c);
    const double a2 = drho - dp / (c * c);
    State<D> dissipation{};
    // acoustic waves: r = [1, u -+ c e, H -+ c un]
    for (int side = 0; side < 2; side++) {
        const double sign = side == 0 ? -1.0 : 1.0, amplitude = (side == 0 ? l1 * a1 : l3 * a3);
        dissipation[0] += amplitude;
        for (int k = 0; k < D; k++) dissipation[1 + k] += amplitude * (u[k] + sign * c * e[k]);
        dissipation[V - 1] += amplitude * (H + sign * c * un);
    }
    // entropy wave r = [1, u, |u|^2/2] and shear r = [0, du - dun e, u . (du - dun e)] times rho
    dissipation[0] += l2 * a2;
    double shear_energy = 0.0;
    for (int k = 0; k < D; k++) {
        const double shear = du[k] - dun * e[k];
        dissipation[1 + k] += l2 * (a2 * u[k] + rho * shear);
        shear_energy += u[k] * shear;
    }
    dissipation[V - 1] += l2 * (a2 * 0.5 * kin + rho * shear_energy);
    State<D> f;
    for (int i = 0; i < V; i++) f[i] = 0.5 * (fL[i] + fR[i]) - 0.5 * area * dissipation[i];
    return f;
}

}  // namespace cfd
