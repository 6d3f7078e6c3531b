// boundary_fluxes.hpp: the boundary term. Each boundary entry (a node under one tag) takes its tag's
// condition from the table (boundary.hpp) at the node's state; walls get the motion of the
// transpiration wall when one is set. The spectral radius of the boundary face goes with it. On a
// moving mesh (set_face_speeds) every condition is applied in the frame of its moving face
// (moving_face.hpp): a wall is then at rest there, where the flow slips along its moved face.
#pragma once

#include <string>
#include <vector>

#include "boundary.hpp"
#include "residual.hpp"

namespace cfd {

template <int D, int V>
class BoundaryFluxes final : public Term<D, V> {
  public:
    // conditions: per boundary tag, its condition's name; throws std::invalid_argument for a name
    // the table does not have or a boundary entry whose tag has no condition
    BoundaryFluxes(const DualMesh& mesh, const std::vector<std::string>& conditions, const Gas& gas,
                   const State<D>& free_stream, RiemannSolver<D> riemann, double entropy_fix);
    bool boundary_fluxes(const Flow<D, V>& flow, double* flux, bool first) const override;
    size_t memory_bytes() const override;

    // the flux out of boundary entry k's node for the interior primitive state w
    State<D> flux(long k, const State<D>& w) const;
    // per boundary entry (D values each, in the boundary list's order) the normal the wall flux uses
    // and the wall's velocity; entries that are not walls are ignored
    void set_wall_motion(const double* normal, const double* velocity);
    // per boundary entry the normal speed of its face (area-weighted); nullptr: the mesh at rest. The
    // array must outlive its use.
    void set_face_speeds(const std::vector<double>* speed) { face_speed_ = speed; }

  private:
    const DualMesh& mesh_;
    std::vector<BoundaryCondition<D>> conditions_;  // per tag
    Gas gas_;
    State<D> free_stream_;
    RiemannSolver<D> riemann_;
    double entropy_fix_;
    std::vector<double> wall_normal_, wall_velocity_;  // per boundary entry; empty: no motion set
    const std::vector<double>* face_speed_ = nullptr;
};

}  // namespace cfd
