// newton_krylov.hpp: one Newton-Krylov iteration on (V / dtau + dR/dq) dq = -R, the nonlinear
// solver of the "newton_krylov" inner solver. The residual's own Jacobian is applied by one-sided
// differences of R (matrix-free), with the limiter held at the base state's values (it is not
// differentiable); FGMRES (krylov.hpp) solves to Eisenstat and Walker's forcing terms, right-
// preconditioned by the caller's approximate inverse (the sweeps on a first-order Jacobian).
//
// FGMRES works in the per-volume scaling the convergence is measured in: the operator D^-1 A
// (D = diag V) and the preconditioner M^-1 D, so that D^-1 A M^-1 D is similar to A M^-1.
#pragma once

#include <algorithm>
#include <vector>

#include "iteration_report.hpp"
#include "krylov.hpp"

namespace cfd {

// Eisenstat and Walker's second choice (SIAM J. Sci. Comput. 17, 1996; gamma 0.9, alpha 2) with its
// safeguards, capped by `largest`, which is also the first term of a new problem; never below half
// the reduction still wanted (norm: the scaled residual's; density: the reported one).
class EisenstatWalker {
  public:
    explicit EisenstatWalker(double largest) : largest_(largest) {}
    void restart() { previous_norm_ = -1.0, target_ = 0.0; }  // a new nonlinear problem
    // the density residual the iterations aim at (0: none)
    void set_target(double density) { target_ = density; }
    double next(double norm, double density) {
        double forcing = largest_;
        if (previous_norm_ > 0.0) {
            const double ratio = norm / previous_norm_;
            forcing = 0.9 * ratio * ratio;
            const double safeguard = 0.9 * previous_forcing_ * previous_forcing_;
            if (safeguard > 0.1) forcing = std::max(forcing, safeguard);
            forcing = std::min(forcing, largest_);
        }
        if (target_ > 0.0 && density > 0.0) forcing = std::min(largest_, std::max(forcing, 0.5 * target_ / density));
        previous_norm_ = norm, previous_forcing_ = forcing;
        return forcing;
    }

  private:
    double largest_;
    double previous_norm_ = -1.0, previous_forcing_ = 0.0, target_ = 0.0;
};

// What Newton-Krylov iterates on: V unknowns per node and their residual R.
template <int V>
class NewtonProblem {
  public:
    virtual ~NewtonProblem() = default;
    virtual long nodes() const = 0;
    // q: the products move it, the iteration puts it back
    virtual std::vector<double>& unknowns() = 0;
    virtual const std::vector<double>& residual() const = 0;
    // per node: the volume (the scaling), the spectral radius of the last evaluation (V / dtau = radius / cfl)
    virtual const std::vector<double>& volume() const = 0;
    virtual const std::vector<double>& spectral_radius() const = 0;
    virtual bool residual_current() const = 0;  // residual() belongs to unknowns()
    virtual void evaluate_residual() = 0;
    virtual double residual_norm() const = 0;  // the density residual per unit volume, the one reported
    virtual void unknowns_restored() = 0;      // unknowns() was put back: residual() is not its own
    virtual bool hold_limiter(bool hold) = 0;  // returns whether it was held
    // the preconditioner's operator at the unknowns, and its approximate inverse: out ~ M^-1 rhs
    virtual void assemble_preconditioner(double cfl) = 0;
    virtual void precondition(const double* rhs, double* out) = 0;
    // the step update() adds to the unknowns, unless that makes them non-physical (then kept)
    virtual double* increment() = 0;
    virtual IterationReport update(double residual) = 0;
    // the largest relative change of the positive quantities (density, pressure) the step dq makes
    virtual double largest_relative_change(const double* dq) const = 0;
};

template <int V>
class NewtonKrylov {
  public:
    NewtonKrylov(int krylov_dimension, double krylov_forcing) : dimension_(krylov_dimension), forcing_(krylov_forcing) {}
    // The residual after the update is evaluated (the next iteration's base, and the convergence
    // test of dual time stepping).
    IterationReport iterate(NewtonProblem<V>& problem, double cfl);
    void restart() { forcing_.restart(); }
    void set_target(double density) { forcing_.set_target(density); }
    size_t memory_bytes() const;

    // a Newton step far from the solution (the steady start) may change the flow by more than it can
    // be trusted for: it is shortened so that no density or pressure changes by more than a fifth,
    // and halved while it is not physical
    static constexpr double kLargestChange = 0.2;
    static constexpr int kHalvings = 4;

  private:
    int dimension_;
    EisenstatWalker forcing_;
    // the products' base state and residual, the operator's pseudo-time diagonal, FGMRES's vectors
    std::vector<double> base_state_, base_residual_, pseudo_time_, krylov_rhs_, newton_step_, precondition_rhs_;
    KrylovWorkspace krylov_;
};

}  // namespace cfd
