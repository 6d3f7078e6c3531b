#include "unsteady.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cfd {

namespace {

// positive density and pressure at every node (V values each), finite values
bool physical(int dim, int V, const std::vector<double>& q) {
    for (size_t i = 0; i < q.size(); i += V) {
        double kinetic = 0.0;
        for (int a = 0; a < dim; a++) kinetic += q[i + 1 + a] * q[i + 1 + a];
        const double energy = q[i + dim + 1] - 0.5 * kinetic / q[i];  // p / (gamma - 1)
        if (!(q[i] > 0.0) || !(energy > 0.0) || !std::isfinite(energy)) return false;
    }
    return true;
}

}  // namespace

StepReport dual_time_step(SteadySolver& solver, double dt, const double* q_n, const double* q_nm1,
                          const InnerControls& controls, const double* linearization) {
    if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("physical time step dt = " + std::to_string(dt) + ": must be > 0");
    if (controls.max_iterations < 1 || !(controls.cfl > 0.0) || !(controls.tolerance > 0.0))
        throw std::invalid_argument("inner iterations: cap " + std::to_string(controls.max_iterations) + ", cfl " +
                                    std::to_string(controls.cfl) + ", tolerance " + std::to_string(controls.tolerance) +
                                    ": must all be > 0");
    static const double bdf1[3] = {1.0, -1.0, 0.0}, bdf2[3] = {1.5, -2.0, 0.5};
    solver.set_linearization(linearization);
    solver.set_time_derivative(dt, q_nm1 ? bdf2 : bdf1, q_n, q_nm1);
    solver.set_state(q_n);
    if (q_nm1) {  // the linear extrapolation 2 q_n - q_nm1 as the first guess, if it is physical
        std::vector<double> guess(solver.state().size());
        for (size_t i = 0; i < guess.size(); i++) guess[i] = 2.0 * q_n[i] - q_nm1[i];
        if (physical(solver.mesh().dim, solver.variables(), guess)) solver.set_state(guess.data());
    }
    StepReport report;
    const long evaluations = solver.residual_evaluations();
    for (int k = 0; k < controls.max_iterations; k++) {
        const IterationReport r = solver.iterate(controls.cfl);
        if (k == 0) {
            report.first_residual = r.residual;
            solver.set_newton_target(controls.tolerance * r.residual);
        }
        report.iterations = k + 1;
        report.linear_iterations += r.linear_iterations;
        if (r.status != 0 || !std::isfinite(r.residual)) {
            report.last_residual = r.residual;
            report.status = 1;
            report.bad_node = r.bad_node;
            break;
        }
        // Newton-Krylov evaluates the residual after its update; the sweeps report the one before,
        // which their update only improves
        const bool after = !std::isnan(r.residual_after);
        report.last_residual = after ? r.residual_after : r.residual;
        if (report.last_residual <= controls.floor ||
            ((k > 0 || after) && report.last_residual <= controls.tolerance * report.first_residual)) {
            report.converged = true;
            break;
        }
    }
    report.residual_evaluations = solver.residual_evaluations() - evaluations;
    solver.set_time_derivative(0.0, bdf1, nullptr, nullptr);
    return report;
}

void advance_linearization(long size, const double* committed, int lag, double* linearization, double* steps_since) {
    if (lag < 1) throw std::invalid_argument("krylov_lag = " + std::to_string(lag) + ": must be >= 1");
    *steps_since += 1.0;
    if (*steps_since >= lag) {
        std::copy(committed, committed + size, linearization);
        *steps_since = 0.0;
    }
}

ModalWall make_modal_wall(const SteadySolver& solver, const std::vector<int>& wall_tags, int modes, const double* phi,
                          const double* dnormal) {
    const DualMesh& mesh = solver.mesh();
    if (modes < 1) throw std::invalid_argument("modal wall: " + std::to_string(modes) + " modes, must be >= 1");
    ModalWall wall;
    wall.dim = mesh.dim;
    wall.modes = modes;
    const long nb = (long)mesh.boundary.size();
    const int D = mesh.dim;
    wall.normal.resize(D * nb);
    wall.wall.resize(nb);
    for (long k = 0; k < nb; k++) {
        const BoundaryNode& b = mesh.boundary[k];
        for (int a = 0; a < D; a++) wall.normal[D * k + a] = b.normal[a];
        wall.wall[k] = 0;
        for (int tag : wall_tags) wall.wall[k] |= b.tag == tag;
    }
    const long size = nb * modes * D;
    wall.phi.assign(phi, phi + size);
    wall.dnormal.assign(dnormal, dnormal + size);
    for (long i = 0; i < size; i++)
        if (!std::isfinite(wall.phi[i]) || !std::isfinite(wall.dnormal[i]))
            throw std::invalid_argument("modal wall: " + std::string(std::isfinite(wall.phi[i]) ? "dnormal" : "phi") +
                                        " of boundary entry " + std::to_string(i / (modes * D)) + ", mode " +
                                        std::to_string(i / D % modes) + " is not finite");
    return wall;
}

void wall_motion(const ModalWall& wall, const double* q, const double* qdot, double velocity_scale, bool renormalize,
                 std::vector<double>& normal, std::vector<double>& velocity) {
    const int D = wall.dim, N = wall.modes;
    const long nb = wall.entries();
    normal = wall.normal;
    velocity.assign(D * nb, 0.0);
    for (long k = 0; k < nb; k++) {
        if (!wall.wall[k]) continue;
        double area = 0.0;
        for (int a = 0; a < D; a++) area += wall.normal[D * k + a] * wall.normal[D * k + a];
        area = std::sqrt(area);
        double turned[3] = {0.0, 0.0, 0.0}, length = 0.0;
        for (int a = 0; a < D; a++) {
            double n = wall.normal[D * k + a] / area, v = 0.0;
            for (int m = 0; m < N; m++) {
                const long at = (k * N + m) * D + a;
                n += q[m] * wall.dnormal[at];
                v += qdot[m] * wall.phi[at];
            }
            turned[a] = n;
            length += n * n;
            velocity[D * k + a] = velocity_scale * v;
        }
        const double scale = renormalize ? area / std::sqrt(length) : area;
        for (int a = 0; a < D; a++) normal[D * k + a] = scale * turned[a];
    }
}

void generalized_forces(const ModalWall& wall, const SteadySolver& solver, double gamma, double* fa) {
    const int D = wall.dim, N = wall.modes, V = solver.variables();
    const DualMesh& mesh = solver.mesh();
    const std::vector<double>& q = solver.state();
    for (int m = 0; m < N; m++) fa[m] = 0.0;
    for (long k = 0; k < wall.entries(); k++) {  // in the boundary list's fixed order
        if (!wall.wall[k]) continue;
        const double* s = &q[V * mesh.boundary[k].node];
        double kinetic = 0.0;
        for (int a = 0; a < D; a++) kinetic += s[1 + a] * s[1 + a];
        const double gauge = (gamma - 1.0) * (s[D + 1] - 0.5 * kinetic / s[0]) - 1.0 / gamma;
        const double* normal = wall.moving_mesh ? mesh.boundary[k].normal.data() : &wall.normal[D * k];
        for (int m = 0; m < N; m++) {
            double normal_shape = 0.0;
            for (int a = 0; a < D; a++) normal_shape += normal[a] * wall.phi[(k * N + m) * D + a];
            fa[m] += gauge * normal_shape;  // the mesh's boundary normal points out of the fluid: -n0
        }
    }
}

}  // namespace cfd
