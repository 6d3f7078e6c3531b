// arx_surrogate.hpp: the identified ARX surrogate of the aerodynamics (docs/design.md, "The surrogate (ARX)"), shared by
// arma.fmu (fmus/arma/arma.cpp) and aeroelastic.fmu (fmus/aeroelastic/aeroelastic.cpp), so that both
// compute the force and advance the recursion with the same code.
//
//   fhat(k) = sum_{i=1..na} A_i fhat(k-i) + sum_{i=0..nb-1} B_i q(k-i) = C_a x_a(k) + D_a q(k)
//   fa(k)   = rho (fhat(k) + f0 / rho_hat)
//
// The history x_a = [fhat(k-1) .. fhat(k-na); q(k-1) .. q(k-nb+1)] is a block of the unit's internal
// state (N (na + nb - 1) doubles; zero at rest, the steady flow). The model is tied to the step dt it
// was identified with.
#pragma once

#include <cstddef>

#include <Eigen/Dense>

#include "unit.h"

namespace aeroarma {

class ArxSurrogate {
public:
    int n = 0, na = 0, nb = 0;
    Eigen::MatrixXd C;   // [A_1 .. A_na  B_1 .. B_{nb-1}], N x N(na + nb - 1)
    Eigen::MatrixXd D;   // B_0
    Eigen::VectorXd f0;  // steady generalized force at the training density
    double rho_hat = 0.0, dt = 0.0;

    // `who` names the unit in messages ("arma", "aeroelastic").
    explicit ArxSurrogate(const char* who) : who_(who) {}

    // Read the records N, na, nb, A, B, f0, rho_hat and dt from a unit's data file; false (logged).
    bool read(const DataFile* data, const Logger* log);

    std::size_t history_size() const { return (std::size_t)n * (na + nb - 1); }
    // Name the history's values (from index `first` of the unit's internal state); 0 or -1 (logged).
    int name_history(UnitBuilder* b, std::size_t first) const;

    // fa(k) (n values) from the history x_a(k) and q(k) at density rho.
    void force(const double* history, const double* q, double rho, double* fa);
    // x_a(k) -> x_a(k + 1) with q(k).
    void shift(double* history, const double* q);
    // 0 if h is the identification step (within 1e-9 relative); else -1, logged.
    int check_step(double h, const Logger* log) const;

private:
    const char* who_;
    Eigen::VectorXd fhat_, scratch_;
    void scaled_force(const double* history, const double* q);  // fhat(k) into fhat_
};

}  // namespace aeroarma
