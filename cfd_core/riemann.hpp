// riemann.hpp: the Riemann solvers by name. A solver is a pure function of the two primitive states
// and the face's area-weighted normal (riemann/*.hpp, one per file); a new one is a new file and a
// line appended to the table.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "registry.hpp"
#include "riemann/hllc.hpp"
#include "riemann/roe.hpp"

namespace cfd {

// the upwind flux across n from wL to wR; the last argument is Roe's entropy fix (the others ignore it)
template <int D>
using RiemannSolver = State<D> (*)(const State<D>& wL, const State<D>& wR, const Vec<D>& n, const Gas& gas,
                                   double entropy_fix);

template <int D>
struct RiemannEntry {
    const char* name;
    RiemannSolver<D> flux;
};

template <int D>
const std::array<RiemannEntry<D>, 2>& riemann_solvers() {
    static const std::array<RiemannEntry<D>, 2> table{{
        {"roe", &roe_flux<D>},
        {"hllc", &hllc_flux<D>},
    }};
    return table;
}

// The solver called `name`, or nullptr.
template <int D>
RiemannSolver<D> riemann_solver(const std::string& name) {
    const RiemannEntry<D>* entry = find_by_name(riemann_solvers<D>(), name);
    return entry ? entry->flux : nullptr;
}

inline std::vector<std::string> riemann_solver_names() { return names_of(riemann_solvers<2>()); }

}  // namespace cfd
