// fe_api.cpp: the C entry points through which the master builds a finite-element model from a
// NASTRAN deck (read by pyNastran) and asks for its real modes (ctypes). Each call returns 0, or -1
// with a message in `error` naming the card (its name and id, as the master passes them).
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>

#include "elements/bar.hpp"
#include "elements/point_mass.hpp"
#include "elements/rod.hpp"
#include "elements/shell.hpp"
#include "fe_model.hpp"

#define AEROARMA_API extern "C" __attribute__((visibility("default")))

namespace {

template <class F>
int guarded(const char* card, long id, char* error, size_t error_size, F&& body) {
    try {
        body();
        return 0;
    } catch (const std::exception& ex) {
        if (card)
            std::snprintf(error, error_size, "%s %ld: %s", card, id, ex.what());
        else
            std::snprintf(error, error_size, "%s", ex.what());
        return -1;
    }
}

aeroarma::FeModel& model_of(void* handle) { return *static_cast<aeroarma::FeModel*>(handle); }

aeroarma::ShellSection shell_section(const double* section) {  // A, D, S, mass per area, drilling
    aeroarma::ShellSection s;
    s.membrane = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(section);
    s.bending = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(section + 9);
    s.shear = Eigen::Map<const Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(section + 18);
    s.mass_per_area = section[22];
    s.drilling = section[23];
    return s;
}

void add_two_grid(void* handle, long a, long b, const aeroarma::Matrix12& K, const aeroarma::Matrix12& M) {
    model_of(handle).add_element({a, b}, K, M);
}

}  // namespace

AEROARMA_API void* aeroarma_fe_create(long n_grids, const double* positions, const double* cd_axes, char* error, size_t error_size) {
    void* handle = nullptr;
    guarded(nullptr, 0, error, error_size, [&] { handle = new aeroarma::FeModel(n_grids, positions, cd_axes); });
    return handle;
}

AEROARMA_API void aeroarma_fe_free(void* handle) { delete static_cast<aeroarma::FeModel*>(handle); }

// section: E, G, A, I1, I2, J, K1, K2, mass per length, polar inertia per length; pins: bit d
// releases end DOF d (0-5 end A, 6-11 end B)
AEROARMA_API int aeroarma_fe_add_bar(void* handle, const char* card, long id, long a, long b, const double* v,
                                     const double* offset_a, const double* offset_b, const double* section,
                                     unsigned pins, int coupled_mass, char* error, size_t error_size) {
    return guarded(card, id, error, error_size, [&] {
        const aeroarma::FeModel& model = model_of(handle);
        if (a < 0 || b < 0 || a >= model.grids() || b >= model.grids()) throw std::invalid_argument("grid index out of range");
        const aeroarma::BarSection s{section[0], section[1], section[2], section[3], section[4],
                                     section[5], section[6], section[7], section[8], section[9]};
        aeroarma::Matrix12 K, M;
        aeroarma::bar_matrices(model.position(a), model.position(b), Eigen::Vector3d(v), Eigen::Vector3d(offset_a),
                               Eigen::Vector3d(offset_b), s, pins, coupled_mass != 0, K, M);
        add_two_grid(handle, a, b, K, M);
    });
}

// properties: E, G, A, J, mass per length
AEROARMA_API int aeroarma_fe_add_rod(void* handle, const char* card, long id, long a, long b, const double* properties,
                                     int coupled_mass, char* error, size_t error_size) {
    return guarded(card, id, error, error_size, [&] {
        const aeroarma::FeModel& model = model_of(handle);
        if (a < 0 || b < 0 || a >= model.grids() || b >= model.grids()) throw std::invalid_argument("grid index out of range");
        aeroarma::Matrix12 K, M;
        aeroarma::rod_matrices(model.position(a), model.position(b), properties[0], properties[1], properties[2],
                               properties[3], properties[4], coupled_mass != 0, K, M);
        add_two_grid(handle, a, b, K, M);
    });
}

// offset: from the grid to the centre of gravity (basic); inertia: 3 x 3 about the centre (basic)
AEROARMA_API int aeroarma_fe_add_point_mass(void* handle, const char* card, long id, long grid, double mass,
                                            const double* offset, const double* inertia, char* error, size_t error_size) {
    return guarded(card, id, error, error_size, [&] {
        const Eigen::Matrix3d I = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(inertia);
        const aeroarma::Matrix6 M = aeroarma::point_mass_matrix(mass, Eigen::Vector3d(offset), I);
        model_of(handle).add_element({grid}, aeroarma::Matrix6::Zero(), M);
    });
}

// section: the membrane A (9, row-major), bending D (9), transverse shear S (4), all in the material
// axes, then mass per area and the drilling factor; material_x: the material x axis (basic; zeros:
// theta from the G1-G2 side, radians)
AEROARMA_API int aeroarma_fe_add_quad4(void* handle, const char* card, long id, const long* grids, const double* section,
                                       const double* material_x, double theta, int coupled_mass, char* error,
                                       size_t error_size) {
    return guarded(card, id, error, error_size, [&] {
        const aeroarma::FeModel& model = model_of(handle);
        Eigen::Vector3d corners[4];
        for (int i = 0; i < 4; i++) {
            if (grids[i] < 0 || grids[i] >= model.grids()) throw std::invalid_argument("grid index out of range");
            corners[i] = model.position(grids[i]);
        }
        aeroarma::Matrix24 K, M;
        aeroarma::quad4_matrices(corners, shell_section(section), Eigen::Vector3d(material_x), theta, coupled_mass != 0, K, M);
        model_of(handle).add_element({grids[0], grids[1], grids[2], grids[3]}, K, M);
    });
}

// As aeroarma_fe_add_quad4 for CTRIA3 (three grids)
AEROARMA_API int aeroarma_fe_add_tria3(void* handle, const char* card, long id, const long* grids, const double* section,
                                       const double* material_x, double theta, int coupled_mass, char* error,
                                       size_t error_size) {
    return guarded(card, id, error, error_size, [&] {
        const aeroarma::FeModel& model = model_of(handle);
        Eigen::Vector3d corners[3];
        for (int i = 0; i < 3; i++) {
            if (grids[i] < 0 || grids[i] >= model.grids()) throw std::invalid_argument("grid index out of range");
            corners[i] = model.position(grids[i]);
        }
        aeroarma::Matrix18 K, M;
        aeroarma::tria3_matrices(corners, shell_section(section), Eigen::Vector3d(material_x), theta, coupled_mass != 0, K, M);
        model_of(handle).add_element({grids[0], grids[1], grids[2]}, K, M);
    });
}

// A 6 x 6 mass matrix at a grid (basic DOFs, row-major): NASTRAN's CONM1 turned to basic
AEROARMA_API int aeroarma_fe_add_grid_mass(void* handle, const char* card, long id, long grid, const double* mass,
                                           char* error, size_t error_size) {
    return guarded(card, id, error, error_size, [&] {
        const aeroarma::Matrix6 M = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(mass);
        if (!M.allFinite() || (M - M.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(M.cwiseAbs().maxCoeff(), 1e-300))
            throw std::invalid_argument("a mass matrix that is not finite and symmetric");
        if (Eigen::SelfAdjointEigenSolver<aeroarma::Matrix6>(M).eigenvalues().minCoeff() < -1e-12 * M.cwiseAbs().maxCoeff())
            throw std::invalid_argument("a mass matrix that is not positive semi-definite");
        model_of(handle).add_element({grid}, aeroarma::Matrix6::Zero(), M);
    });
}

// a, b: g-set DOFs (6 grid + component - 1), b < 0 grounded; mass: 0 a spring, 1 a mass
AEROARMA_API int aeroarma_fe_add_scalar(void* handle, const char* card, long id, long a, long b, double value, int mass,
                                        char* error, size_t error_size) {
    return guarded(card, id, error, error_size, [&] { model_of(handle).add_scalar(a, b, value, mass != 0); });
}

namespace {
Eigen::SparseMatrix<double> constraint_matrix(const aeroarma::FeModel& model, long nnz, const long* rows, const long* cols,
                                              const double* values, long n_free) {
    std::vector<Eigen::Triplet<double>> t;
    for (long k = 0; k < nnz; k++) {
        if (rows[k] < 0 || rows[k] >= 6 * model.grids() || cols[k] < 0 || cols[k] >= n_free)
            throw std::invalid_argument("constraint matrix entry out of range");
        t.emplace_back(rows[k], cols[k], values[k]);
    }
    Eigen::SparseMatrix<double> G(6 * model.grids(), n_free);
    G.setFromTriplets(t.begin(), t.end());
    return G;
}
}  // namespace

// The f-set's K and M (G as for aeroarma_fe_modes, mass times wtmass) as COO triplets of their upper
// triangles, for the master's sparse eigensolver (models with more DOFs than the dense one takes).
// Called with capacity 0 it fills nnz = {K's, M's} only; then with capacity >= both, the triplets.
AEROARMA_API int aeroarma_fe_reduced(void* handle, long nnz_g, const long* rows, const long* cols, const double* values,
                                     long n_free, double wtmass, long capacity, long* k_rows, long* k_cols,
                                     double* k_values, long* m_rows, long* m_cols, double* m_values, long* nnz,
                                     char* error, size_t error_size) {
    return guarded(nullptr, 0, error, error_size, [&] {
        const aeroarma::FeModel& model = model_of(handle);
        const auto [K, M] = model.reduced(constraint_matrix(model, nnz_g, rows, cols, values, n_free), wtmass);
        const Eigen::SparseMatrix<double>* matrices[2] = {&K, &M};
        long* out_rows[2] = {k_rows, m_rows};
        long* out_cols[2] = {k_cols, m_cols};
        double* out_values[2] = {k_values, m_values};
        for (int which = 0; which < 2; which++) {
            long count = 0;
            for (long j = 0; j < matrices[which]->outerSize(); j++)
                for (Eigen::SparseMatrix<double>::InnerIterator it(*matrices[which], j); it; ++it) {
                    if (it.row() > it.col() || it.value() == 0.0) continue;
                    if (count < capacity) {
                        out_rows[which][count] = it.row();
                        out_cols[which][count] = it.col();
                        out_values[which][count] = it.value();
                    }
                    count++;
                }
            nnz[which] = count;
        }
    });
}

// G (g-set x n_free) as COO triplets; labels: the f-set DOFs' names, one per line. Fills at most
// max_modes modes: omega_squared, generalized_mass and shapes (g-set x max_modes, column-major, in
// each grid's CD components); found, and sizes = {analysis DOFs, condensed massless DOFs, null DOFs
// held}.
AEROARMA_API int aeroarma_fe_modes(void* handle, long nnz, const long* rows, const long* cols, const double* values,
                                   long n_free, const char* labels, double wtmass, long max_modes, double lower,
                                   double upper, int normalization, double* omega_squared, double* generalized_mass,
                                   double* shapes, long* found, long* sizes, char* error, size_t error_size) {
    return guarded(nullptr, 0, error, error_size, [&] {
        const aeroarma::FeModel& model = model_of(handle);
        const Eigen::SparseMatrix<double> G = constraint_matrix(model, nnz, rows, cols, values, n_free);
        std::vector<std::string> names;
        std::istringstream lines(labels);
        for (std::string line; std::getline(lines, line);) names.push_back(line);
        const aeroarma::RealModes modes = model.modes(G, names, wtmass, max_modes, lower, upper,
                                                      static_cast<aeroarma::ModeNormalization>(normalization));
        const long n = modes.omega_squared.size(), ng = 6 * model.grids();
        for (long k = 0; k < n; k++) {
            omega_squared[k] = modes.omega_squared[k];
            generalized_mass[k] = modes.generalized_mass[k];
            for (long i = 0; i < ng; i++) shapes[ng * k + i] = modes.shapes(i, k);
        }
        *found = n;
        sizes[0] = modes.analysis_dofs;
        sizes[1] = modes.condensed_dofs;
        sizes[2] = modes.null_dofs;
    });
}
