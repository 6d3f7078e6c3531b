// riemann/hllc.hpp: the HLLC Riemann solver, the upwind flux across a face of area-weighted normal n
// between the primitive states wL and wR.
#pragma once

#include <algorithm>
#include <cmath>

#include "gas.hpp"

namespace cfd {

// HLLC (Toro, Spruce & Speares 1994) with Einfeldt's (Roe-averaged) wave speed estimates.
template <int D>
State<D> hllc_flux(const State<D>& wL, const State<D>& wR, const Vec<D>& n, const Gas& gas, double) {
    constexpr int V = D + 2;
    const double area = norm<D>(n);
    Vec<D> e;
    for (int k = 0; k < D; k++) e[k] = n[k] / area;
    const double g = gas.gamma, g1 = g - 1.0;
    double unL = 0.0, unR = 0.0, kinL = 0.0, kinR = 0.0;
    for (int k = 0; k < D; k++) {
        unL += wL[1 + k] * e[k];
        unR += wR[1 + k] * e[k];
        kinL += wL[1 + k] * wL[1 + k];
        kinR += wR[1 + k] * wR[1 + k];
    }
    const double cL = sound_speed<D>(wL, gas), cR = sound_speed<D>(wR, gas);
    const double sL_ = std::sqrt(wL[0]), sR_ = std::sqrt(wR[0]), s = sL_ + sR_;
    const double HL = g / g1 * wL[V - 1] / wL[0] + 0.5 * kinL, HR = g / g1 * wR[V - 1] / wR[0] + 0.5 * kinR;
    double kin = 0.0, un = 0.0;
    for (int k = 0; k < D; k++) {
        const double uk = (sL_ * wL[1 + k] + sR_ * wR[1 + k]) / s;
        kin += uk * uk;
        un += uk * e[k];
    }
    const double c = std::sqrt(std::max(g1 * ((sL_ * HL + sR_ * HR) / s - 0.5 * kin), 1e-300));
    const double SL = std::min(unL - cL, un - c), SR = std::max(unR + cR, un + c);
    const State<D> qL = conservative<D>(wL, gas), qR = conservative<D>(wR, gas);
    if (SL >= 0.0) return euler_flux<D>(wL, n, gas);
    if (SR <= 0.0) return euler_flux<D>(wR, n, gas);
    const double pL = wL[V - 1], pR = wR[V - 1];
    const double SM = (pR - pL + wL[0] * unL * (SL - unL) - wR[0] * unR * (SR - unR)) /
                      (wL[0] * (SL - unL) - wR[0] * (SR - unR));
    const bool left = SM >= 0.0;
    const State<D>& w = left ? wL : wR;
    const State<D>& q = left ? qL : qR;
    const double S = left ? SL : SR, unK = left ? unL : unR;
    const double factor = w[0] * (S - unK) / (S - SM);
    State<D> star;
    star[0] = factor;
    for (int k = 0; k < D; k++) star[1 + k] = factor * (w[1 + k] + (SM - unK) * e[k]);
    star[V - 1] = factor * (q[V - 1] / w[0] + (SM - unK) * (SM + w[V - 1] / (w[0] * (S - unK))));
    State<D> f = euler_flux<D>(w, n, gas);
    for (int i = 0; i < V; i++) f[i] += area * S * (star[i] - q[i]);
    return f;
}

}  // namespace cfd
