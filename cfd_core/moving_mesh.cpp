#include "moving_mesh.hpp"

#include <utility>

namespace cfd {

MovingMesh::MovingMesh(const SteadySolver& solver, long n_elements, const long* elements, long n_faces,
                       const long* faces, const int* face_tags, const std::vector<TagMotion>& tag_motion,
                       int modes, const double* wall_displacement)
    : rest_(solver.mesh()),
      topology_(dual_topology(rest_, n_elements, elements, n_faces, faces, face_tags)),
      modes_(interpolate_mesh_modes(rest_, tag_motion, modes, wall_displacement)) {}

MovingMesh::MovingMesh(const SteadySolver& solver, long n_elements, const long* elements, long n_faces,
                       const long* faces, const int* face_tags, MeshModes modes)
    : rest_(solver.mesh()),
      topology_(dual_topology(rest_, n_elements, elements, n_faces, faces, face_tags)),
      modes_(std::move(modes)) {}

const std::vector<double>& MovingMesh::limits() const {
    if (limits_.empty()) limits_ = amplitude_limits(topology_, modes_);
    return limits_;
}

DualMesh MovingMesh::at(const double* q) const {
    std::vector<double> x;
    modes_.positions(q, x);
    DualMesh mesh = rest_;
    update_dual_geometry(topology_, x.data(), mesh);
    return mesh;
}

void MovingMesh::set_step(SteadySolver& solver, double dt, const double* q_nm1, const double* q_n,
                          const double* q_np1) const {
    std::vector<double> x_nm1, x_n, x_np1;
    modes_.positions(q_n, x_n);
    modes_.positions(q_np1, x_np1);
    const DualMesh next = at(q_np1), now = at(q_n);
    const long ne = rest_.n_edges(), nb = (long)rest_.boundary.size();
    std::vector<double> edge, boundary;
    swept_volumes(topology_, x_n.data(), x_np1.data(), edge, boundary, ne, nb);
    if (q_nm1) {
        modes_.positions(q_nm1, x_nm1);
        std::vector<double> edge_before, boundary_before;
        swept_volumes(topology_, x_nm1.data(), x_n.data(), edge_before, boundary_before, ne, nb);
        for (long e = 0; e < ne; e++) edge[e] = (1.5 * edge[e] - 0.5 * edge_before[e]) / dt;
        for (long k = 0; k < nb; k++) boundary[k] = (1.5 * boundary[k] - 0.5 * boundary_before[k]) / dt;
        solver.set_mesh_motion(next, edge, boundary, now.volume, at(q_nm1).volume);
    } else {
        for (double& s : edge) s /= dt;
        for (double& s : boundary) s /= dt;
        solver.set_mesh_motion(next, edge, boundary, now.volume, now.volume);
    }
}

}  // namespace cfd
