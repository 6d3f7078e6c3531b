// boundary/condition.hpp: what a boundary condition is. A condition gives the flux out of a
// boundary node's dual cell through its boundary face (area-weighted outward normal n) as a pure
// function of the interior primitive state, so the implicit operator can differentiate it; the
// transpiration wall changes only the normal and velocity it is given, never the mesh.
#pragma once

#include "riemann.hpp"

namespace cfd {

// A wall's motion at one boundary entry: the normal the wall flux uses (area-weighted, turned by
// the motion) and the wall's velocity.
template <int D>
struct WallMotion {
    Vec<D> normal, velocity;
};

// What every condition may use besides the interior state: the gas, the free stream (primitive)
// and the case's Riemann solver.
template <int D>
struct BoundaryData {
    const Gas& gas;
    const State<D>& free_stream;
    RiemannSolver<D> riemann;
    double entropy_fix;
};

// motion: nullptr when the caller set none (the wall at rest, unturned)
template <int D>
using BoundaryCondition = State<D> (*)(const State<D>& w, const Vec<D>& n, const WallMotion<D>* motion,
                                       const BoundaryData<D>& data);

}  // namespace cfd
