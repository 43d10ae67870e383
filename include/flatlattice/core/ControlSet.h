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

        /// @name Yaw-rate inputs (a problem that plans yaw)
        /// @{
        /// @brief This set with 2m+1 yaw rates k w (k = -m..m, the integer coordinates) beside each
        /// input: (2m+1) times as many inputs, the yaw rate varying fastest.
        ///
        /// The yaw lattice is periodic: a primitive of `tau` seconds turns the yaw by k 2 pi / N,
        /// N = ceil(2 pi m / (yawRateMax tau)) steps per turn, so w = 2 pi / (N tau) and the largest
        /// rate m w is at most yawRateMax (equal when 2 pi m / (yawRateMax tau) is whole, to 1e-9).
        /// @throws std::invalid_argument for yawRateMax or tau not finite and > 0, m outside 1..50, a
        /// turn of half a turn or more per primitive (N <= 2m), or a set that has yaw-rate inputs
        /// already
        ControlSet withYaw(double yawRateMax, unsigned int yawSamples, double tau) const;
        bool hasYaw() const { return yawSamples_ > 0; }
        double yawRateMax() const { return yawRateMax_; }
        /// m: the yaw-rate values are 2m+1; 0 without yaw.
        unsigned int yawSamples() const { return yawSamples_; }
        /// The yaw rate of input i (0 without yaw).
        double yawRate(std::size_t i) const { return yawSamples_ > 0 ? yawRates_[i] : 0.0; }
        /// The yaw rate's integer coordinate of input i (-m..m; 0 without yaw).
        int yawCoordinate(std::size_t i) const { return yawSamples_ > 0 ? yawGrid_[i] : 0; }
        /// Spacing between neighbouring yaw rates, w (0 without yaw).
        double yawStep() const { return yawStep_; }
        /// N, the primitives of the unit yaw rate w in one whole turn (0 without yaw).
        long long yawStepsPerTurn() const { return yawTurn_; }
        /// @}

    private:
        unsigned int dim_;
        double uMax_;
        double uMaxZ_;
        unsigned int n_;
        std::vector<Vec3> inputs_;
        std::vector<Eigen::Vector3i> grid_;
        double yawRateMax_ = 0.0;
        double yawStep_ = 0.0;
        long long yawTurn_ = 0;
        unsigned int yawSamples_ = 0;
        std::vector<double> yawRates_;
        std::vector<int> yawGrid_;
    };
}  // namespace flatlattice
