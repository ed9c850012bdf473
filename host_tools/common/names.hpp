// SPDX-License-Identifier: Apache-2.0
#pragma once
// Names of enumerations as the tools' options and scene files spell them: one table per
// enumeration, read both ways.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace drr::tools {

template <typename T>
struct Named {
    const char *name;
    T value;
};

// The value called `name` in `table`, or nullptr.
template <typename T, std::size_t N>
const T *find_named(const Named<T> (&table)[N], const std::string &name) {
    for (const Named<T> &entry : table)
        if (name == entry.name) return &entry.value;
    return nullptr;
}

// The table's names for a message: "a, b or c".
template <typename T, std::size_t N>
std::string name_list(const Named<T> (&table)[N]) {
    std::string list;
    for (std::size_t k = 0; k < N; ++k) list += (k == 0 ? "" : k + 1 == N ? " or " : ", ") + std::string(table[k].name);
    return list;
}

// The value called `name`; throws std::invalid_argument("unknown WHAT 'NAME' (a, b or c)") otherwise.
template <typename T, std::size_t N>
T value_named(const Named<T> (&table)[N], const std::string &name, const char *what) {
    if (const T *value = find_named(table, name)) return *value;
    throw std::invalid_argument("unknown " + std::string(what) + " '" + name + "' (" + name_list(table) + ")");
}

// The name of `value` in `table`, or "unknown".
template <typename T, std::size_t N>
const char *name_of(const Named<T> (&table)[N], T value) {
    for (const Named<T> &entry : table)
        if (entry.value == value) return entry.name;
    return "unknown";
}

}  // namespace drr::tools
