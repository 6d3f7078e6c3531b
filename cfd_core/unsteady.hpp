// unsteady.hpp: time accuracy for the Euler solver, and the modal wall that drives it.
//
//   dual time stepping   one physical step solves R*(q) = V (c0 q + c1 q_n + c2 q_nm1) / dt + R(q) = 0
//                        by implicit pseudo-time iterations (the steady solver's, with c0 V / dt added
//                        to its operator); BDF2 (3/2, -2, 1/2), or BDF1 (1, -1, 0) when there is no
//                        second level (a start without history: its O(dt^2) local error keeps
//                        BDF2's order; a start from a steady flow has the exact history q_nm1 = q_n)
//   modal wall           the transpiration wall of DESIGN.md from generalized coordinates: per wall
//                        entry the area-weighted normal A0 (n0 + sum_k q_k dn_k) (optionally
//                        renormalized to the area A0) and the velocity sum_k phi_k qdot_k
//   generalized forces   fa_k = - sum_wall (p - p_inf) A0 (n0 . phi_k), gauge pressure, A0 n0 the
//                        undeformed face, n0 into the fluid (the dual mesh's boundary normals point
//                        out of the fluid, -n0); on a moving mesh (moving_mesh.hpp) A n the face as
//                        it is now
//
// Everything is in the solver's units (rho_inf = 1, a_inf = 1, lengths of the mesh); the FMU scales.
#pragma once

#include <vector>

#include "solver.hpp"

namespace cfd {

struct InnerControls {
    double cfl = 1000.0;      // pseudo-time CFL of the inner iterations
    double tolerance = 1e-2;  // stop when the unsteady density residual fell this much from the step's first
    double floor = 1e-10;     // ... or below this (a flow at rest: round-off would never meet the tolerance)
    int max_iterations = 30;  // the cap
};

struct StepReport {
    int iterations = 0;
    // of R*, density, per unit volume: the first before any update; the last before the last update
    // (the sweeps) or after it (Newton-Krylov, which evaluates it)
    double first_residual = 0.0, last_residual = 0.0;
    bool converged = false;
    int linear_iterations = 0;      // FGMRES iterations (newton_krylov)
    long residual_evaluations = 0;  // of R, all of them: the step's cost in one unit for both solvers
    int status = 0;  // 0 ok; 1 non-physical state (the solver keeps the last good iterate)
    long bad_node = -1;
};

// One physical step of size dt from q_n (and q_nm1, or nullptr for BDF1), from the first guess
// 2 q_n - q_nm1 (q_n for BDF1, or if that guess is not physical); the solver's state is q_{n+1} on
// return. The wall motion must already be set for t_{n+1}. linearization: the flow Newton-Krylov's
// preconditioner is assembled at (SteadySolver::set_linearization; nullptr: the step's first iterate).
StepReport dual_time_step(SteadySolver& solver, double dt, const double* q_n, const double* q_nm1,
                          const InnerControls& controls, const double* linearization = nullptr);

// The linearization's schedule (cfd.fmu, TimeMarching): after each committed step, steps_since grows
// by one, and at lag steps the committed flow becomes the linearization and steps_since is 0 again.
void advance_linearization(long size, const double* committed, int lag, double* linearization, double* steps_since);

struct ModalWall {
    int dim = 2, modes = 0;
    std::vector<double> normal;     // per boundary entry: A0 n0 (dim)
    std::vector<char> wall;         // per boundary entry: 1 on a wall
    std::vector<double> phi;        // per entry and mode: displacement per unit q (dim)
    std::vector<double> dnormal;    // per entry and mode: the change of the unit normal per unit q (dim)
    bool moving_mesh = false;       // the forces on the mesh's boundary normals now (moved), not A0 n0
    long entries() const { return (long)wall.size(); }
};

// phi and dnormal hold boundary entries x modes x dim values (the caller's duty: the FMU and the
// master check the record sizes); checks their finiteness and throws std::invalid_argument naming
// the record, the entry and the mode.
ModalWall make_modal_wall(const SteadySolver& solver, const std::vector<int>& wall_tags, int modes, const double* phi,
                          const double* dnormal);

// The wall's normals and velocities for the solver (set_wall_motion's layout); velocity_scale
// multiplies sum phi_k qdot_k (1 / a_inf for dimensional qdot).
void wall_motion(const ModalWall& wall, const double* q, const double* qdot, double velocity_scale, bool renormalize,
                 std::vector<double>& normal, std::vector<double>& velocity);

// fa_k (modes values) from the solver's current state, in the solver's units.
void generalized_forces(const ModalWall& wall, const SteadySolver& solver, double gamma, double* fa);

}  // namespace cfd
