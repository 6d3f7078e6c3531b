// limiter.hpp: Venkatakrishnan's limiter of the reconstruction, per node and variable: phi keeps
// w_i + phi grad w . (x_j - x_i) / 2 within the node's neighbours' range, smoothly (no clipping at
// smooth extrema: epsilon^2 = (K h)^3 max(1, w_i^2), h = V_i^(1/D)).
#pragma once

#include <vector>

#include "edge_graph.hpp"

namespace cfd {

// Venkatakrishnan's limiter function for a change `delta` against the allowed bound `bound`.
inline double venkatakrishnan(double bound, double delta, double epsilon2) {
    const double num = (bound * bound + epsilon2) * delta + 2.0 * delta * delta * bound;
    const double den = bound * bound + 2.0 * delta * delta + bound * delta + epsilon2;
    return num / (den * delta);
}

template <int D, int V>
class VenkatakrishnanLimiter {
  public:
    VenkatakrishnanLimiter(const DualMesh& mesh, const EdgeGraph& graph, double k);
    // phi per node and variable (V per node) of w with its gradient
    void compute(const double* w, const double* gradient, double* phi) const;
    size_t memory_bytes() const { return epsilon2_.capacity() * sizeof(double); }

  private:
    const DualMesh& mesh_;
    const EdgeGraph& graph_;
    std::vector<double> epsilon2_;  // (K h)^3 per node
};

}  // namespace cfd
