// cfd_api.cpp: a C interface to the steady solver for the master (ctypes). Every function returns 0
// on success or -1 with the reason in `error` (never throws across the boundary).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <vector>

#include "boundary.hpp"
#include "moving_mesh.hpp"
#include "solver.hpp"
#include "unsteady.hpp"

#define CFD_API extern "C" __attribute__((visibility("default")))

namespace {

void report(char* error, size_t size, const char* text) {
    if (error && size) std::snprintf(error, size, "%s", text);
}

template <class Body>
int guarded(char* error, size_t size, Body&& body) {
    try {
        body();
        return 0;
    } catch (const std::exception& e) {
        report(error, size, e.what());
    } catch (...) {
        report(error, size, "unknown error");
    }
    return -1;
}

}  // namespace

// elements: n_elements x element_nodes (dual_mesh.hpp: dim + 1, or 4 in 2D for quadrilaterals);
// kinds[tag]: the code of the tag's boundary condition (boundary.hpp: 0 wall, 1 far field, 2 symmetry);
// the solver's options by their names in config.hpp (cfd::option_names), option k a choice named
// choices[k] if that is not null, else the number numbers[k]; options not passed keep their defaults.
CFD_API int cfd_create(int dim, long n_nodes, const double* x, long n_elements, const long* elements, int element_nodes,
                       long n_faces, const long* faces, const int* face_tags, int n_tags, const int* kinds, int n_options,
                       const char* const* names, const char* const* choices, const double* numbers, void** solver,
                       char* error, size_t error_size) {
    *solver = nullptr;
    return guarded(error, error_size, [&] {
        if (!x || !elements || !faces || !face_tags || !kinds || (n_options > 0 && (!names || !choices || !numbers)))
            throw std::invalid_argument("a null pointer was passed to cfd_create");
        cfd::NamedOptions options;
        for (int k = 0; k < n_options; k++) {
            if (!names[k]) throw std::invalid_argument("option " + std::to_string(k) + " of cfd_create has no name");
            if (choices[k]) options.emplace_back(names[k], std::string(choices[k]));
            else options.emplace_back(names[k], numbers[k]);
        }
        const cfd::Config config = cfd::make_config(options);
        cfd::DualMesh mesh = cfd::build_dual_mesh(dim, n_nodes, x, n_elements, elements, n_faces, faces, face_tags,
                                                    element_nodes);
        const std::vector<std::string> conditions = cfd::boundary_condition_names();
        std::vector<std::string> tag_conditions;
        for (int t = 0; t < n_tags; t++) {
            if (kinds[t] < 0 || kinds[t] >= (int)conditions.size())
                throw std::invalid_argument("boundary kind " + std::to_string(kinds[t]));
            tag_conditions.push_back(conditions[kinds[t]]);
        }
        *solver = cfd::make_solver(std::move(mesh), tag_conditions, config).release();
    });
}

CFD_API void cfd_free(void* solver) { delete static_cast<cfd::SteadySolver*>(solver); }

// One implicit iteration; status 1 (and bad_node) if the update would be non-physical (the state is kept);
// linear_iterations: FGMRES's (0 for the sweeps alone).
CFD_API int cfd_iterate(void* solver, double cfl, double* residual, int* status, long* bad_node, int* linear_iterations,
                        char* error, size_t error_size) {
    return guarded(error, error_size, [&] {
        const cfd::IterationReport r = static_cast<cfd::SteadySolver*>(solver)->iterate(cfl);
        *residual = r.residual;
        *linear_iterations = r.linear_iterations;
        *status = r.status;
        *bad_node = r.bad_node;
    });
}

CFD_API int cfd_explicit_step(void* solver, double cfl, double* residual, int* status, long* bad_node, char* error,
                              size_t error_size) {
    return guarded(error, error_size, [&] {
        const cfd::IterationReport r = static_cast<cfd::SteadySolver*>(solver)->explicit_step(cfl);
        *residual = r.residual;
        *status = r.status;
        *bad_node = r.bad_node;
    });
}

CFD_API int cfd_evaluate_residual(void* solver, double* residual_out, char* error, size_t error_size) {
    return guarded(error, error_size, [&] {
        auto* s = static_cast<cfd::SteadySolver*>(solver);
        s->evaluate_residual();
        std::memcpy(residual_out, s->residual().data(), s->residual().size() * sizeof(double));
    });
}

CFD_API void cfd_get_state(void* solver, double* q) {
    const auto& state = static_cast<cfd::SteadySolver*>(solver)->state();
    std::memcpy(q, state.data(), state.size() * sizeof(double));
}

CFD_API void cfd_set_state(void* solver, const double* q) { static_cast<cfd::SteadySolver*>(solver)->set_state(q); }

CFD_API int cfd_set_wall_motion(void* solver, const double* normal, const double* velocity, char* error, size_t error_size) {
    return guarded(error, error_size, [&] { static_cast<cfd::SteadySolver*>(solver)->set_wall_motion(normal, velocity); });
}

CFD_API int cfd_set_wall_distance(void* solver, const double* distance, char* error, size_t error_size) {
    return guarded(error, error_size, [&] { static_cast<cfd::SteadySolver*>(solver)->set_wall_distance(distance); });
}

// the equations per node: dim + 2, and one more for model "rans" (SA's nt)
CFD_API int cfd_variables(void* solver) { return static_cast<cfd::SteadySolver*>(solver)->variables(); }

CFD_API long cfd_residual_evaluations(void* solver) {
    return static_cast<cfd::SteadySolver*>(solver)->residual_evaluations();
}

CFD_API long cfd_memory_bytes(void* solver) {
    return (long)static_cast<cfd::SteadySolver*>(solver)->memory_bytes();
}

CFD_API void cfd_freeze_limiter(void* solver, int frozen) {
    static_cast<cfd::SteadySolver*>(solver)->freeze_limiter(frozen != 0);
}

CFD_API void cfd_residual_norms(void* solver, double* out) { static_cast<cfd::SteadySolver*>(solver)->residual_norms(out); }

// The dual mesh's geometry: volumes (n_nodes), and the boundary nodes (node, tag, normal[3]) in order.
CFD_API long cfd_boundary_count(void* solver) {
    return (long)static_cast<cfd::SteadySolver*>(solver)->mesh().boundary.size();
}

CFD_API void cfd_geometry(void* solver, double* volume, long* boundary_node, int* boundary_tag, double* boundary_normal) {
    const cfd::DualMesh& mesh = static_cast<cfd::SteadySolver*>(solver)->mesh();
    std::memcpy(volume, mesh.volume.data(), mesh.volume.size() * sizeof(double));
    for (size_t b = 0; b < mesh.boundary.size(); b++) {
        boundary_node[b] = mesh.boundary[b].node;
        boundary_tag[b] = mesh.boundary[b].tag;
        for (int k = 0; k < 3; k++) boundary_normal[3 * b + k] = mesh.boundary[b].normal[k];
    }
}

// ---- time accuracy and the modal wall ----

CFD_API void cfd_get_limiter(void* solver, double* phi) {
    const auto& limiter = static_cast<cfd::SteadySolver*>(solver)->limiter();
    std::memcpy(phi, limiter.data(), limiter.size() * sizeof(double));
}

CFD_API void cfd_set_limiter(void* solver, const double* phi) { static_cast<cfd::SteadySolver*>(solver)->set_limiter(phi); }

// One physical step (q_nm1 NULL: BDF1); report = iterations (inner, then FGMRES's), first and last residual,
// converged, status, bad node.
CFD_API int cfd_dual_time_step(void* solver, double dt, const double* q_n, const double* q_nm1, double cfl,
                               double tolerance, double floor, int max_iterations, const double* linearization,
                               int* iterations, double* residuals, int* converged, int* status, long* bad_node,
                               char* error, size_t error_size) {
    return guarded(error, error_size, [&] {
        cfd::InnerControls controls;
        controls.cfl = cfl, controls.tolerance = tolerance, controls.floor = floor;
        controls.max_iterations = max_iterations;
        const cfd::StepReport r =
            cfd::dual_time_step(*static_cast<cfd::SteadySolver*>(solver), dt, q_n, q_nm1, controls, linearization);
        iterations[0] = r.iterations, iterations[1] = r.linear_iterations;
        residuals[0] = r.first_residual, residuals[1] = r.last_residual;
        *converged = r.converged, *status = r.status, *bad_node = r.bad_node;
    });
}

CFD_API int cfd_advance_linearization(long size, const double* committed, int lag, double* linearization,
                                      double* steps_since, char* error, size_t error_size) {
    return guarded(error, error_size,
                   [&] { cfd::advance_linearization(size, committed, lag, linearization, steps_since); });
}

CFD_API int cfd_modal_wall_create(void* solver, int n_wall_tags, const int* wall_tags, int modes, const double* phi,
                                  const double* dnormal, void** wall, char* error, size_t error_size) {
    *wall = nullptr;
    return guarded(error, error_size, [&] {
        const std::vector<int> tags(wall_tags, wall_tags + n_wall_tags);
        *wall = new cfd::ModalWall(cfd::make_modal_wall(*static_cast<cfd::SteadySolver*>(solver), tags, modes, phi, dnormal));
    });
}

CFD_API void cfd_modal_wall_free(void* wall) { delete static_cast<cfd::ModalWall*>(wall); }

CFD_API void cfd_apply_modal_motion(void* solver, void* wall, const double* q, const double* qdot,
                                    double velocity_scale, int renormalize) {
    std::vector<double> normal, velocity;
    cfd::wall_motion(*static_cast<cfd::ModalWall*>(wall), q, qdot, velocity_scale, renormalize != 0, normal, velocity);
    static_cast<cfd::SteadySolver*>(solver)->set_wall_motion(normal.data(), velocity.data());
}

CFD_API void cfd_generalized_forces(void* solver, void* wall, double gamma, double* fa) {
    cfd::generalized_forces(*static_cast<cfd::ModalWall*>(wall), *static_cast<cfd::SteadySolver*>(solver), gamma, fa);
}

// The moving mesh's amplitude limits (mesh_modes.hpp) of the solver's mesh at rest: elements, faces and
// tags as cfd_create took them; tag_motion per tag (0 moves with the modes, 1 fixed, 2 slides);
// displacement per boundary entry, mode and axis in mesh lengths per unit q; limits (modes values, 1e12
// for none) in q.
CFD_API int cfd_amplitude_limits(void* solver, long n_elements, const long* elements, long n_faces, const long* faces,
                                 const int* face_tags, int n_tags, const int* tag_motion, int modes,
                                 const double* displacement, double* limits, char* error, size_t error_size) {
    return guarded(error, error_size, [&] {
        std::vector<cfd::TagMotion> motion;
        for (int t = 0; t < n_tags; t++) {
            if (tag_motion[t] < 0 || tag_motion[t] > 2) throw std::invalid_argument("tag_motion " + std::to_string(tag_motion[t]));
            motion.push_back((cfd::TagMotion)tag_motion[t]);
        }
        const cfd::SteadySolver& s = *static_cast<cfd::SteadySolver*>(solver);
        const cfd::MovingMesh moving(s, n_elements, elements, n_faces, faces, face_tags, motion, modes, displacement);
        const std::vector<double>& found = moving.limits();
        std::copy(found.begin(), found.end(), limits);
    });
}
