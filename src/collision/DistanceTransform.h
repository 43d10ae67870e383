/// @file DistanceTransform.h
/// @brief The box-gap distance transform shared by the point-cloud field and the occupancy grid
/// (internal header).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace flatlattice::detail
{
    /// Squared cell distance standing for "no occupied cell in this row yet".
    constexpr double kFarCells = 1e30;

    /// @brief In place: d (x fastest, n cells per axis) holds 0 for occupied cells and kFarCells
    /// elsewhere; on return d[c] is the squared gap, in cells, between the box of cell c and the
    /// nearest box of an occupied cell: min over occupied c' of sum_i max(0, |c_i - c'_i| - 1)^2.
    ///
    /// The sum separates over the axes, so the transform runs axis by axis: a one-cell
    /// min-dilation (the gap along an axis is |c_i - c'_i| - 1 once apart), then the squared
    /// Euclidean transform of a row (the lower envelope of parabolas, Felzenszwalb and Huttenlocher,
    /// "Distance transforms of sampled functions", Theory of Computing 2012). Exact: integers in doubles.
    void squaredBoxGapTransform(std::vector<double> &d, const std::array<std::size_t, 3> &n);
}  // namespace flatlattice::detail
