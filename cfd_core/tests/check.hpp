// check.hpp: the unit tests' one assertion and summary (each test is a program; exit status 0 when
// every check passed).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace cfd::test {

inline int& failures() {
    static int count = 0;
    return count;
}

// ok, with the measured value (and its tolerance, if any) printed either way
inline void check(bool ok, const std::string& what, double value = 0.0, double tolerance = 0.0) {
    if (tolerance > 0.0)
        std::printf("%s %s: %.3e (tolerance %.1e)\n", ok ? "ok  " : "FAIL", what.c_str(), value, tolerance);
    else
        std::printf("%s %s: %.3e\n", ok ? "ok  " : "FAIL", what.c_str(), value);
    if (!ok) failures()++;
}

inline void check_below(const std::string& what, double value, double tolerance) {
    check(value <= tolerance, what, value, tolerance);
}

// the exception's message contains `expected`
template <class Body>
void check_throws(const std::string& what, const std::string& expected, Body&& body) {
    std::string message = "(nothing thrown)";
    try {
        body();
    } catch (const std::exception& e) {
        message = e.what();
    }
    const bool ok = message.find(expected) != std::string::npos;
    std::printf("%s %s: \"%s\"\n", ok ? "ok  " : "FAIL", what.c_str(), message.c_str());
    if (!ok) failures()++;
}

// the threads of the following parallel loops (a no-op without OpenMP)
inline void set_threads(int threads) {
#if defined(_OPENMP)
    omp_set_num_threads(threads);
#else
    (void)threads;
#endif
}

inline int summary() {
    std::printf("%s\n", failures() ? "FAILED" : "all passed");
    return failures() ? 1 : 0;
}

template <class A, class B>
double max_difference(const A& a, const B& b, size_t n) {
    double m = 0.0;
    for (size_t i = 0; i < n; i++) m = std::fmax(m, std::fabs(a[i] - b[i]));
    return m;
}

}  // namespace cfd::test
