/// @file ControlSet.h
/// @brief The finite set of inputs U that turns planning into a graph search (Liu et al. 2017).
#pragma once

#include "flatlattice/core/Types.h"

#include <Eigen/Core>

#include <vector>

namespace flatlattice
{
    /// @brief The grid U = {-u_max, ..., u_max} per axis in 2n+1 evenly spaced values.
    ///
    /// The z axis may have its own bound (e.g. a quadrotor climbs less aggressively than it
    /// translates). Planar sets have (2n+1)^2 inputs, spatial ones (2n+1)^3. Each input also
    /// has integer grid coordinates in -n..n per axis, value = coordinate * bound / n, which a
    /// lattice search can use as exact keys. Immutable after construction; thread-safe.
    class ControlSet
    {
    public:
        /// @param dim      2 or 3
        /// @param uMax     bound for x and y (and z unless uMaxZ is given), finite and > 0
        /// @param samples  n >= 1: values per axis are 2n+1
        /// @param uMaxZ    bound for z, finite and > 0; the default kSameAsXY uses uMax
        /// @throws std::invalid_argument naming the offending argument
        ControlSet(unsigned int dim, double uMax, unsigned int samples, double uMaxZ = kSameAsXY);

        /// Marker for "z uses the same bound as x and y".
        static constexpr double kSameAsXY = -1.0;

        unsigned int dim() const { return dim_; }
        double uMax() const { return uMax_; }
        double uMaxZ() const { return uMaxZ_; }
        unsigned int samples() const { return n_; }
        std::size_t size() const { return inputs_.size(); }

        /// The inputs, z = 0 for planar sets. Ordered with x varying slowest.
        const std::vector<Vec3> &inputs() const { return inputs_; }
        const Vec3 &operator[](std::size_t i) const { return inputs_[i]; }
        /// Integer grid coordinates (-n..n per axis, z = 0 for planar sets) of input i.
        const Eigen::Vector3i &gridCoordinates(std::size_t i) const { return grid_[i]; }
        /// Spacing between neighbouring values per axis: (uMax / n, uMax / n, uMaxZ / n).
        Vec3 step() const;

    private:
        unsigned int dim_;
        double uMax_;
        double uMaxZ_;
        unsigned int n_;
        std::vector<Vec3> inputs_;
        std::vector<Eigen::Vector3i> grid_;
    };
}  // namespace flatlattice
