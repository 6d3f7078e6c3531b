// registry.hpp: the tables that choose a part by name (a Riemann solver, a boundary condition, a
// gradient): an entry's position is its code, the number the master and the FMU's data file use
// for it, so an entry is only ever appended.
#pragma once

#include <iterator>
#include <string>
#include <vector>

namespace cfd {

// "'a'", "'a' or 'b'", "'a', 'b' or 'c'": the names a message offers
inline std::string one_of(const std::vector<std::string>& names) {
    std::string text;
    for (size_t k = 0; k < names.size(); k++) {
        if (k > 0) text += k + 1 == names.size() ? " or " : ", ";
        text += "'" + names[k] + "'";
    }
    return text;
}

// The names of a table's entries, in the order of their codes.
template <class Table>
std::vector<std::string> names_of(const Table& table) {
    std::vector<std::string> names;
    for (const auto& entry : table) names.push_back(entry.name);
    return names;
}

// The entry called `name`, or nullptr.
template <class Table>
auto find_by_name(const Table& table, const std::string& name) -> decltype(&*std::begin(table)) {
    for (const auto& entry : table)
        if (name == entry.name) return &entry;
    return nullptr;
}

}  // namespace cfd
