#include "solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Dense>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "bfloat16.hpp"
#include "boundary.hpp"
#include "krylov.hpp"

namespace cfd {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Venkatakrishnan's limiter function for a change `delta` against the allowed bound `bound`.
inline double venkatakrishnan(double bound, double delta, double epsilon2) {
    const double num = (bound * bound + epsilon2) * delta + 2.0 * delta * delta * bound;
    const double den = bound * bound + 2.0 * delta * delta + bound * delta + epsilon2;
    return num / (den * delta);
}

template <int D>
class Solver final : public SteadySolver {
    static constexpr int V = D + 2;
    using S = State<D>;
    using Mat = Eigen::Matrix<double, V, V, Eigen::RowMajor>;

  public:
    Solver(DualMesh mesh, const std::vector<std::string>& tag_conditions, const Config& config)
        : mesh_(std::move(mesh)), config_(config) {
        gas_.gamma = config.gamma;
        check_config(config);
        flux_ = riemann_solver<D>(config.flux);
        for (const std::string& name : tag_conditions) {
            conditions_.push_back(boundary_condition<D>(name));
            if (!conditions_.back())
                throw std::invalid_argument("boundary condition '" + name + "': must be " + one_of(boundary_condition_names()));
        }
        for (const BoundaryNode& b : mesh_.boundary)
            if (b.tag < 0 || b.tag >= (int)conditions_.size())
                throw std::invalid_argument("boundary tag " + std::to_string(b.tag) + " has no kind");
        const long n = mesh_.n_nodes, ne = mesh_.n_edges();
        // free stream: rho = 1, p = 1/gamma (so a = 1), velocity mach at alpha in the x-y (2D) or x-z (3D) plane
        const double alpha = config.alpha_deg * kPi / 180.0;
        w_inf_.fill(0.0);
        w_inf_[0] = 1.0;
        w_inf_[1] = config.mach * std::cos(alpha);
        w_inf_[D] = config.mach * std::sin(alpha);
        w_inf_[V - 1] = 1.0 / gas_.gamma;
        const S q_inf = conservative<D>(w_inf_, gas_);
        q_.resize(V * n);
        for (long i = 0; i < n; i++)
            for (int v = 0; v < V; v++) q_[V * i + v] = q_inf[v];
        w_.resize(V * n);
        residual_.assign(V * n, 0.0);
        gradient_.assign(V * D * n, 0.0);
        limiter_.assign(V * n, 1.0);
        edge_flux_.resize(V * ne);
        edge_radius_.resize(ne);
        radius_.resize(n);
        build_incidence();
        if (config.gradient == "least_squares") build_least_squares();
        epsilon2_.resize(n);  // (K h)^3 with h the cell's size, volume^(1/D)
        for (long i = 0; i < n; i++) epsilon2_[i] = std::pow(config.venkatakrishnan_k * std::pow(mesh_.volume[i], 1.0 / D), 3);
        sound_.resize(n);
        diagonal_.resize(n);
        dq_.resize(V * n);
        dq_previous_.resize(V * n);
        build_blocks();
    }

    IterationReport iterate(double cfl) override {
        // Newton needs a residual it can differentiate: while the limiter is live the iterations are
        // the sweeps' (the steady start), from its freezing on (and at first order) Newton's
        if (config_.inner_solver == "newton_krylov" && (limiter_frozen_ || config_.order == 1))
            return newton_krylov_iterate(cfl);
        evaluate_residual();
        const double residual = density_norm();
        upwind_jacobian_ = false;
        assemble_jacobian(cfl);
        sweep_solve(residual_.data(), -1.0);
        return update(residual);
    }

    IterationReport explicit_step(double cfl) override {
        evaluate_residual();
        const double residual = density_norm();
        const long n = mesh_.n_nodes;
        for (long i = 0; i < n; i++)  // dq = -dt / V R, dt / V = CFL / (sum of spectral radii)
            for (int v = 0; v < V; v++) dq_[V * i + v] = -cfl / radius_[i] * residual_[V * i + v];
        return update(residual);
    }

    // One Newton-Krylov iteration on (V / dtau + dR/dq) dq = -R: the second-order residual's own
    // Jacobian applied by one-sided differences of R, with the limiter held at the base state's values
    // (the limiter is not differentiable; a live one is updated between iterations). FGMRES works in
    // the per-volume scaling the convergence is measured in: the operator D^-1 A (D = diag V) and the
    // preconditioner M^-1 D, so that D^-1 A M^-1 D is similar to A M^-1. The residual after the update
    // is evaluated (the next iteration's base, and the convergence test of dual time stepping).
    IterationReport newton_krylov_iterate(double cfl) {
        if (!residual_current_) evaluate_residual();
        const double residual = density_norm();
        upwind_jacobian_ = config_.krylov_preconditioner != "rusanov";
        assemble_jacobian(cfl);
        const long n = mesh_.n_nodes, size = V * n;
        base_state_ = q_;
        base_residual_ = residual_;
        pseudo_time_.resize(n);
        krylov_rhs_.resize(size);
        newton_step_.resize(size);
        precondition_rhs_.resize(size);
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) {
            pseudo_time_[i] = radius_[i] / cfl;
            for (int v = 0; v < V; v++) krylov_rhs_[V * i + v] = -residual_[V * i + v] / mesh_.volume[i];
        }
        auto dot = [size](const double* a, const double* b) { return chunked_dot(size, a, b); };
        const double forcing = forcing_term(std::sqrt(dot(krylov_rhs_.data(), krylov_rhs_.data())), residual);
        const double state_norm = std::sqrt(dot(base_state_.data(), base_state_.data()));
        const bool was_frozen = limiter_frozen_;
        limiter_frozen_ = true;
        auto apply = [&](const double* z, double* out) {
            const double z_norm = std::sqrt(dot(z, z));
            if (!(z_norm > 0.0)) {
                std::fill(out, out + size, 0.0);
                return;
            }
            // the difference step: sqrt(machine epsilon) relative to the state (Knoll & Keyes 2004)
            const double h = 1.4901161193847656e-8 * (1.0 + state_norm) / z_norm;
#pragma omp parallel for schedule(static)
            for (long i = 0; i < size; i++) q_[i] = base_state_[i] + h * z[i];
            evaluate_residual();
#pragma omp parallel for schedule(static)
            for (long i = 0; i < n; i++)
                for (int v = 0; v < V; v++) {
                    const long c = V * i + v;
                    out[c] = ((residual_[c] - base_residual_[c]) / h + pseudo_time_[i] * z[c]) / mesh_.volume[i];
                }
        };
        // (with the Rusanov form the sweeps read the primitive state and spectral radii of the last
        // product's evaluation: a perturbation of 1e-8, which FGMRES's flexibility absorbs)
        auto precondition = [&](const double* r, double* out) {
#pragma omp parallel for schedule(static)
            for (long i = 0; i < n; i++)
                for (int v = 0; v < V; v++) precondition_rhs_[V * i + v] = mesh_.volume[i] * r[V * i + v];
            sweep_solve(precondition_rhs_.data(), 1.0);
            std::copy(dq_.begin(), dq_.end(), out);
        };
        const KrylovReport krylov = fgmres(size, krylov_rhs_.data(), newton_step_.data(), config_.krylov_dimension,
                                           forcing, apply, precondition, dot, krylov_);
        limiter_frozen_ = was_frozen;
        q_ = base_state_;
        residual_current_ = false;  // residual_ is the last product's
        if (krylov.failed && krylov.iterations == 0) {  // not even one direction: no step to take
            IterationReport failed;
            failed.residual = residual;
            failed.status = 1;
            return failed;
        }
        // a Newton step far from the solution (the steady start) may change the flow by more than
        // it can be trusted for: it is shortened so that no density or pressure changes by more than
        // a fifth, and halved while it is not physical
        const double shortened = std::min(1.0, kLargestChange / largest_relative_change(newton_step_));
        IterationReport report;
        for (int halving = 0; halving <= kHalvings; halving++) {
            const double relaxation = std::ldexp(shortened, -halving);
#pragma omp parallel for schedule(static)
            for (long i = 0; i < size; i++) dq_[i] = relaxation * newton_step_[i];
            report = update(residual);
            report.relaxation = relaxation;
            if (report.status == 0) break;
        }
        report.linear_iterations = krylov.iterations;
        report.forcing = forcing;
        if (report.status == 0) {
            evaluate_residual();
            report.residual_after = density_norm();
        }
        return report;
    }

    static constexpr double kLargestChange = 0.2;
    static constexpr int kHalvings = 4;

    // max over nodes of |d rho| / rho and |d p| / p (p to first order in dq), for the step dq
    double largest_relative_change(const std::vector<double>& dq) const {
        const long n = mesh_.n_nodes;
        double largest = 0.0;
        const double g1 = gas_.gamma - 1.0;
#pragma omp parallel for schedule(static) reduction(max : largest)
        for (long i = 0; i < n; i++) {
            const double* q = &q_[V * i];
            const double* d = &dq[V * i];
            const double rho = q[0];
            double kinetic = 0.0, dkinetic = 0.0;  // |m|^2 / (2 rho) and its change
            for (int a = 0; a < D; a++) kinetic += q[1 + a] * q[1 + a], dkinetic += q[1 + a] * d[1 + a] / rho;
            kinetic *= 0.5 / rho;
            dkinetic -= kinetic * d[0] / rho;
            const double p = g1 * (q[V - 1] - kinetic), dp = g1 * (d[V - 1] - dkinetic);
            largest = std::max(largest, std::max(std::fabs(d[0]) / rho, std::fabs(dp) / p));
        }
        return largest;
    }

    // Eisenstat and Walker's second choice (SIAM J. Sci. Comput. 17, 1996; gamma 0.9, alpha 2) with
    // its safeguards, capped by krylov_forcing, which is also the first term of a new problem; never
    // below half the reduction still wanted (norm: the scaled residual's; density: the reported one).
    double forcing_term(double norm, double density) {
        double forcing = config_.krylov_forcing;
        if (previous_norm_ > 0.0) {
            const double ratio = norm / previous_norm_;
            forcing = 0.9 * ratio * ratio;
            const double safeguard = 0.9 * previous_forcing_ * previous_forcing_;
            if (safeguard > 0.1) forcing = std::max(forcing, safeguard);
            forcing = std::min(forcing, config_.krylov_forcing);
        }
        if (newton_target_ > 0.0 && density > 0.0) forcing = std::min(config_.krylov_forcing, std::max(forcing, 0.5 * newton_target_ / density));
        previous_norm_ = norm, previous_forcing_ = forcing;
        return forcing;
    }

    // q += dq, unless that makes a state non-physical (then q is kept and the lowest such node reported)
    IterationReport update(double residual) {
        IterationReport report;
        report.residual = residual;
        const long n = mesh_.n_nodes;
        long bad_node = n;
#pragma omp parallel for schedule(static) reduction(min : bad_node)
        for (long i = 0; i < n; i++) {
            S q;
            for (int v = 0; v < V; v++) q[v] = q_[V * i + v] + dq_[V * i + v];
            const S w = primitive<D>(q, gas_);
            bool bad = !(w[0] > 0.0) || !(w[V - 1] > 0.0);
            for (int v = 0; v < V; v++) bad = bad || !std::isfinite(q[v]);
            if (bad) bad_node = std::min(bad_node, i);
        }
        if (bad_node < n) {
            report.status = 1;
            report.bad_node = bad_node;
            return report;
        }
#pragma omp parallel for schedule(static)
        for (long i = 0; i < V * n; i++) q_[i] += dq_[i];
        residual_current_ = false;
        return report;
    }

    void residual_norms(double* out) const override {
        const long n = mesh_.n_nodes;
        for (int v = 0; v < V; v++) {
            double sum = 0.0;
            for (long i = 0; i < n; i++) {
                const double r = residual_[V * i + v] / mesh_.volume[i];
                sum += r * r;
            }
            out[v] = std::sqrt(sum / n);
        }
    }

    const std::vector<double>& state() const override { return q_; }
    void set_state(const double* q) override {
        std::copy(q, q + q_.size(), q_.begin());
        residual_current_ = false;
    }
    const std::vector<double>& residual() const override { return residual_; }
    const DualMesh& mesh() const override { return mesh_; }
    void freeze_limiter(bool frozen) override {
        limiter_frozen_ = frozen;
        residual_current_ = false;
    }
    long residual_evaluations() const override { return residual_evaluations_; }
    void set_newton_target(double residual) override { newton_target_ = residual; }
    void set_linearization(const double* q) override {
        if (q == nullptr) {
            if (!linearization_.empty()) edges_current_ = false;
            linearization_.clear();
        } else if (linearization_.size() != q_.size() || !std::equal(q, q + q_.size(), linearization_.begin())) {
            linearization_.assign(q, q + q_.size());
            edges_current_ = false;
        }
    }

    void set_wall_motion(const double* normal, const double* velocity) override {
        const size_t nb = mesh_.boundary.size();
        wall_normal_.assign(normal, normal + D * nb);
        wall_velocity_.assign(velocity, velocity + D * nb);
        residual_current_ = false;
    }

    void set_time_derivative(double dt, const double* c, const double* q_n, const double* q_nm1) override {
        if (!(dt >= 0.0) || !std::isfinite(dt)) throw std::invalid_argument("physical time step " + std::to_string(dt));
        time_step_ = dt;
        residual_current_ = false;
        previous_norm_ = -1.0;  // a new nonlinear problem: Eisenstat-Walker starts again
        newton_target_ = 0.0;
        if (linearization_.empty()) edges_current_ = false;
        if (dt == 0.0) {
            time_levels_.clear();
            return;
        }
        const size_t size = q_.size();
        time_levels_.resize(size);
        for (int k = 0; k < 3; k++) time_coefficients_[k] = c[k];
        for (size_t i = 0; i < size; i++)  // the old levels enter only through c1 q_n + c2 q_nm1
            time_levels_[i] = c[1] * q_n[i] + (c[2] != 0.0 ? c[2] * q_nm1[i] : 0.0);
    }

    const std::vector<double>& limiter() const override { return limiter_; }
    void set_limiter(const double* phi) override {
        std::copy(phi, phi + limiter_.size(), limiter_.begin());
        limiter_frozen_ = true;
        residual_current_ = false;
    }

    size_t memory_bytes() const override {
        auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
        size_t total = bytes(mesh_.x) + bytes(mesh_.edges) + bytes(mesh_.edge_normal) + bytes(mesh_.volume) +
                       bytes(mesh_.boundary);
        for (const auto* v : {&q_, &w_, &residual_, &gradient_, &limiter_, &edge_flux_, &edge_radius_, &radius_, &dq_, &dq_previous_,
                              &epsilon2_, &sound_, &edge_weight_, &boundary_flux_, &wall_normal_, &wall_velocity_, &time_levels_})
            total += bytes(*v);
        for (const auto* v : {&base_state_, &base_residual_, &pseudo_time_, &krylov_rhs_, &newton_step_, &precondition_rhs_})
            total += bytes(*v);
        for (const auto& v : krylov_.basis) total += bytes(v);
        for (const auto& v : krylov_.directions) total += bytes(v);
        total += bytes(neighbour_block_) + bytes(edge_entries_) + bytes(own_block_) + bytes(linearization_);
        return total + bytes(incidence_start_) + bytes(incidence_edge_) + bytes(incidence_other_) +
               bytes(incidence_sign_) + bytes(lsq_inverse_) + bytes(diagonal_) + bytes(boundary_jacobian_) + bytes(block_start_);
    }

    void evaluate_residual() override {
        const long n = mesh_.n_nodes, ne = mesh_.n_edges();
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) {
            const S w = primitive<D>(node_state(i), gas_);
            for (int v = 0; v < V; v++) w_[V * i + v] = w[v];
            sound_[i] = sound_speed<D>(w, gas_);
        }
        if (config_.order == 2) {
            gradients();
            if (!limiter_frozen_) limit();
        }
#pragma omp parallel for schedule(static)
        for (long e = 0; e < ne; e++) edge(e);
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) {  // gather in the fixed order of the incidence list
            double r[V] = {};
            double radius = 0.0;
            for (long k = incidence_start_[i]; k < incidence_start_[i + 1]; k++) {
                const long e = incidence_edge_[k];
                const double sign = incidence_sign_[k];
                for (int v = 0; v < V; v++) r[v] += sign * edge_flux_[V * e + v];
                radius += edge_radius_[e];
            }
            for (int v = 0; v < V; v++) residual_[V * i + v] = r[v];
            radius_[i] = radius;
        }
        boundary_residual();
        if (time_step_ > 0.0) {
#pragma omp parallel for schedule(static)
            for (long i = 0; i < n; i++) {
                const double scale = mesh_.volume[i] / time_step_;
                for (int v = 0; v < V; v++)
                    residual_[V * i + v] += scale * (time_coefficients_[0] * q_[V * i + v] + time_levels_[V * i + v]);
            }
        }
        residual_evaluations_++;
        residual_current_ = true;
    }

  private:
    DualMesh mesh_;
    std::vector<BoundaryCondition<D>> conditions_;  // per boundary tag
    Config config_;
    Gas gas_;
    RiemannSolver<D> flux_ = nullptr;
    bool limiter_frozen_ = false;
    bool residual_current_ = false;  // residual_ belongs to q_ (and the wall, limiter and time levels)
    long residual_evaluations_ = 0;
    // newton_krylov: the base state and residual of the products, the operator's pseudo-time
    // diagonal, FGMRES's vectors and storage, and the last scaled residual norm (Eisenstat-Walker)
    std::vector<double> base_state_, base_residual_, pseudo_time_, krylov_rhs_, newton_step_, precondition_rhs_;
    KrylovWorkspace krylov_;
    // The upwind operator's off-diagonal blocks in the incidence list's order: entry k of node i (edge
    // e to node j) holds d R_i / d q_j, column-major, in bfloat16 (a preconditioner needs no more,
    // and the sweeps, which read these blocks in turn, are bound by memory traffic)
    std::vector<uint16_t> neighbour_block_;
    std::vector<long> edge_entries_;  // per edge: the incidence entries of its first node, then its second's
    std::vector<Mat> own_block_;      // per node: the edges' part of d R_i / d q_i
    bool upwind_jacobian_ = false;    // the operator assembled: the upwind first-order Jacobian (Newton-Krylov's)
    bool edges_current_ = false;      // neighbour_block_ belongs to this physical step, or to linearization_
    std::vector<double> linearization_;  // the flow of set_linearization (empty: none)
    double previous_norm_ = -1.0, previous_forcing_ = 0.0, newton_target_ = 0.0;
    S w_inf_{};
    std::vector<double> q_, w_, residual_, gradient_, limiter_, edge_flux_, edge_radius_, radius_, dq_, dq_previous_;
    std::vector<double> epsilon2_, sound_;  // the limiter's epsilon^2 per node; the speed of sound per node
    std::vector<double> edge_weight_;      // the least-squares weight of each edge
    std::vector<double> boundary_flux_;    // per boundary entry: its flux and spectral radius
    std::vector<double> wall_normal_, wall_velocity_;  // per boundary entry (walls): transpiration
    double time_step_ = 0.0;                 // the physical step of dual time stepping (0: steady)
    double time_coefficients_[3] = {1.0, -1.0, 0.0};
    std::vector<double> time_levels_;        // c1 q_n + c2 q_nm1
    // per node i, its edges in a fixed order: edge, the other node, +1 if i is the edge's first node
    std::vector<long> incidence_start_;
    std::vector<int32_t> incidence_edge_, incidence_other_;
    std::vector<int8_t> incidence_sign_;
    std::vector<Eigen::Matrix<double, D, D>> lsq_inverse_;
    std::vector<Mat> diagonal_;  // inverted diagonal blocks of the implicit operator
    std::vector<Mat> boundary_jacobian_;  // per boundary entry, the derivative of its flux
    std::vector<long> block_start_;  // the Gauss-Seidel blocks: nodes [block_start_[b], block_start_[b + 1])

    S node_state(long i) const {
        S q;
        for (int v = 0; v < V; v++) q[v] = q_[V * i + v];
        return q;
    }
    S node_primitive(long i) const {
        S w;
        for (int v = 0; v < V; v++) w[v] = w_[V * i + v];
        return w;
    }
    Vec<D> edge_normal(long e) const {
        Vec<D> n;
        for (int k = 0; k < D; k++) n[k] = mesh_.edge_normal[D * e + k];
        return n;
    }
    Vec<D> boundary_normal(const BoundaryNode& b) const {
        Vec<D> n;
        for (int k = 0; k < D; k++) n[k] = b.normal[k];
        return n;
    }

    void build_incidence() {
        const long n = mesh_.n_nodes, ne = mesh_.n_edges();
        std::vector<long> count(n + 1, 0);
        for (long e = 0; e < ne; e++) {
            count[mesh_.edges[2 * e] + 1]++;
            count[mesh_.edges[2 * e + 1] + 1]++;
        }
        for (long i = 0; i < n; i++) count[i + 1] += count[i];
        incidence_start_ = count;
        if (n > INT32_MAX || ne > INT32_MAX) throw std::invalid_argument("mesh too large for 32-bit indices");
        incidence_edge_.resize(2 * ne);
        incidence_other_.resize(2 * ne);
        incidence_sign_.resize(2 * ne);
        std::vector<long> fill(count.begin(), count.end() - 1);
        for (long e = 0; e < ne; e++) {
            const long i = mesh_.edges[2 * e], j = mesh_.edges[2 * e + 1];
            incidence_edge_[fill[i]] = (int32_t)e, incidence_other_[fill[i]] = (int32_t)j, incidence_sign_[fill[i]++] = 1;
            incidence_edge_[fill[j]] = (int32_t)e, incidence_other_[fill[j]] = (int32_t)i, incidence_sign_[fill[j]++] = -1;
        }
    }

    Vec<D> delta(long i, long j) const {
        Vec<D> d;
        for (int k = 0; k < D; k++) d[k] = mesh_.x[D * j + k] - mesh_.x[D * i + k];
        return d;
    }

    // Fixed blocks of consecutive nodes (RCM order keeps most edges inside a block); their number
    // does not depend on the thread count, so neither do the results.
    void build_blocks() {
        const long n = mesh_.n_nodes;
        const long blocks = std::min((long)config_.sweep_blocks, std::max(n, 1L));
        block_start_.resize(blocks + 1);
        for (long b = 0; b <= blocks; b++) block_start_[b] = b * n / blocks;
    }

    void build_least_squares() {
        const long n = mesh_.n_nodes, ne = mesh_.n_edges();
        edge_weight_.resize(ne);  // 1 / |x_j - x_i|^2
        for (long e = 0; e < ne; e++) {
            const Vec<D> d = delta(mesh_.edges[2 * e], mesh_.edges[2 * e + 1]);
            edge_weight_[e] = 1.0 / dot<D>(d, d);
        }
        lsq_inverse_.resize(n);
        for (long i = 0; i < n; i++) {
            Eigen::Matrix<double, D, D> M = Eigen::Matrix<double, D, D>::Zero();
            for (long k = incidence_start_[i]; k < incidence_start_[i + 1]; k++) {
                const Vec<D> d = delta(i, incidence_other_[k]);
                const double weight = 1.0 / dot<D>(d, d);
                for (int a = 0; a < D; a++)
                    for (int b = 0; b < D; b++) M(a, b) += weight * d[a] * d[b];
            }
            lsq_inverse_[i] = M.inverse();
        }
    }

    void gradients() {
        const long n = mesh_.n_nodes;
        const bool least_squares = config_.gradient == "least_squares";
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) {
            double g[V][D] = {};
            for (long k = incidence_start_[i]; k < incidence_start_[i + 1]; k++) {
                const long j = incidence_other_[k];
                if (least_squares) {
                    const Vec<D> d = delta(i, j);
                    const double weight = edge_weight_[incidence_edge_[k]];
                    for (int v = 0; v < V; v++) {
                        const double dw = w_[V * j + v] - w_[V * i + v];
                        for (int a = 0; a < D; a++) g[v][a] += weight * dw * d[a];
                    }
                } else {  // Green-Gauss on the dual: the face value is the edge average
                    const Vec<D> nn = edge_normal(incidence_edge_[k]);
                    const double sign = incidence_sign_[k];
                    for (int v = 0; v < V; v++) {
                        const double face = 0.5 * (w_[V * i + v] + w_[V * j + v]);
                        for (int a = 0; a < D; a++) g[v][a] += sign * face * nn[a];
                    }
                }
            }
            for (int v = 0; v < V; v++) {
                if (least_squares) {
                    Eigen::Matrix<double, D, 1> b;
                    for (int a = 0; a < D; a++) b(a) = g[v][a];
                    const Eigen::Matrix<double, D, 1> solved = lsq_inverse_[i] * b;
                    for (int a = 0; a < D; a++) gradient_[(V * i + v) * D + a] = solved(a);
                } else {
                    for (int a = 0; a < D; a++) gradient_[(V * i + v) * D + a] = g[v][a];
                }
            }
        }
        if (!least_squares) {  // the boundary faces of the dual cell, then divide by the volume
            for (const BoundaryNode& b : mesh_.boundary)
                for (int v = 0; v < V; v++)
                    for (int a = 0; a < D; a++) gradient_[(V * b.node + v) * D + a] += w_[V * b.node + v] * b.normal[a];
            for (long i = 0; i < n; i++)
                for (int c = 0; c < V * D; c++) gradient_[V * D * i + c] /= mesh_.volume[i];
        }
    }

    // Venkatakrishnan: per node and variable, phi = min over edges of f(bound, change). f exceeds 1
    // only for changes below its peak and falls monotonically beyond it, so the minimum is at the
    // largest increase and the largest decrease: two evaluations instead of one per edge.
    void limit() {
        const long n = mesh_.n_nodes;
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) {
            double lo[V], hi[V], up[V], down[V];
            for (int v = 0; v < V; v++) lo[v] = hi[v] = w_[V * i + v], up[v] = down[v] = 0.0;
            for (long k = incidence_start_[i]; k < incidence_start_[i + 1]; k++) {
                const long j = incidence_other_[k];
                const Vec<D> d = delta(i, j);
                for (int v = 0; v < V; v++) {
                    const double wj = w_[V * j + v];
                    lo[v] = std::min(lo[v], wj);
                    hi[v] = std::max(hi[v], wj);
                    double change = 0.0;
                    for (int a = 0; a < D; a++) change += 0.5 * gradient_[(V * i + v) * D + a] * d[a];
                    up[v] = std::max(up[v], change);
                    down[v] = std::min(down[v], change);
                }
            }
            for (int v = 0; v < V; v++) {
                const double wi = w_[V * i + v], epsilon2 = epsilon2_[i] * std::max(1.0, wi * wi);
                double phi = 1.0;
                if (up[v] > 0.0) phi = std::min(phi, venkatakrishnan(hi[v] - wi, up[v], epsilon2));
                if (down[v] < 0.0) phi = std::min(phi, venkatakrishnan(lo[v] - wi, down[v], epsilon2));
                limiter_[V * i + v] = phi;
            }
        }
    }

    // the state at the midpoint of edge (i, j), reconstructed from node i
    S reconstruct(long i, const Vec<D>& half) const {
        S w = node_primitive(i);
        if (config_.order == 2)
            for (int v = 0; v < V; v++) {
                double change = 0.0;
                for (int a = 0; a < D; a++) change += gradient_[(V * i + v) * D + a] * half[a];
                w[v] += limiter_[V * i + v] * change;
            }
        return w;
    }

    void edge(long e) {
        const long i = mesh_.edges[2 * e], j = mesh_.edges[2 * e + 1];
        const Vec<D> n = edge_normal(e);
        Vec<D> half = delta(i, j), back;
        for (int k = 0; k < D; k++) half[k] *= 0.5, back[k] = -half[k];
        S wL = reconstruct(i, half), wR = reconstruct(j, back);
        if (!(wL[0] > 0.0 && wL[V - 1] > 0.0 && wR[0] > 0.0 && wR[V - 1] > 0.0)) {
            wL = node_primitive(i);  // a reconstruction that is not physical falls back to first order
            wR = node_primitive(j);
        }
        const S f = flux_(wL, wR, n, gas_, config_.entropy_fix);
        for (int v = 0; v < V; v++) edge_flux_[V * e + v] = f[v];
        double un = 0.0;
        for (int k = 0; k < D; k++) un += 0.5 * (w_[V * i + 1 + k] + w_[V * j + 1 + k]) * n[k];
        edge_radius_[e] = std::fabs(un) + 0.5 * (sound_[i] + sound_[j]) * norm<D>(n);
    }

    double spectral_radius(const S& a, const S& b, const Vec<D>& n) const {
        double un = 0.0;
        for (int k = 0; k < D; k++) un += 0.5 * (a[1 + k] + b[1 + k]) * n[k];
        const double c = 0.5 * (sound_speed<D>(a, gas_) + sound_speed<D>(b, gas_));
        return std::fabs(un) + c * norm<D>(n);
    }

    // boundary entry k: a wall uses its (possibly turned) normal and its velocity, the transpiration
    // of DESIGN.md; by default the geometric normal and no motion
    S boundary_flux(long k, const S& w) const {
        const BoundaryNode& b = mesh_.boundary[k];
        const Vec<D> n = boundary_normal(b);
        const BoundaryData<D> data{gas_, w_inf_, flux_, config_.entropy_fix};
        if (wall_normal_.empty()) return conditions_[b.tag](w, n, nullptr, data);
        WallMotion<D> motion;
        for (int a = 0; a < D; a++) motion.normal[a] = wall_normal_[D * k + a], motion.velocity[a] = wall_velocity_[D * k + a];
        return conditions_[b.tag](w, n, &motion, data);
    }

    // the boundary fluxes in parallel, then added in the fixed order of the boundary list (a node
    // may have entries under several tags)
    void boundary_residual() {
        const long nb = (long)mesh_.boundary.size();
        boundary_flux_.resize((V + 1) * nb);
#pragma omp parallel for schedule(static)
        for (long k = 0; k < nb; k++) {
            const BoundaryNode& b = mesh_.boundary[k];
            const S w = node_primitive(b.node);
            const S f = boundary_flux(k, w);
            for (int v = 0; v < V; v++) boundary_flux_[(V + 1) * k + v] = f[v];
            boundary_flux_[(V + 1) * k + V] = spectral_radius(w, w, boundary_normal(b));
        }
        for (long k = 0; k < nb; k++) {
            const long i = mesh_.boundary[k].node;
            for (int v = 0; v < V; v++) residual_[V * i + v] += boundary_flux_[(V + 1) * k + v];
            radius_[i] += boundary_flux_[(V + 1) * k + V];
        }
    }

    double density_norm() const {
        double norms[V];
        residual_norms(norms);
        return norms[0];
    }

    static Mat to_mat(const Block<D>& block) { return Eigen::Map<const Mat>(block.data()); }

    // The first-order operator in Rusanov form: on edge e = (i, j) with spectral radius lambda,
    // dF/dq_i = (A_i + lambda I) / 2 and dF/dq_j = (A_j - lambda I) / 2. Only the diagonal blocks are
    // stored (inverted); the off-diagonal products are formed when needed (flux_jacobian_times), so
    // the operator costs no memory per edge.
    void assemble_jacobian(double cfl) {
        const long n = mesh_.n_nodes;
        if (upwind_jacobian_) {
            assemble_upwind_jacobian(cfl);
        } else {
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) {
            const S w = node_primitive(i);
            // V / dtau, plus c0 V / dt in dual time stepping
            const double physical = time_step_ > 0.0 ? time_coefficients_[0] * mesh_.volume[i] / time_step_ : 0.0;
            Mat block = Mat::Identity() * (radius_[i] / cfl + physical);
            Vec<D> closure{};
            double lambda = 0.0;
            for (long k = incidence_start_[i]; k < incidence_start_[i + 1]; k++) {
                const Vec<D> nn = edge_normal(incidence_edge_[k]);
                for (int a = 0; a < D; a++) closure[a] += incidence_sign_[k] * nn[a];
                lambda += edge_radius_[incidence_edge_[k]];
            }
            // sum over edges of (sign A_i(n_e) + lambda_e I) / 2, A linear in n
            block += 0.5 * to_mat(flux_jacobian<D>(w, closure, gas_)) + 0.5 * lambda * Mat::Identity();
            diagonal_[i] = block;
        }
        }
        // finite differences of the boundary functions, per entry in parallel, then added in the
        // boundary list's order (a node may have entries under several tags)
        const long nb = (long)mesh_.boundary.size();
        boundary_jacobian_.resize(nb);
#pragma omp parallel for schedule(static)
        for (long k = 0; k < nb; k++) {
            const S q = node_state(mesh_.boundary[k].node);
            const S f0 = boundary_flux(k, primitive<D>(q, gas_));
            for (int c = 0; c < V; c++) {
                S qp = q;
                const double h = 1e-7 * std::max(std::fabs(q[c]), 1e-3);
                qp[c] += h;
                const S f = boundary_flux(k, primitive<D>(qp, gas_));
                for (int r = 0; r < V; r++) boundary_jacobian_[k](r, c) = (f[r] - f0[r]) / h;
            }
        }
        for (long k = 0; k < nb; k++) diagonal_[mesh_.boundary[k].node] += boundary_jacobian_[k];
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) diagonal_[i] = diagonal_[i].inverse().eval();
    }

    // The Jacobian of the first-order scheme with the case's own flux (Roe or HLLC), by differences of
    // the flux function per edge: d F_e / d q_first and d F_e / d q_second, stored (2 blocks per edge).
    // Closer to the second-order residual's Jacobian than the Rusanov form, which over-damps the
    // entropy and shear waves by the speed of sound; used to precondition Newton-Krylov.
    // In dual time stepping the edge blocks are those of the step's first iterate (the flow moves
    // little within a step; FGMRES takes a preconditioner that lags), the diagonal is rebuilt.
    void assemble_upwind_jacobian(double cfl) {
        const long n = mesh_.n_nodes;
        if (time_step_ == 0.0) {  // steady: at each iterate, and a later linearization is assembled anew
            linearization_.clear();
            assemble_edge_jacobians(q_.data());
        } else if (!edges_current_) {
            assemble_edge_jacobians(linearization_.empty() ? q_.data() : linearization_.data());
        }
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) {
            const double physical = time_step_ > 0.0 ? time_coefficients_[0] * mesh_.volume[i] / time_step_ : 0.0;
            Mat block = Mat::Identity() * (radius_[i] / cfl + physical);
            diagonal_[i] = block + own_block_[i];
        }
    }

    void assemble_edge_jacobians(const double* flow) {
        const long ne = mesh_.n_edges();
        if (edge_entries_.empty()) {
            edge_entries_.resize(2 * ne);
            for (long k = 0; k < (long)incidence_edge_.size(); k++)
                edge_entries_[2 * incidence_edge_[k] + (incidence_sign_[k] > 0 ? 0 : 1)] = k;
        }
        std::vector<float> blocks(2 * ne * V * V);  // the assembly's, rounded to bfloat16 at its end
        edges_current_ = true;
#pragma omp parallel for schedule(static)
        for (long e = 0; e < ne; e++) {
            const Vec<D> normal = edge_normal(e);
            for (int side = 0; side < 2; side++) {
                const long i = mesh_.edges[2 * e + side], j = mesh_.edges[2 * e + 1 - side];
                S q, qj;
                for (int v = 0; v < V; v++) q[v] = flow[V * i + v], qj[v] = flow[V * j + v];
                const S wj = primitive<D>(qj, gas_);
                auto flux = [&](const S& w) { return side == 0 ? flux_(w, wj, normal, gas_, config_.entropy_fix)
                                                                : flux_(wj, w, normal, gas_, config_.entropy_fix); };
                // d F_e / d q_i enters the row of the other node j: with sign -1 if j is the second
                // node (side 0), +1 if the first
                float* block = &blocks[V * V * edge_entries_[2 * e + 1 - side]];
                const double sign = side == 0 ? -1.0 : 1.0;
                const S f0 = flux(primitive<D>(q, gas_));
                for (int c = 0; c < V; c++) {
                    S qp = q;
                    const double h = 1e-7 * std::max(std::fabs(q[c]), 1e-3);
                    qp[c] += h;
                    const S f = flux(primitive<D>(qp, gas_));
                    for (int r = 0; r < V; r++) block[V * c + r] = (float)(sign * (f[r] - f0[r]) / h);
                }
            }
        }
        // R_i = sum sign F_e: d R_i / d q_i of edge e is minus d R_j / d q_i, the entry of e at j
        own_block_.resize(mesh_.n_nodes);
#pragma omp parallel for schedule(static)
        for (long i = 0; i < mesh_.n_nodes; i++) {
            Mat own = Mat::Zero();
            for (long k = incidence_start_[i]; k < incidence_start_[i + 1]; k++) {
                const long e = incidence_edge_[k], mirror = edge_entries_[2 * e + (incidence_sign_[k] > 0 ? 1 : 0)];
                own -= Eigen::Map<const Eigen::Matrix<float, V, V>>(&blocks[V * V * mirror]).template cast<double>();
            }
            own_block_[i] = own;
        }
        neighbour_block_.resize(blocks.size());
#pragma omp parallel for schedule(static)
        for (long k = 0; k < (long)blocks.size(); k++) neighbour_block_[k] = to_bfloat16(blocks[k]);
    }

    // dq_i = D_i^-1 (-R_i - sum_j O_ij dq_j), O_ij dq_j = (sign A_j(n_e) dq_j - lambda_e dq_j) / 2;
    // dq_j is this sweep's value inside node i's block [lo, hi) and the previous sweep's outside it
    void relax(long i, long lo, long hi, const double* rhs_vector, double sign, long ahead) {
        Eigen::Matrix<double, V, 1> rhs;
        for (int v = 0; v < V; v++) rhs(v) = sign * rhs_vector[V * i + v];
        if (upwind_jacobian_)
            rhs -= stored_neighbour_products(i, lo, hi, ahead);
        else
            for (long k = incidence_start_[i]; k < incidence_start_[i + 1]; k++) {
                const long e = incidence_edge_[k], j = incidence_other_[k];
                const double* source = (j >= lo && j < hi) ? &dq_[V * j] : &dq_previous_[V * j];
                S dqj;
                for (int v = 0; v < V; v++) dqj[v] = source[v];
                const S Adq = flux_jacobian_times<D>(node_primitive(j), edge_normal(e), dqj, gas_);
                const double sign = incidence_sign_[k], lambda = edge_radius_[e];
                for (int v = 0; v < V; v++) rhs(v) -= 0.5 * (sign * Adq[v] - lambda * dqj[v]);
            }
        Eigen::Map<Eigen::Matrix<double, V, 1>> update(&dq_[V * i]);
        update = diagonal_[i] * rhs;
    }

    // sum_j O_ij dq_j with the stored bfloat16 blocks (entry k of node i's incidence list holds
    // d R_i / d q_j), summed in single precision. Rows 0-3 of a column are one 4-wide packet (the
    // whole column in 2D, row 4 apart in 3D): these products are most of Newton-Krylov's time.
    Eigen::Matrix<double, V, 1> stored_neighbour_products(long i, long lo, long hi, long ahead) const {
        static_assert(V == 4 || V == 5, "the 2D and 3D Euler states");
        float head[4] = {0.0f, 0.0f, 0.0f, 0.0f}, tail = 0.0f;
#if defined(__SSE2__)
        __m128 packet = _mm_setzero_ps();
#endif
        for (long k = incidence_start_[i]; k < incidence_start_[i + 1]; k++) {
            const long j = incidence_other_[k];
            const double* source = (j >= lo && j < hi) ? &dq_[V * j] : &dq_previous_[V * j];
            const uint16_t* block = &neighbour_block_[V * V * k];
            // the address in integers: near the array's ends it lies outside it, which a prefetch ignores
            __builtin_prefetch(reinterpret_cast<const void*>(reinterpret_cast<uintptr_t>(block) + ahead * sizeof *block));
            for (int c = 0; c < V; c++) {
                const float x = (float)source[c];
#if defined(__SSE2__)  // a bfloat16 is a float's upper half: widen four of them by interleaving zeros below
                const __m128i packed = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(block + V * c));
                const __m128 column = _mm_castsi128_ps(_mm_unpacklo_epi16(_mm_setzero_si128(), packed));
                packet = _mm_add_ps(packet, _mm_mul_ps(column, _mm_set1_ps(x)));
#else
                for (int r = 0; r < 4; r++) head[r] += from_bfloat16(block[V * c + r]) * x;
#endif
                if constexpr (V == 5) tail += from_bfloat16(block[V * c + 4]) * x;
            }
        }
#if defined(__SSE2__)
        _mm_storeu_ps(head, packet);
#endif
        Eigen::Matrix<double, V, 1> sum;
        for (int r = 0; r < 4; r++) sum(r) = head[r];
        if constexpr (V == 5) sum(4) = tail;
        return sum;
    }

    // Symmetric Gauss-Seidel within each block (forward, then backward, in node order) and Jacobi
    // between blocks: the blocks relax in parallel, each reading the others' values of the last
    // half-sweep, so there are no races and no colouring.
    // The system's right-hand side is sign * rhs_vector (the implicit iteration's -R, or a Krylov vector).
    void sweep_solve(const double* rhs_vector, double sign) {
        const long n = V * mesh_.n_nodes;
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) dq_[i] = dq_previous_[i] = 0.0;
        const long blocks = (long)block_start_.size() - 1;
        // the stored blocks stream in the sweep's direction; asked for 2 KB (about three nodes' blocks)
        // ahead, they arrive in time: without it each node's first block stalls on memory
        // (docs/decisions.md, "The preconditioner's cost")
        const long prefetch_distance = 1024;
        for (int sweep = 0; sweep < config_.sweeps; sweep++)
            for (int direction = 0; direction < 2; direction++) {
#pragma omp parallel for schedule(static)
                for (long b = 0; b < blocks; b++) {
                    const long lo = block_start_[b], hi = block_start_[b + 1];
                    if (direction == 0)
                        for (long i = lo; i < hi; i++) relax(i, lo, hi, rhs_vector, sign, prefetch_distance);
                    else
                        for (long i = hi - 1; i >= lo; i--) relax(i, lo, hi, rhs_vector, sign, -prefetch_distance);
                }
#pragma omp parallel for schedule(static)
                for (long i = 0; i < n; i++) dq_previous_[i] = dq_[i];
            }
    }
};

}  // namespace

std::unique_ptr<SteadySolver> make_solver(DualMesh mesh, const std::vector<std::string>& tag_conditions, const Config& config) {
    if (mesh.dim == 2) return std::make_unique<Solver<2>>(std::move(mesh), tag_conditions, config);
    return std::make_unique<Solver<3>>(std::move(mesh), tag_conditions, config);
}

}  // namespace cfd
