// newton_krylov.hpp: Eisenstat and Walker's forcing terms; Newton-Krylov on a problem of the test's
// own (R_i = V_i (q_i^3 - c_i) per unknown, positive unknowns) converges quadratically, and a step
// that would change an unknown by more than a fifth is shortened.
#include <utility>

#include "check.hpp"
#include "newton_krylov.hpp"

using namespace cfd;
using namespace cfd::test;

constexpr int V = 4;  // as many unknowns per node as the 2D Euler equations (the instantiated NewtonKrylov)

class Cubic final : public NewtonProblem<V> {
  public:
    explicit Cubic(long n) : n_(n), q_(V * n, 1.0), r_(V * n), c_(V * n), volume_(n), radius_(n, 1.0), dq_(V * n) {
        for (long i = 0; i < n; i++) volume_[i] = 1.0 + 0.1 * i;
        for (long k = 0; k < V * n; k++) c_[k] = 1.5 + 0.5 * std::sin(k);
    }
    long nodes() const override { return n_; }
    std::vector<double>& unknowns() override { return q_; }
    const std::vector<double>& residual() const override { return r_; }
    const std::vector<double>& volume() const override { return volume_; }
    const std::vector<double>& spectral_radius() const override { return radius_; }
    bool residual_current() const override { return current_; }
    void evaluate_residual() override {
        for (long k = 0; k < V * n_; k++) r_[k] = volume_[k / V] * (q_[k] * q_[k] * q_[k] - c_[k]);
        current_ = true;
        evaluations++;
    }
    double residual_norm() const override {
        double sum = 0.0;
        for (long k = 0; k < V * n_; k++) sum += (r_[k] / volume_[k / V]) * (r_[k] / volume_[k / V]);
        return std::sqrt(sum / n_);
    }
    void unknowns_restored() override { current_ = false; }
    bool hold_limiter(bool hold) override { return std::exchange(held, hold); }
    void assemble_preconditioner(double cfl) override {  // the exact Jacobian, diagonal here
        jacobian_.resize(V * n_);
        for (long k = 0; k < V * n_; k++) jacobian_[k] = radius_[k / V] / cfl + volume_[k / V] * 3.0 * q_[k] * q_[k];
    }
    void precondition(const double* rhs, double* out) override {
        for (long k = 0; k < V * n_; k++) out[k] = rhs[k] / jacobian_[k];
    }
    double* increment() override { return dq_.data(); }
    IterationReport update(double residual) override {
        IterationReport report;
        report.residual = residual;
        for (long k = 0; k < V * n_; k++)
            if (!(q_[k] + dq_[k] > 0.0)) return report.status = 1, report.bad_node = k / V, report;
        for (long k = 0; k < V * n_; k++) q_[k] += dq_[k];
        current_ = false;
        return report;
    }
    double largest_relative_change(const double* dq) const override {
        double largest = 0.0;
        for (long k = 0; k < V * n_; k++) largest = std::max(largest, std::fabs(dq[k]) / q_[k]);
        return largest;
    }
    bool held = false;
    long evaluations = 0;

  private:
    long n_;
    std::vector<double> q_, r_, c_, volume_, radius_, dq_, jacobian_;
    bool current_ = false;
};

int main() {
    {
        EisenstatWalker forcing(0.1);
        check(forcing.next(1.0, 1.0) == 0.1, "the first forcing term is the largest");
        check_below("then 0.9 (|r_k| / |r_k-1|)^2", std::fabs(forcing.next(0.1, 0.1) - 0.9 * 0.01), 1e-17);
        check(forcing.next(0.5, 0.5) == 0.1, "capped by the largest");
        forcing.restart();
        forcing.set_target(1e-3);
        check(forcing.next(1.0, 1.0) == 0.1, "a new problem starts again from the largest");
        check_below("never below half the reduction still wanted", std::fabs(forcing.next(0.01, 1e-2) - 0.05), 1e-17);
    }
    Cubic problem(6);
    NewtonKrylov<V> newton(10, 0.1);
    std::vector<double> history;
    for (int k = 0; k < 8; k++) {
        const IterationReport r = newton.iterate(problem, 1e12);
        check(r.status == 0 && r.linear_iterations >= 1 && !problem.held, "iteration " + std::to_string(k) + ": a step taken, the limiter released", r.residual_after);
        history.push_back(r.residual_after);
        if (r.residual_after < 1e-13) break;
    }
    check(history.back() < 1e-13, "converged to round-off", history.back(), 1e-13);
    // quadratic at the end: the last steps square the residual (to a constant)
    const size_t m = history.size();
    check(m >= 3 && history[m - 2] < 10.0 * history[m - 3] * history[m - 3], "quadratic convergence", history[m - 2]);
    {  // from q = 10, ten times the roots: Newton's step of a third is cut to a fifth
        Cubic far(2);
        for (double& q : far.unknowns()) q = 10.0;
        NewtonKrylov<V> again(10, 0.1);
        const IterationReport r = again.iterate(far, 1e12);
        check(r.status == 0 && r.relaxation < 1.0 && std::fabs(far.unknowns()[0] - 8.0) < 1.0, "a large step shortened", r.relaxation);
    }
    return summary();
}
