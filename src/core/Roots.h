/// @file Roots.h
/// @brief Internal: Polynomial::realRoots on raw coefficients, without heap memory.
#pragma once

#include <cstddef>

namespace flatlattice
{
    /// Highest degree realRootsOf() (and so Polynomial::realRoots()) handles.
    constexpr int kInlineDegree = 16;

    /// @brief Polynomial::realRoots on raw coefficients c[0..degree], without heap memory (the
    /// hot paths: primitive extrema, flight limits, the LQMT heuristic and the checkers' bounds).
    /// @param roots room for degree + 2 values; receives the roots in [lo, hi], sorted ascending
    /// @return the number of roots written
    /// @throws std::invalid_argument when the degree (after dropping zero leading coefficients)
    /// exceeds kInlineDegree
    std::size_t realRootsOf(const double *c, int degree, double lo, double hi, double *roots);
}  // namespace flatlattice
