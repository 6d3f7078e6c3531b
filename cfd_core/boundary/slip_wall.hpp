// boundary/slip_wall.hpp: the slip (inviscid) wall, at rest or moving by transpiration.
#pragma once

#include "boundary/condition.hpp"

namespace cfd {

// Slip (inviscid) wall, the transpiration wall of DESIGN.md: the ghost state is the interior state with its velocity
// relative to the wall made tangential to the wall's (turned) normal n_wall,
// u_b = u - ((u - v_wall) . e) e with e = n_wall / |n_wall|, rho and p from the interior; the flux
// goes through the undeformed face n_face. A fixed, unturned wall (n_wall = n_face, v_wall = 0) has no
// mass or energy flux and the momentum flux p n_face; a turned or moving one lets mass through the
// fixed face at the rate that makes the flow follow the moved wall.
template <int D>
State<D> slip_wall_flux(const State<D>& w, const Vec<D>& n_face, const Vec<D>& n_wall, const Vec<D>& wall_velocity,
                        const Gas& gas) {
    const double area = norm<D>(n_wall);
    double relative = 0.0;
    for (int k = 0; k < D; k++) relative += (w[1 + k] - wall_velocity[k]) * n_wall[k] / area;
    State<D> wb = w;
    for (int k = 0; k < D; k++) wb[1 + k] = w[1 + k] - relative * n_wall[k] / area;
    return euler_flux<D>(wb, n_face, gas);
}

template <int D>
State<D> wall_condition(const State<D>& w, const Vec<D>& n, const WallMotion<D>* motion, const BoundaryData<D>& data) {
    if (!motion) return slip_wall_flux<D>(w, n, n, Vec<D>{}, data.gas);
    return slip_wall_flux<D>(w, n, motion->normal, motion->velocity, data.gas);
}

}  // namespace cfd
