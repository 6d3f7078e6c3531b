#include "moving_mesh.hpp"

#include <algorithm>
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

namespace {

constexpr size_t kKept = 3;  // levels (and sweeps) kept: a BDF2 step's

bool same(const std::vector<double>& a, const double* b) { return std::equal(a.begin(), a.end(), b); }

}  // namespace

std::shared_ptr<const MovingMesh::Level> MovingMesh::level(const double* q) const {
    for (const auto& l : levels_)
        if (same(l->q, q)) return l;
    if (levels_.size() == kKept) levels_.erase(levels_.begin());
    levels_.push_back(std::make_shared<const Level>(Level{std::vector<double>(q, q + modes_.modes), at(q)}));
    return levels_.back();
}

std::shared_ptr<const MovingMesh::Sweep> MovingMesh::sweep(const double* q_from, const double* q_to) const {
    for (const auto& s : sweeps_)
        if (same(s->from, q_from) && same(s->to, q_to)) return s;
    if (sweeps_.size() == kKept) sweeps_.erase(sweeps_.begin());
    auto s = std::make_shared<Sweep>();
    s->from.assign(q_from, q_from + modes_.modes);
    s->to.assign(q_to, q_to + modes_.modes);
    std::vector<double> x_from, x_to;
    modes_.positions(q_from, x_from);
    modes_.positions(q_to, x_to);
    swept_volumes(topology_, x_from.data(), x_to.data(), s->edge, s->boundary, rest_.n_edges(), (long)rest_.boundary.size());
    sweeps_.push_back(s);
    return s;
}

void MovingMesh::set_step(SteadySolver& solver, double dt, const double* q_nm1, const double* q_n,
                          const double* q_np1) const {
    const long ne = rest_.n_edges(), nb = (long)rest_.boundary.size();
    const auto next = level(q_np1);  // first: it names the element the new level inverts
    const auto now = level(q_n), before = q_nm1 ? level(q_nm1) : now;
    const auto to_next = sweep(q_n, q_np1);
    std::vector<double> edge(ne), boundary(nb);
    if (q_nm1) {
        const auto to_now = sweep(q_nm1, q_n);
        for (long e = 0; e < ne; e++) edge[e] = (1.5 * to_next->edge[e] - 0.5 * to_now->edge[e]) / dt;
        for (long k = 0; k < nb; k++) boundary[k] = (1.5 * to_next->boundary[k] - 0.5 * to_now->boundary[k]) / dt;
    } else {
        for (long e = 0; e < ne; e++) edge[e] = to_next->edge[e] / dt;
        for (long k = 0; k < nb; k++) boundary[k] = to_next->boundary[k] / dt;
    }
    solver.set_mesh_motion(next->mesh, edge, boundary, now->mesh.volume, before->mesh.volume);
}

}  // namespace cfd
