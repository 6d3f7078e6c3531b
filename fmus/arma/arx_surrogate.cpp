// arx_surrogate.cpp: the ARX surrogate's records, force and recursion (arx_surrogate.hpp).
#include "arx_surrogate.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "unit_data.hpp"

namespace aeroarma {

using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

bool ArxSurrogate::read(const DataFile* data, const Logger* log) {
    long count, ar, in;
    if (data_file_integer(data, "N", 1, 10000, &count, log) != 0 ||
        data_file_integer(data, "na", 0, 1000, &ar, log) != 0 || data_file_integer(data, "nb", 1, 1000, &in, log) != 0)
        return false;
    n = (int)count;
    na = (int)ar;
    nb = (int)in;
    // A: na blocks, B: nb blocks, each N x N row-major, in the order A_1..A_na, B_0..B_{nb-1}
    VectorXd A, B, steady;
    double trained, step;
    if (!read_record(data, "A", (long)na * n * n, A, log) || !read_record(data, "B", (long)nb * n * n, B, log) ||
        !read_record(data, "f0", n, steady, log) || data_file_reals(data, "rho_hat", 1, &trained, log) != 0 ||
        data_file_reals(data, "dt", 1, &step, log) != 0)
        return false;
    if (!(trained > 0.0) || !(step > 0.0)) {
        log_error(log, "data file '%s': rho_hat = %g and dt = %g must be positive", data_file_path(data), trained,
                  step);
        return false;
    }
    const long m = n;
    auto block = [m](const VectorXd& v, long i) {  // block i of a row-major stack, as an Eigen matrix
        return Map<const MatrixXd>(v.data() + i * m * m, m, m).transpose();
    };
    C.resize(n, (Eigen::Index)history_size());
    for (long i = 0; i < na; i++) C.block(0, i * n, n, n) = block(A, i);
    for (long i = 1; i < nb; i++) C.block(0, (na + i - 1) * n, n, n) = block(B, i);
    D = block(B, 0);
    f0 = steady;
    rho_hat = trained;
    dt = step;
    fhat_.resize(n);
    scratch_.resize((Eigen::Index)history_size());
    return true;
}

int ArxSurrogate::name_history(UnitBuilder* b, std::size_t first) const {
    char name[48];  // x_a = [fhat(k-1) .. fhat(k-na); q(k-1) .. q(k-nb+1)], named for the generic layer's checks
    for (long i = 1; i <= na; i++) {
        std::snprintf(name, sizeof name, "fhat(k-%ld)", i);
        if (unit_name_internal(b, first + (std::size_t)((i - 1) * n), (std::size_t)n, name) != 0) return -1;
    }
    for (long i = 1; i < nb; i++) {
        std::snprintf(name, sizeof name, "q(k-%ld)", i);
        if (unit_name_internal(b, first + (std::size_t)((na + i - 1) * n), (std::size_t)n, name) != 0) return -1;
    }
    return 0;
}

void ArxSurrogate::scaled_force(const double* history, const double* q_now) {
    Map<const VectorXd> x(history, (Eigen::Index)history_size()), q(q_now, n);
    fhat_.noalias() = D * q;
    if (x.size()) fhat_.noalias() += C * x;
}

void ArxSurrogate::force(const double* history, const double* q, double rho, double* fa) {
    scaled_force(history, q);
    Map<VectorXd>(fa, n) = rho * (fhat_ + f0 / rho_hat);
}

void ArxSurrogate::shift(double* x, const double* q) {
    if (history_size() == 0) return;
    scaled_force(x, q);
    // shift the histories: [fhat(k), fhat(k-1) .. ; q(k), q(k-1) ..]
    double* y = scratch_.data();
    if (na > 0) {
        std::memcpy(y, fhat_.data(), n * sizeof(double));
        std::memcpy(y + n, x, (size_t)(na - 1) * n * sizeof(double));
    }
    if (nb > 1) {
        std::memcpy(y + na * n, q, n * sizeof(double));
        std::memcpy(y + (na + 1) * n, x + na * n, (size_t)(nb - 2) * n * sizeof(double));
    }
    std::memcpy(x, y, history_size() * sizeof(double));
}

int ArxSurrogate::check_step(double h, const Logger* log) const {
    if (std::fabs(h - dt) > 1e-9 * dt) {
        log_error(log, "%s: communicationStepSize = %.17g, but the surrogate was identified with dt = %.17g", who_, h,
                  dt);
        return -1;
    }
    return 0;
}

}  // namespace aeroarma
