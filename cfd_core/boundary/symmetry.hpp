// boundary/symmetry.hpp: a symmetry plane, a slip wall that never moves.
#pragma once

#include "boundary/slip_wall.hpp"

namespace cfd {

template <int D>
State<D> symmetry_flux(const State<D>& w, const Vec<D>& n, const Gas& gas) {
    return slip_wall_flux<D>(w, n, n, Vec<D>{}, gas);
}

template <int D>
State<D> symmetry_condition(const State<D>& w, const Vec<D>& n, const WallMotion<D>*, const BoundaryData<D>& data) {
    return symmetry_flux<D>(w, n, data.gas);
}

}  // namespace cfd
