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
    const auto to_now = q_nm1 ? sweep(q_nm1, q_n) : nullptr;
    // BDF2: (3/2 dV(n -> n+1) - 1/2 dV(n-1 -> n)) / dt; BDF1: dV(n -> n+1) / dt
    auto speeds = [&](const std::vector<double>& swept, const std::vector<double>* swept_before, long count) {
        std::vector<double> speed(count);
        for (long k = 0; k < count; k++)
            speed[k] = swept_before ? (1.5 * swept[k] - 0.5 * (*swept_before)[k]) / dt : swept[k] / dt;
        return speed;
    };
    const std::vector<double> edge = speeds(to_next->edge, to_now ? &to_now->edge : nullptr, ne);
    const std::vector<double> boundary = speeds(to_next->boundary, to_now ? &to_now->boundary : nullptr, nb);
    solver.set_mesh_motion(next->mesh, edge, boundary, now->mesh.volume, before->mesh.volume);
}

}  // namespace cfd
