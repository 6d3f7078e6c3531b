// boundary/farfield.hpp: the characteristic far field.
#pragma once

#include "boundary/condition.hpp"

namespace cfd {

// The upwind flux between the interior and the free stream, which takes from outside exactly the
// characteristics that enter (the Riemann problem at the boundary).
template <int D>
State<D> farfield_flux(const State<D>& w, const State<D>& w_inf, const Vec<D>& n, const Gas& gas,
                       RiemannSolver<D> flux, double entropy_fix) {
    return flux(w, w_inf, n, gas, entropy_fix);
}

template <int D>
State<D> farfield_condition(const State<D>& w, const Vec<D>& n, const WallMotion<D>*, const BoundaryData<D>& data) {
    return farfield_flux<D>(w, data.free_stream, n, data.gas, data.riemann, data.entropy_fix);
}

}  // namespace cfd
