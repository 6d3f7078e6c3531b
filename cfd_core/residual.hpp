// residual.hpp: the spatial residual as a sum of terms. R_i = sum over node i's edges of the terms'
// edge fluxes + its boundary entries' fluxes + the node terms (sources, the time derivative of dual
// time stepping); per node also the sum of the terms' spectral radii, for the local time step.
//
// A term is a part that adds its own contributions (the inviscid flux, the boundary conditions, the
// time derivative; later a viscous flux, a turbulence model's transport and sources): a new one is
// a new class added to the solver's list, and no other term changes. The implicit operator sees a
// new term through the spectral radii (its own Jacobian blocks, if it needs them, would join
// implicit_operator). The edge and boundary contributions are computed in parallel into arrays and
// gathered in a fixed order, so the results do not depend on the number of threads.
#pragma once

#include <vector>

#include "flow.hpp"

namespace cfd {

// The first term with edge (or boundary) contributions writes the arrays and the others add to them:
// no pass zeroes them first, as the residual's evaluations are Newton-Krylov's cost.
inline void put(double& target, double value, bool first) { target = first ? value : target + value; }

template <int D, int V>
class Term {
  public:
    virtual ~Term() = default;
    // Per edge e its flux from the edge's first node to its second (flux[V e + v], all V) and its
    // spectral radius (radius[e]), written if `first`, else added (put); false: the term has none.
    virtual bool edge_fluxes(const Flow<D, V>&, double* /*flux*/, double* /*radius*/, bool /*first*/) const { return false; }
    // Per boundary entry k the flux out of its node through the boundary face (flux[(V + 1) k + v])
    // and its spectral radius (flux[(V + 1) k + V]), written if `first`, else added; false: none.
    virtual bool boundary_fluxes(const Flow<D, V>&, double* /*flux*/, bool /*first*/) const { return false; }
    // Adds its part of each node's residual (residual[V i + v]).
    virtual void add_node_residual(const Flow<D, V>&, double* /*residual*/) const {}
    virtual size_t memory_bytes() const { return 0; }
};

template <int D, int V>
class Residual {
  public:
    explicit Residual(const DualMesh& mesh);
    void add_term(const Term<D, V>* term) { terms_.push_back(term); }
    // R and the spectral radii of the flow: the edge contributions gathered per node in the edge
    // graph's order, then the boundary entries added in the boundary list's order (a node may have
    // entries under several tags), then the node terms
    void evaluate(const Flow<D, V>& flow);
    size_t memory_bytes() const;

    std::vector<double> residual;     // per node, V
    std::vector<double> radius;       // per node: the sum of the spectral radii of its faces
    std::vector<double> edge_flux;    // per edge, V
    std::vector<double> edge_radius;  // per edge
    std::vector<double> boundary_flux;  // per boundary entry, V and the spectral radius

  private:
    std::vector<const Term<D, V>*> terms_;
};

}  // namespace cfd
