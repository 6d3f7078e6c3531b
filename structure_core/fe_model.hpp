// fe_model.hpp: a finite-element model's assembly and real modes, NASTRAN's way.
//
// The g-set has six DOFs per grid in the grid's displacement (CD) system: element matrices come in
// basic components and are turned to each grid's CD axes; scalar elements (springs, masses) are
// entered in the g-set directly. The constraints (single-point, multi-point, rigid elements) come as
// one matrix G (u_g = G u_f): its columns are the free, independent DOFs (the f-set). The massless
// DOFs of the f-set are condensed out exactly (they carry no inertia, so K_oo u_o + K_oa u_a = 0
// holds in every mode), those with neither mass nor stiffness are held at zero (NASTRAN's AUTOSPC), and
// the rest goes to a dense symmetric eigensolver (Eigen's) in the shifted form of fe_model.cpp, which
// takes the rigid-body modes and a mass matrix still singular.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <string>
#include <utility>
#include <vector>

namespace aeroarma {

enum class ModeNormalization { mass = 0, max = 1 };

struct RealModes {
    Eigen::VectorXd omega_squared;     // ascending
    Eigen::MatrixXd shapes;            // g-set x modes
    Eigen::VectorXd generalized_mass;  // phi^T M phi per mode
    long analysis_dofs = 0;            // the eigenproblem's size (after the condensation)
    long condensed_dofs = 0;           // the massless DOFs condensed out
    long null_dofs = 0;                // the DOFs with neither stiffness nor mass, held (AUTOSPC)
};

class FeModel {
  public:
    // positions: 3 per grid (basic); cd_axes: 9 per grid, the CD system's axes as the columns of a
    // row-major 3 x 3 (u_basic = R u_cd).
    FeModel(long n_grids, const double* positions, const double* cd_axes);

    long grids() const { return n_grids_; }
    Eigen::Vector3d position(long grid) const { return Eigen::Vector3d(&positions_[3 * grid]); }

    // An element's K and M over its grids' basic DOFs (6 per grid, in the order of `grids`).
    void add_element(const std::vector<long>& grids, const Eigen::MatrixXd& K, const Eigen::MatrixXd& M);
    // A scalar spring (mass = false) or mass between g-set DOFs a and b (b < 0: grounded).
    void add_scalar(long a, long b, double value, bool mass);

    // The modes with omega^2 in [lower, upper], at most max_modes of them, the lowest first.
    // G: g-set x f-set; f_labels: each f-set DOF's name for the messages ("GRID 7 component 4").
    // Mass terms are multiplied by wtmass. Throws std::invalid_argument for a mechanism among the
    // massless DOFs or a mass matrix not positive definite on the rest (naming a DOF), or a model
    // too large for the dense eigensolver.
    RealModes modes(const Eigen::SparseMatrix<double>& G, const std::vector<std::string>& f_labels, double wtmass,
                    long max_modes, double lower, double upper, ModeNormalization normalization) const;

    // K and M of the f-set (u_g = G u_f), mass times wtmass: what `modes` solves.
    std::pair<Eigen::SparseMatrix<double>, Eigen::SparseMatrix<double>> reduced(const Eigen::SparseMatrix<double>& G,
                                                                                double wtmass) const;

    static constexpr long max_dense_dofs = 6000;  // n^3 / 3 flops and n^2 doubles: about a minute, 0.3 GB

  private:
    long n_grids_;
    std::vector<double> positions_;
    std::vector<double> cd_axes_;
    std::vector<Eigen::Triplet<double>> k_basic_, m_basic_, k_scalar_, m_scalar_;
};

}  // namespace aeroarma
