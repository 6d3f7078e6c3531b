// iteration_report.hpp: what one implicit iteration of the steady solver reports.
#pragma once

#include <limits>

namespace cfd {

struct IterationReport {
    double residual = 0.0;  // L2 norm of the density residual per unit volume
    int status = 0;         // 0 ok; 1 non-finite or non-physical state (the previous state is kept)
    long bad_node = -1;
    // newton_krylov: the residual after the update (evaluated, and kept for the next iteration), the
    // FGMRES iterations and the forcing term; NaN and 0 for gauss_seidel
    double residual_after = std::numeric_limits<double>::quiet_NaN();
    int linear_iterations = 0;
    double forcing = 0.0;
    double relaxation = 1.0;  // the fraction of the Newton step taken
};

}  // namespace cfd
