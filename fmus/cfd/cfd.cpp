// cfd.fmu: the unsteady Euler solver of cfd_core as an aerodynamic unit (DESIGN.md): inputs q[i],
// qdot[i], output fa[i] (generalized aerodynamic forces, SI), parameter rho (tunable).
//
// Two walls (the data file's `wall_motion`): the transpiration wall (0), where the mesh never moves and
// the modes turn the wall normals and give the wall velocity; or the moving mesh (1), where the volume
// mesh follows the modes (x0 + sum q_k phi_k / length_scale, the volume modes of cfd_core's
// mesh_modes.hpp), the fluxes are those of the moving faces under the geometric conservation law, the
// wall's velocity is the mesh's (from the q of the last three levels: qdot is not read) and the forces
// are integrated on the moved wall. Timing: when fa at t_k is first asked for after q(k), qdot(k) changed, the unit
// takes the implicit step t_{k-1} -> t_k (dual time stepping, BDF2; the flow at rest before t_0 is its
// first history, Q_{-2} = Q_{-1} = the steady flow) to the
// wall at q(k); doStep(t_k, h) commits that flow. The initial (steady) flow is the flow at t_{-1}, so
// that fa(0) responds to q(0) as every later fa(k) to q(k): the unit is time invariant, as the ARMA
// surrogate that is identified from it.
// Internal state: [Q_k, Q_{k-1}, pending, linearization, steps since it] (the moving mesh adds
// [q_k, q_{k-1}, pending q], the mesh's levels, so the state still needs no mesh), the conservative flows by
// value with the flow Newton-Krylov's preconditioner is assembled at (the steady flow, then the
// committed flow every krylov_lag steps), so FMU state get/set/serialize copies the flow, its
// history and the preconditioner's point, and a rollback reproduces the outputs bitwise.
//
// Units: the solver's flow is non-dimensional (rho_inf = 1, a_inf = 1, mesh lengths); a mesh length
// is length_scale metres. So dt = h a_inf / length_scale, the wall velocity is sum phi_k qdot_k / a_inf
// (phi in metres per unit q), and fa_k = rho a_inf^2 length_scale^(dim-1) x the solver's forces.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "aero_interface.h"
#include "boundary.hpp"
#include "moving_mesh.hpp"
#include "solver.hpp"
#include "unit.h"
#include "unit_data.hpp"
#include "unsteady.hpp"

namespace {

struct Cfd {
    int n = 0, dim = 2, vars = 4;
    long nodes = 0;
    std::unique_ptr<cfd::SteadySolver> solver;
    cfd::ModalWall wall;
    std::unique_ptr<cfd::MovingMesh> motion;  // the moving mesh; empty: the transpiration wall
    std::vector<double> steady;  // the initial flow
    double gamma = 1.4, mach = 0.0;
    AeroInterface aero{};  // q, qdot, fa, rho
    int vr_a_inf = 0, vr_length = 0, vr_step = 0;
    int vr_cfl = 0, vr_tolerance = 0, vr_max_inner = 0, vr_renormalize = 0, vr_inner = 0, vr_drop = 0, vr_evaluations = 0;
    bool warned_cap = false;
    std::string inner_solver;
    int krylov_lag = 1;
    long flow_size() const { return vars * nodes; }
    // internal layout
    double* current(UnitState* s) const { return s->internal; }
    double* previous(UnitState* s) const { return s->internal + flow_size(); }
    double* pending(UnitState* s) const { return s->internal + 2 * flow_size(); }
    double* linearization(UnitState* s) const { return s->internal + 3 * flow_size(); }
    double* steps_since_linearization(UnitState* s) const { return s->internal + 4 * flow_size(); }
    // the moving mesh's levels: q at t_k, at t_{k-1}, and the pending step's (SI)
    double* mesh_q(UnitState* s, int level) const { return s->internal + 4 * flow_size() + 1 + (long)level * n; }
};

// per mode the amplitude limit in q (SI): the mesh's, times length_scale
std::string amplitude_limits(const Cfd& self, double length) {
    std::string text;
    const std::vector<double>& limits = self.motion->limits();
    for (size_t k = 0; k < limits.size(); k++) {
        char item[64];
        if (limits[k] >= 1e12) std::snprintf(item, sizeof item, "%sq[%zu] none", k ? ", " : "", k + 1);
        else std::snprintf(item, sizeof item, "%sq[%zu] %.4g", k ? ", " : "", k + 1, limits[k] * length);
        text += item;
    }
    return text;
}

// The solver's options in the data file: the choices by their codes (cfd::option_choices), the
// integers in the ranges the unit accepts, the free stream and the scheme's constants in `flow`.
bool read_options(const DataFile* data, const Logger* log, cfd::NamedOptions& options) {
    for (const char* name : {"flux", "gradient", "inner_solver", "krylov_preconditioner"}) {
        const std::vector<std::string> choices = cfd::option_choices(name);
        long code;
        if (data_file_integer(data, name, 0, (long)choices.size() - 1, &code, log) != 0) return false;
        options.emplace_back(name, choices[code]);
    }
    const struct {
        const char* name;
        long min, max;
    } integers[] = {{"order", 1, 2}, {"sweeps", 1, 100}, {"sweep_blocks", 1, 1000000}, {"krylov_dimension", 1, 1000}};
    for (const auto& entry : integers) {
        long value;
        if (data_file_integer(data, entry.name, entry.min, entry.max, &value, log) != 0) return false;
        options.emplace_back(entry.name, (double)value);
    }
    double krylov_forcing, flow[5];
    if (data_file_reals(data, "krylov_forcing", 1, &krylov_forcing, log) != 0 || data_file_reals(data, "flow", 5, flow, log) != 0)
        return false;
    options.emplace_back("krylov_forcing", krylov_forcing);
    const char* const flow_names[] = {"mach", "alpha_deg", "gamma", "entropy_fix", "venkatakrishnan_k"};
    for (int k = 0; k < 5; k++) options.emplace_back(flow_names[k], flow[k]);
    return true;
}

// The mesh, the numerics and the steady flow from the data file; the solver is built here.
bool build_solver(Cfd& self, const DataFile* data, const Logger* log) {
    long dim, nodes, elements, faces, tags, krylov_lag;
    cfd::NamedOptions options;
    if (data_file_integer(data, "dim", 2, 3, &dim, log) != 0 ||
        data_file_integer(data, "nodes", 3, 100000000, &nodes, log) != 0 ||
        data_file_integer(data, "elements", 1, 1000000000, &elements, log) != 0 ||
        data_file_integer(data, "faces", 1, 100000000, &faces, log) != 0 ||
        data_file_integer(data, "tags", 1, 64, &tags, log) != 0 || !read_options(data, log, options) ||
        data_file_integer(data, "krylov_lag", 1, 1000000, &krylov_lag, log) != 0)
        return false;
    cfd::Config config;
    try {
        config = cfd::make_config(options);
    } catch (const std::invalid_argument& e) {
        log_error(log, "data file '%s': %s", data_file_path(data), e.what());
        return false;
    }
    Eigen::VectorXd x, element_nodes, face_nodes, face_tags, kinds, steady, limiter;
    if (!aeroarma::read_record(data, "points", dim * nodes, x, log) ||
        !aeroarma::read_record(data, "element_nodes", (dim + 1) * elements, element_nodes, log) ||
        !aeroarma::read_record(data, "face_nodes", dim * faces, face_nodes, log) ||
        !aeroarma::read_record(data, "face_tags", faces, face_tags, log) ||
        !aeroarma::read_record(data, "kinds", tags, kinds, log))
        return false;
    std::vector<long> element_index(element_nodes.size()), face_index(face_nodes.size());
    for (long i = 0; i < (long)element_index.size(); i++) element_index[i] = std::lround(element_nodes[i]);
    for (long i = 0; i < (long)face_index.size(); i++) face_index[i] = std::lround(face_nodes[i]);
    std::vector<int> tag_of_face(faces);
    for (long i = 0; i < faces; i++) tag_of_face[i] = (int)std::lround(face_tags[i]);
    const std::vector<std::string> conditions = cfd::boundary_condition_names();
    std::vector<std::string> tag_conditions;
    std::vector<int> wall_tags;
    for (long t = 0; t < tags; t++) {
        const long kind = std::lround(kinds[t]);
        if (kind < 0 || kind >= (long)conditions.size()) {
            std::string known;
            for (size_t c = 0; c < conditions.size(); c++)
                known += (c ? (c + 1 == conditions.size() ? " or " : ", ") : "") + std::to_string(c) + " (" + conditions[c] + ")";
            log_error(log, "data file '%s': kinds[%ld] = %g is not %s", data_file_path(data), t, kinds[t], known.c_str());
            return false;
        }
        tag_conditions.push_back(conditions[kind]);
        if (conditions[kind] == "wall") wall_tags.push_back((int)t);
    }
    self.solver = cfd::make_solver(
        cfd::build_dual_mesh((int)dim, nodes, x.data(), elements, element_index.data(), faces, face_index.data(),
                             tag_of_face.data()),
        tag_conditions, config);
    self.dim = (int)dim, self.vars = self.solver->variables(), self.nodes = nodes, self.gamma = config.gamma;
    if (!aeroarma::read_record(data, "steady_state", self.flow_size(), steady, log) ||
        !aeroarma::read_record(data, "limiter", self.flow_size(), limiter, log))
        return false;
    self.mach = config.mach;
    self.inner_solver = config.inner_solver;
    self.krylov_lag = (int)krylov_lag;
    self.steady.assign(steady.data(), steady.data() + steady.size());
    self.solver->set_limiter(limiter.data());  // frozen: the steady flow's limiter, so the scheme stays fixed
    // the modal wall, per boundary entry of the dual mesh (the order the master saw)
    long entries, n;
    if (data_file_integer(data, "N", 1, 1000, &n, log) != 0 ||
        data_file_integer(data, "boundary_entries", 1, 100000000, &entries, log) != 0)
        return false;
    if (entries != (long)self.solver->mesh().boundary.size()) {
        log_error(log, "data file '%s': boundary_entries = %ld, but the mesh has %zu boundary entries",
                  data_file_path(data), entries, self.solver->mesh().boundary.size());
        return false;
    }
    Eigen::VectorXd phi, dnormal;
    if (!aeroarma::read_record(data, "phi", entries * n * dim, phi, log) ||
        !aeroarma::read_record(data, "dnormal", entries * n * dim, dnormal, log))
        return false;
    self.n = (int)n;
    long moving = 0;  // a data file from before the moving mesh has no wall_motion: the transpiration wall
    if (data_file_has(data, "wall_motion") && data_file_integer(data, "wall_motion", 0, 1, &moving, log) != 0) return false;
    if (moving) {
        // per tag how its nodes move: 0 with the modes, 1 fixed, 2 in their plane (the master writes the
        // walls' tags as moving; a verification may move a far field's)
        Eigen::VectorXd motion;
        if (!aeroarma::read_record(data, "tag_motion", tags, motion, log)) return false;
        std::vector<cfd::TagMotion> tag_motion;
        for (long t = 0; t < tags; t++) {
            const long code = std::lround(motion[t]);
            if (code < 0 || code > 2 || motion[t] != (double)code) {
                log_error(log, "data file '%s': tag_motion[%ld] = %g is not 0 (moves), 1 (fixed) or 2 (slides)",
                          data_file_path(data), t, motion[t]);
                return false;
            }
            tag_motion.push_back((cfd::TagMotion)code);
        }
        self.motion = std::make_unique<cfd::MovingMesh>(*self.solver, elements, element_index.data(), faces,
                                                        face_index.data(), tag_of_face.data(), tag_motion, (int)n,
                                                        phi.data());
        // the forces on the surface that moves (the walls; a verification's moving far field too)
        wall_tags.clear();
        for (long t = 0; t < tags; t++)
            if (tag_motion[t] == cfd::TagMotion::moves) wall_tags.push_back((int)t);
    }
    self.wall = cfd::make_modal_wall(*self.solver, wall_tags, (int)n, phi.data(), dnormal.data());
    self.wall.moving_mesh = self.motion != nullptr;
    return true;
}

bool declare(Cfd& self, UnitBuilder* b, const DataFile* data, const Logger* log) {
    double rho, a_inf, length, step, cfl, tolerance;
    long max_inner, renormalize;
    if (data_file_reals(data, "rho", 1, &rho, log) != 0 || data_file_reals(data, "a_inf", 1, &a_inf, log) != 0 ||
        data_file_reals(data, "length_scale", 1, &length, log) != 0 ||
        data_file_reals(data, "step_size", 1, &step, log) != 0 ||
        data_file_reals(data, "inner_cfl", 1, &cfl, log) != 0 ||
        data_file_reals(data, "inner_tolerance", 1, &tolerance, log) != 0 ||
        data_file_integer(data, "inner_max_iterations", 1, 100000, &max_inner, log) != 0 ||
        data_file_integer(data, "renormalize", 0, 1, &renormalize, log) != 0)
        return false;
    const double inf = HUGE_VAL, tiny = 1e-300;
    if (aero_interface_declare(b, self.n, rho, &self.aero) != 0) return false;
    self.vr_a_inf = unit_add_real(b, "a_inf", CAUSALITY_PARAMETER, VARIABILITY_FIXED, a_inf, tiny, inf);
    self.vr_length = unit_add_real(b, "length_scale", CAUSALITY_PARAMETER, VARIABILITY_FIXED, length, tiny, inf);
    self.vr_step = unit_add_real(b, "step_size", CAUSALITY_PARAMETER, VARIABILITY_FIXED, step, tiny, inf);
    self.vr_cfl = unit_add_real(b, "inner_cfl", CAUSALITY_PARAMETER, VARIABILITY_FIXED, cfl, tiny, inf);
    self.vr_tolerance = unit_add_real(b, "inner_tolerance", CAUSALITY_PARAMETER, VARIABILITY_TUNABLE, tolerance, tiny, 1.0);
    self.vr_max_inner = unit_add_integer(b, "inner_max_iterations", CAUSALITY_PARAMETER, VARIABILITY_TUNABLE,
                                         (int)max_inner, 1, 100000, nullptr);
    self.vr_renormalize = unit_add_integer(b, "renormalize_normals", CAUSALITY_PARAMETER, VARIABILITY_FIXED,
                                           (int)renormalize, 0, 1, nullptr);
    self.vr_inner = unit_add_integer(b, "inner_iterations", CAUSALITY_OUTPUT, VARIABILITY_DISCRETE, 0, 0, 100000, nullptr);
    self.vr_drop = unit_add_real(b, "inner_residual_drop", CAUSALITY_OUTPUT, VARIABILITY_DISCRETE, 0.0, 0.0, inf);
    self.vr_evaluations = unit_add_integer(b, "residual_evaluations", CAUSALITY_OUTPUT, VARIABILITY_DISCRETE, 0, 0,
                                           2000000000, nullptr);
    const int refs[] = {self.vr_a_inf, self.vr_length,    self.vr_step,      self.vr_cfl,  self.vr_tolerance,
                        self.vr_max_inner, self.vr_renormalize, self.vr_inner, self.vr_drop, self.vr_evaluations};
    for (int r : refs)
        if (r < 0) return false;
    const size_t flow = (size_t)self.flow_size(), levels = self.motion ? 3 * (size_t)self.n : 0;
    unit_set_internal_size(b, 4 * flow + 1 + levels);
    // named for the generic layer's checks
    if (unit_name_internal(b, 0, flow, "flow Q(k)") != 0 || unit_name_internal(b, flow, flow, "flow Q(k-1)") != 0 ||
        unit_name_internal(b, 2 * flow, flow, "pending flow") != 0 ||
        unit_name_internal(b, 3 * flow, flow, "preconditioner's linearization flow") != 0 ||
        unit_name_internal(b, 4 * flow, 1, "steps since the linearization") != 0)
        return false;
    if (levels && (unit_name_internal(b, 4 * flow + 1, self.n, "mesh q(k)") != 0 ||
                   unit_name_internal(b, 4 * flow + 1 + self.n, self.n, "mesh q(k-1)") != 0 ||
                   unit_name_internal(b, 4 * flow + 1 + 2 * self.n, self.n, "pending mesh q") != 0))
        return false;
    return true;
}

void* load(UnitBuilder* b, const DataFile* data, const Logger* log) {
    return aeroarma::guarded_load("cfd", log, [&]() -> void* {
        auto self = std::make_unique<Cfd>();
        if (!build_solver(*self, data, log) || !declare(*self, b, data, log)) return nullptr;
        return self.release();
    });
}

void unload(void* self) { delete static_cast<Cfd*>(self); }

int initialize(void* p, UnitState* s, const Logger* log) {
    auto* self = static_cast<Cfd*>(p);
    // Q_{-1} = Q_{-2} = the initial flow: at rest before t_0, an exact history, so every step is BDF2
    std::memcpy(self->current(s), self->steady.data(), self->flow_size() * sizeof(double));
    std::memcpy(self->previous(s), self->steady.data(), self->flow_size() * sizeof(double));
    std::memcpy(self->pending(s), self->steady.data(), self->flow_size() * sizeof(double));
    std::memcpy(self->linearization(s), self->steady.data(), self->flow_size() * sizeof(double));
    *self->steps_since_linearization(s) = 0.0;
    self->warned_cap = false;
    const double* v = s->values;
    if (self->motion) {  // at rest before t_0, as the flow
        for (int level = 0; level < 3; level++) std::fill(self->mesh_q(s, level), self->mesh_q(s, level) + self->n, 0.0);
        log_event(log, "cfd: moving mesh; amplitude limits (the largest |q_i| that keeps every cell positive): %s",
                  amplitude_limits(*self, v[self->vr_length]).c_str());
    }
    log_event(log, "cfd: %dD, %ld nodes, %d modes, Mach %g, rho %g kg/m^3, a_inf %g m/s, length scale %g m, step %g s "
              "(%g flow times), inner (%s): cfl %g, tolerance %g, cap %d", self->dim, self->nodes, self->n,
              self->mach, v[self->aero.rho], v[self->vr_a_inf], v[self->vr_length],
              v[self->vr_step], v[self->vr_step] * v[self->vr_a_inf] / v[self->vr_length], self->inner_solver.c_str(), v[self->vr_cfl],
              v[self->vr_tolerance], (int)v[self->vr_max_inner]);
    return 0;
}

void forces(Cfd* self, UnitState* s) {
    std::vector<double> fa(self->n);
    cfd::generalized_forces(self->wall, *self->solver, self->gamma, fa.data());
    const double* v = s->values;
    const double scale = v[self->aero.rho] * v[self->vr_a_inf] * v[self->vr_a_inf] * std::pow(v[self->vr_length], self->dim - 1);
    for (int k = 0; k < self->n; k++) s->values[self->aero.fa + k] = scale * fa[k];
}

// the mesh's levels for the step to q (SI) in the mesh's lengths (q / length_scale); false (logged,
// the q and the limits named) if a level inverts an element
bool move_mesh(Cfd* self, UnitState* s, double dt, const Logger* log) {
    const double* v = s->values;
    const double length = v[self->vr_length];
    std::vector<double> levels[3];
    const double* from[3] = {self->mesh_q(s, 1), self->mesh_q(s, 0), v + self->aero.q};
    for (int l = 0; l < 3; l++)
        for (int k = 0; k < self->n; k++) levels[l].push_back(from[l][k] / length);
    try {
        self->motion->set_step(*self->solver, dt, levels[0].data(), levels[1].data(), levels[2].data());
    } catch (const cfd::MeshError& e) {
        std::string q;
        for (int k = 0; k < self->n; k++) q += (k ? ", " : "") + std::to_string(v[self->aero.q + k]);
        log_error(log, "cfd: t = %g s: the mesh cannot take q = (%s): %s; the amplitude limits are %s", s->time, q.c_str(),
                  e.what(), amplitude_limits(*self, length).c_str());
        return false;
    } catch (const std::exception& e) {  // nothing may cross into the C layer
        log_error(log, "cfd: t = %g s: moving the mesh: %s", s->time, e.what());
        return false;
    }
    return true;
}

int compute_outputs(void* p, UnitState* s, const Logger* log) {
    auto* self = static_cast<Cfd*>(p);
    double* v = s->values;  // finite: the FMI layer refuses non-finite inputs (fmi2SetReal)
    const double dt = v[self->vr_step] * v[self->vr_a_inf] / v[self->vr_length];
    if (self->motion) {
        if (!move_mesh(self, s, dt, log)) return -1;
    } else {
        std::vector<double> normal, velocity;
        cfd::wall_motion(self->wall, v + self->aero.q, v + self->aero.qdot, 1.0 / v[self->vr_a_inf],
                         v[self->vr_renormalize] != 0.0, normal, velocity);
        self->solver->set_wall_motion(normal.data(), velocity.data());
    }
    cfd::InnerControls controls;
    controls.cfl = v[self->vr_cfl], controls.tolerance = v[self->vr_tolerance];
    controls.max_iterations = (int)v[self->vr_max_inner];
    cfd::StepReport r;
    try {
        r = cfd::dual_time_step(*self->solver, dt, self->current(s), self->previous(s), controls, self->linearization(s));
    } catch (const std::exception& e) {
        log_error(log, "cfd: t = %g s: %s", s->time, e.what());
        return -1;
    }
    if (r.status != 0) {
        log_error(log, "cfd: t = %g s: the inner iterations diverged (non-physical state at node %ld in inner iteration "
                  "%d, residual %.3e from %.3e); the flow of the last step is kept", s->time, r.bad_node, r.iterations,
                  r.last_residual, r.first_residual);
        return -1;
    }
    std::memcpy(self->pending(s), self->solver->state().data(), self->flow_size() * sizeof(double));
    if (self->motion)  // the pending mesh level goes with the pending flow: only a finished step sets either
        std::copy(v + self->aero.q, v + self->aero.q + self->n, self->mesh_q(s, 2));
    v[self->vr_inner] = r.iterations;
    v[self->vr_evaluations] = (double)r.residual_evaluations;
    v[self->vr_drop] = r.first_residual > 0.0 ? r.last_residual / r.first_residual : 0.0;
    if (!r.converged && !self->warned_cap)
        log_warning(log, "cfd: t = %g s: the inner iterations reached the cap of %d with the residual fallen only to "
                    "%.2e of its first value (tolerance %g); further such steps are not reported", s->time, r.iterations,
                    v[self->vr_drop], controls.tolerance);
    self->warned_cap = self->warned_cap || !r.converged;
    log_event(log, "cfd: t = %g s: %d inner iterations (%d linear), %ld residual evaluations, residual %.3e -> %.3e",
              s->time, r.iterations, r.linear_iterations, r.residual_evaluations, r.first_residual, r.last_residual);
    forces(self, s);
    return 0;
}

int do_step(void* p, UnitState* s, double h, const Logger* log) {
    auto* self = static_cast<Cfd*>(p);
    const double step = s->values[self->vr_step];
    if (std::fabs(h - step) > 1e-9 * step) {
        log_error(log, "cfd: communicationStepSize = %.17g, but the unit's step_size is %.17g (set it as a parameter)",
                  h, step);
        return -1;
    }
    const size_t bytes = self->flow_size() * sizeof(double);
    std::memcpy(self->previous(s), self->current(s), bytes);
    std::memcpy(self->current(s), self->pending(s), bytes);
    if (self->motion) {
        std::copy(self->mesh_q(s, 0), self->mesh_q(s, 0) + self->n, self->mesh_q(s, 1));
        std::copy(self->mesh_q(s, 2), self->mesh_q(s, 2) + self->n, self->mesh_q(s, 0));
    }
    cfd::advance_linearization(self->flow_size(), self->current(s), self->krylov_lag, self->linearization(s),
                               self->steps_since_linearization(s));
    return 0;
}

int depends(const void* p, int output_vr, int input_vr) {
    const auto* self = static_cast<const Cfd*>(p);
    // fa and the step's inner-iteration report come from the step to the wall at q, qdot
    const int on = AERO_ON_Q | AERO_ON_QDOT;
    if (output_vr == self->vr_inner || output_vr == self->vr_drop || output_vr == self->vr_evaluations) return aero_is_input(&self->aero, input_vr, on);
    return aero_depends(&self->aero, output_vr, input_vr, on);
}

}  // namespace

extern "C" const UnitApi unit_api = {"cfd", load, unload, initialize, compute_outputs, do_step, depends};
