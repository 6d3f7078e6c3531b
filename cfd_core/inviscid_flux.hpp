// inviscid_flux.hpp: the inviscid (Euler) flux term. On each edge the primitive states at the edge's
// midpoint, reconstructed from both ends (MUSCL at second order: w_i + phi_i grad w_i . (x_j - x_i)/2
// with the limiter's phi), go through the case's Riemann solver (riemann.hpp); the spectral radius
// |u.n| + c |n| of the edge's average state goes with it. A reconstruction that is not physical falls
// back to the nodes' own states (first order on that edge). On a moving mesh (set_face_speeds) each
// face's flux is the moving face's (moving_face.hpp) and its spectral radius |u.n - s| + c |n|.
#pragma once

#include <vector>

#include "residual.hpp"
#include "riemann.hpp"

namespace cfd {

template <int D, int V>
class InviscidFlux final : public Term<D, V> {
  public:
    InviscidFlux(RiemannSolver<D> riemann, double entropy_fix, int order)
        : riemann_(riemann), entropy_fix_(entropy_fix), order_(order) {}
    bool edge_fluxes(const Flow<D, V>& flow, double* flux, double* radius, bool first) const override;
    // per edge the normal speed of its dual face (area-weighted); nullptr: the mesh at rest. The
    // array must outlive its use.
    void set_face_speeds(const std::vector<double>* speed) { face_speed_ = speed; }

    // the Riemann solver and its entropy fix (the upwind Jacobian and the far field use them too)
    RiemannSolver<D> riemann() const { return riemann_; }
    double entropy_fix() const { return entropy_fix_; }
    State<D> riemann_flux(const State<D>& wL, const State<D>& wR, const Vec<D>& n, const Gas& gas) const {
        return riemann_(wL, wR, n, gas, entropy_fix_);
    }

  private:
    RiemannSolver<D> riemann_;
    double entropy_fix_;
    int order_;
    const std::vector<double>* face_speed_ = nullptr;

    State<D> reconstruct(const Flow<D, V>& flow, long i, const Vec<D>& half) const;
};

}  // namespace cfd
