// fe_model.cpp: assembly, constraints, condensation of the massless DOFs and the eigen solve.
#include "fe_model.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aeroarma {

namespace {

using Sparse = Eigen::SparseMatrix<double>;

Sparse from_triplets(long n, const std::vector<Eigen::Triplet<double>>& triplets) {
    Sparse A(n, n);
    A.setFromTriplets(triplets.begin(), triplets.end());
    return A;
}

Sparse select_columns(const std::vector<long>& columns, long n) {  // S with A S = A's columns
    std::vector<Eigen::Triplet<double>> t;
    for (size_t k = 0; k < columns.size(); k++) t.emplace_back(columns[k], (long)k, 1.0);
    Sparse S(n, (long)columns.size());
    S.setFromTriplets(t.begin(), t.end());
    return S;
}

}  // namespace

FeModel::FeModel(long n_grids, const double* positions, const double* cd_axes)
    : n_grids_(n_grids), positions_(positions, positions + 3 * n_grids), cd_axes_(cd_axes, cd_axes + 9 * n_grids) {
    if (n_grids < 1) throw std::invalid_argument("a model without grids");
}

void FeModel::add_element(const std::vector<long>& grids, const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
    const long n = 6 * (long)grids.size();
    if (K.rows() != n || K.cols() != n || M.rows() != n || M.cols() != n)
        throw std::invalid_argument("element matrices of another size than its grids'");
    for (long g : grids)
        if (g < 0 || g >= n_grids_) throw std::invalid_argument("grid index " + std::to_string(g) + " out of range");
    for (long i = 0; i < n; i++)
        for (long j = 0; j < n; j++) {
            const long row = 6 * grids[i / 6] + i % 6, col = 6 * grids[j / 6] + j % 6;
            if (K(i, j) != 0.0) k_basic_.emplace_back(row, col, K(i, j));
            if (M(i, j) != 0.0) m_basic_.emplace_back(row, col, M(i, j));
        }
}

void FeModel::add_scalar(long a, long b, double value, bool mass) {
    const long n = 6 * n_grids_;
    if (a < 0 || a >= n || b >= n) throw std::invalid_argument("scalar element DOF out of range");
    if (!std::isfinite(value)) throw std::invalid_argument("non-finite scalar element value");
    auto& t = mass ? m_scalar_ : k_scalar_;
    t.emplace_back(a, a, value);
    if (b >= 0) {
        t.emplace_back(b, b, value);
        t.emplace_back(a, b, -value);
        t.emplace_back(b, a, -value);
    }
}

std::pair<Sparse, Sparse> FeModel::reduced(const Sparse& G, double wtmass) const {
    const long ng = 6 * n_grids_;
    if (G.rows() != ng) throw std::invalid_argument("the constraint matrix has " + std::to_string(G.rows()) + " rows for " + std::to_string(ng) + " g-set DOFs");
    if (G.cols() == 0) throw std::invalid_argument("every DOF is constrained: no free DOF is left");
    if (!(wtmass > 0.0) || !std::isfinite(wtmass)) throw std::invalid_argument("WTMASS " + std::to_string(wtmass) + " (must be > 0)");
    // basic -> CD: u_basic = T u_g, T block diagonal
    std::vector<Eigen::Triplet<double>> t;
    for (long g = 0; g < n_grids_; g++)
        for (int block = 0; block < 2; block++)
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    if (cd_axes_[9 * g + 3 * i + j] != 0.0) t.emplace_back(6 * g + 3 * block + i, 6 * g + 3 * block + j, cd_axes_[9 * g + 3 * i + j]);
    Sparse T(ng, ng);
    T.setFromTriplets(t.begin(), t.end());
    const Sparse TG = T * G;
    Sparse Kf = Sparse(TG.transpose() * from_triplets(ng, k_basic_) * TG) + Sparse(G.transpose() * from_triplets(ng, k_scalar_) * G);
    Sparse Mf = wtmass * (Sparse(TG.transpose() * from_triplets(ng, m_basic_) * TG) + Sparse(G.transpose() * from_triplets(ng, m_scalar_) * G));
    return {Kf, Mf};
}

RealModes FeModel::modes(const Sparse& G, const std::vector<std::string>& f_labels, double wtmass, long max_modes,
                         double lower, double upper, ModeNormalization normalization) const {
    const long ng = 6 * n_grids_, nf = G.cols();
    if ((long)f_labels.size() != nf) throw std::invalid_argument("f-set labels of another size than the constraint matrix's columns");
    const auto [Kf, Mf] = reduced(G, wtmass);

    // the massless DOFs (o) and the rest (a)
    const Eigen::VectorXd mass_diagonal = Mf.diagonal();
    const double mass_scale = std::max(mass_diagonal.cwiseAbs().maxCoeff(), 1e-300);
    // a DOF with neither stiffness nor mass is held at zero (NASTRAN's AUTOSPC): it moves in no mode
    Eigen::VectorXd stiffness_column(nf);
    stiffness_column.setZero();
    for (long j = 0; j < Kf.outerSize(); j++)
        for (Sparse::InnerIterator it(Kf, j); it; ++it) stiffness_column[j] = std::max(stiffness_column[j], std::fabs(it.value()));
    std::vector<long> a_dofs, o_dofs;
    long null_dofs = 0;
    for (long i = 0; i < nf; i++) {
        if (mass_diagonal[i] > 1e-14 * mass_scale)
            a_dofs.push_back(i);
        else if (stiffness_column[i] > 0.0)
            o_dofs.push_back(i);
        else
            null_dofs++;
    }
    if (a_dofs.empty()) throw std::invalid_argument("the model has no mass in its free DOFs");
    if ((long)a_dofs.size() > max_dense_dofs)
        throw std::invalid_argument(std::to_string(a_dofs.size()) + " DOFs with mass: more than the dense eigensolver's " + std::to_string(max_dense_dofs));
    const Sparse Sa = select_columns(a_dofs, nf), So = select_columns(o_dofs, nf);
    const Eigen::MatrixXd Maa = Eigen::MatrixXd(Sa.transpose() * Mf * Sa);
    Eigen::MatrixXd Kaa = Eigen::MatrixXd(Sa.transpose() * Kf * Sa);
    Eigen::MatrixXd X;  // u_o = -X u_a
    if (!o_dofs.empty()) {
        const Sparse Koo = So.transpose() * Kf * So;
        const Eigen::MatrixXd Koa = Eigen::MatrixXd(So.transpose() * Kf * Sa);
        Eigen::SimplicialLDLT<Sparse> ldlt(Koo);
        const double stiffness_scale = std::max(Koo.diagonal().cwiseAbs().maxCoeff(), 1e-300);
        long weakest = -1;
        if (ldlt.info() == Eigen::Success) {
            const Eigen::VectorXd d = ldlt.vectorD();
            for (long i = 0; i < d.size(); i++)
                if (!(std::fabs(d[i]) > 1e-10 * stiffness_scale)) { weakest = i; break; }
        } else {
            weakest = 0;
        }
        if (weakest >= 0) {
            const auto& p = ldlt.permutationP().indices();
            long dof = 0;
            for (long j = 0; j < p.size(); j++)
                if (p[j] == weakest) dof = j;
            throw std::invalid_argument("a mechanism: " + f_labels[o_dofs[dof]] + " has neither mass nor stiffness against the others (constrain it, or give it stiffness)");
        }
        X = ldlt.solve(Koa);
        Kaa -= Koa.transpose() * X;
    }
    Kaa = 0.5 * (Kaa + Kaa.transpose());
    // M may still be singular (a massless combination of DOFs that all carry mass: a bar's twist
    // under an offset) and K is singular for a free body, so neither can be factored alone: with
    // S = K + sigma M = L L^T, positive definite unless a motion has neither stiffness nor mass,
    // L^-1 M L^-T y = mu y gives omega^2 = 1 / mu - sigma, the massless motions at mu = 0. sigma is
    // 1e-6 of the mean diagonal ratio: the rigid-body modes' omega^2 then come out within round-off
    // of zero and the highest modes' mu stay far above the massless ones'.
    const double sigma = 1e-6 * std::max(Kaa.trace(), 1e-300) / Maa.trace();
    const Eigen::LLT<Eigen::MatrixXd> shifted(Kaa + sigma * Maa);
    if (shifted.info() != Eigen::Success)
        throw std::invalid_argument("a mechanism: a motion with neither stiffness nor mass (a free DOF constrained by nothing)");
    Eigen::MatrixXd C = shifted.matrixL().solve(Maa);
    C = shifted.matrixL().solve(C.transpose().eval());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(0.5 * (C + C.transpose()));
    if (solver.info() != Eigen::Success) throw std::invalid_argument("the eigensolver did not converge");
    const Eigen::VectorXd& mu = solver.eigenvalues();  // ascending: the lowest omega^2 last
    const double massless = 1e-12 * std::max(mu.cwiseAbs().maxCoeff(), 1e-300);

    std::vector<long> chosen;
    std::vector<double> omega_squared;
    for (long k = mu.size() - 1; k >= 0 && (long)chosen.size() < max_modes; k--) {
        if (!(mu[k] > massless)) break;
        const double value = 1.0 / mu[k] - sigma;
        if (value >= lower && value <= upper) chosen.push_back(k), omega_squared.push_back(value);
    }
    RealModes result;
    result.analysis_dofs = (long)a_dofs.size();
    result.condensed_dofs = (long)o_dofs.size();
    result.null_dofs = null_dofs;
    result.omega_squared.resize((long)chosen.size());
    result.generalized_mass.resize((long)chosen.size());
    result.shapes.resize(ng, (long)chosen.size());
    for (size_t c = 0; c < chosen.size(); c++) {
        const Eigen::VectorXd phi_a = shifted.matrixU().solve(solver.eigenvectors().col(chosen[c]));
        Eigen::VectorXd phi_f = Sa * phi_a;
        if (!o_dofs.empty()) phi_f -= So * (X * phi_a);
        Eigen::Index largest = 0;
        phi_f.cwiseAbs().maxCoeff(&largest);
        // the largest component positive, and 1 under MAX normalization (NASTRAN's, over the f-set)
        phi_f /= normalization == ModeNormalization::max ? phi_f[largest] : (phi_f[largest] < 0 ? -1.0 : 1.0);
        result.omega_squared[(long)c] = omega_squared[c];
        if (normalization == ModeNormalization::mass) phi_f /= std::sqrt(phi_f.dot(Mf * phi_f));
        result.generalized_mass[(long)c] = phi_f.dot(Mf * phi_f);
        result.shapes.col((long)c) = G * phi_f;
    }
    return result;
}

}  // namespace aeroarma
