// unsteady.hpp: a physical step from a converged flow with the wall at rest keeps the flow; the
// linearization's schedule; the modal wall's motion (normals turned, velocities) and its
// generalized forces (none in a uniform stream at p_inf); bad shapes refused with the entry named.
#include "check.hpp"
#include "meshes.hpp"
#include "unsteady.hpp"

using namespace cfd;
using namespace cfd::test;

int main() {
    auto solver = make_solver(rectangle(12, 6, 2.0, 1.0, 0.1).dual(), {"wall", "farfield"},
                              make_config({{"mach", 0.5}, {"alpha_deg", 2.0}, {"inner_solver", "newton_krylov"}}));
    for (int k = 0; k < 60; k++) {
        if (k == 15) solver->freeze_limiter(true);
        solver->iterate(std::min(1e4, 2.0 * std::pow(1.3, k)));
    }
    const std::vector<double> steady = solver->state();
    const long nb = (long)solver->mesh().boundary.size();
    std::vector<double> phi(nb * 1 * 2, 0.0), dnormal(nb * 1 * 2, 0.0);
    for (long k = 0; k < nb; k++) phi[2 * k + 1] = -1.0, dnormal[2 * k] = 0.5;  // plunge down; a turn
    const ModalWall wall = make_modal_wall(*solver, {0}, 1, phi.data(), dnormal.data());
    std::vector<double> normal, velocity;
    const double rest = 0.0;
    wall_motion(wall, &rest, &rest, 1.0, false, normal, velocity);
    solver->set_wall_motion(normal.data(), velocity.data());
    InnerControls controls;
    controls.floor = 1e-12;
    const StepReport r = dual_time_step(*solver, 0.1, steady.data(), steady.data(), controls);
    check(r.status == 0 && r.converged, "a step with the wall at rest converges", r.last_residual);
    check_below("and keeps the steady flow", max_difference(solver->state(), steady, steady.size()), 1e-9);
    {  // q = 0.1, qdot = 2: walls turned by 0.1 dnormal, moving at 2 phi; other entries untouched
        const double q = 0.1, qdot = 2.0;
        wall_motion(wall, &q, &qdot, 1.0, false, normal, velocity);
        double turned = 0.0, moving = 0.0, others = 0.0;
        for (long k = 0; k < nb; k++) {
            const BoundaryNode& b = solver->mesh().boundary[k];
            const double area = std::hypot(b.normal[0], b.normal[1]);
            if (b.tag == 0) {
                turned = std::fmax(turned, std::fabs(normal[2 * k] - (b.normal[0] + 0.05 * area)));
                moving = std::fmax(moving, std::fabs(velocity[2 * k + 1] + 2.0));
            } else {
                others = std::fmax(others, std::fabs(normal[2 * k] - b.normal[0]) + std::fabs(velocity[2 * k + 1]));
            }
        }
        check_below("wall normals turned by q dnormal (area-weighted)", turned, 1e-15);
        check_below("wall velocities qdot phi", moving, 0.0);
        check_below("other entries untouched", others, 0.0);
    }
    {
        std::vector<double> committed(4, 1.0), linearization(4, 0.0);
        double since = 0.0;
        int copies = 0;
        for (int step = 1; step <= 7; step++) {
            committed.assign(4, step);
            advance_linearization(4, committed.data(), 3, linearization.data(), &since);
            copies += linearization[0] == step;
        }
        check(copies == 2 && linearization[0] == 6.0 && since == 1.0, "linearized again every 3 steps");
        check_throws("a lag of 0", "krylov_lag = 0: must be >= 1", [&] { advance_linearization(4, committed.data(), 0, linearization.data(), &since); });
    }
    {  // a uniform stream at p_inf exerts no generalized force
        auto uniform = make_solver(rectangle(4, 4).dual(), {"wall", "farfield"}, make_config({{"mach", 0.5}}));
        std::vector<double> shape(uniform->mesh().boundary.size() * 2, 1.0);
        const ModalWall w = make_modal_wall(*uniform, {0}, 1, shape.data(), shape.data());
        double fa = 1.0;
        generalized_forces(w, *uniform, 1.4, &fa);
        check_below("no force at p_inf", std::fabs(fa), 1e-16);
        shape[3] = std::nan("");
        check_throws("a shape that is not finite", "phi of boundary entry 1, mode 0 is not finite",
                     [&] { make_modal_wall(*uniform, {0}, 1, shape.data(), shape.data()); });
    }
    return summary();
}
