/// @file Trajectory.h
/// @brief A piecewise-polynomial trajectory: a sequence of motion primitives, exact and C^{k-1}.
/// Eigen only; its OMPL paths are in OmplPaths.h, its files in TrajectoryIO.h.
#pragma once

#include "flatlattice/core/Primitive.h"

#include <vector>

namespace flatlattice
{
    /// One sample of a trajectory.
    struct TrajectorySample
    {
        double t;
        FlatState state;  ///< position, velocity, acceleration, jerk (the input included, see Primitive::evaluate), yaw
        double yawRate = 0.0;  ///< the yaw's rate (rad/s; the later primitive's at a junction)
    };

    /// @brief A sequence of primitives of one order and dimension, each starting where the previous
    /// one ends, so position and its first k-1 derivatives are continuous (C^{k-1}), and the yaw
    /// (piecewise linear) continuous.
    ///
    /// Value type; const queries are thread-safe.
    class Trajectory
    {
    public:
        /// Two states count as the same junction when every value agrees to this relative tolerance.
        static constexpr double kContinuityTolerance = 1e-9;
        /// Whether a and b agree in their first `order` derivatives to kContinuityTolerance.
        static bool sameJunction(const FlatState &a, const FlatState &b, unsigned int order);

        /// An empty trajectory that starts at `start` (derivatives >= order ignored).
        /// @throws std::invalid_argument for dim outside 2..3, order outside 1..4, non-finite start
        Trajectory(unsigned int dim, unsigned int order, const FlatState &start);

        unsigned int dim() const { return dim_; }
        unsigned int order() const { return order_; }
        const FlatState &start() const { return start_; }
        /// The state after the last primitive (the start when empty), truncated to the order.
        FlatState end() const;
        const std::vector<Primitive> &primitives() const { return primitives_; }
        bool empty() const { return primitives_.empty(); }
        std::size_t size() const { return primitives_.size(); }

        /// Appends input u (and the yaw rate) for tau seconds from end(): continuity by construction.
        void append(const Vec3 &u, double tau, double yawRate = 0.0);
        /// Appends a primitive of the same order and dimension.
        /// @throws std::invalid_argument if it does not start at end() within kContinuityTolerance
        void append(const Primitive &primitive);

        /// Total duration T.
        double duration() const;
        /// Start time of primitive i.
        double startTime(std::size_t i) const { return startTimes_[i]; }
        /// The state at t, clamped to [0, T]; at a junction the later primitive is used.
        FlatState evaluate(double t) const;

        /// J_m = integral over [0, T] of |d^m p / dt^m|^2, exact, for m in 1..4. For m > order the
        /// integrand vanishes inside every primitive (the impulses at the junctions are not counted).
        double integralSquaredDerivative(unsigned int m) const;
        /// J_order: the integral of |u|^2.
        double controlEffort() const;
        /// sum of (|u|^2 + w^2 + rho) tau (Primitive::cost).
        double cost(double rho) const;
        /// The integral of the squared yaw rate.
        double yawEffort() const;
        /// The yaw rate at t, clamped to [0, T] (the later primitive's at a junction; 0 when empty).
        double yawRateAt(double t) const;
        /// The largest |yaw rate| over the trajectory (0 when the yaw is held).
        double maxYawRate() const;
        /// The largest magnitude of derivative m (0..4) over the whole trajectory, exact.
        double maxMagnitude(unsigned int m, LimitNorm norm) const;

        /// Samples at t = 0, dt, 2 dt, ... and always at T. @throws std::invalid_argument if dt <= 0
        std::vector<TrajectorySample> sample(double dt) const;

    private:
        /// The primitive at t (clamped, the later one at a junction), t made local to it.
        std::size_t pieceAt(double &t) const;

        unsigned int dim_;
        unsigned int order_;
        FlatState start_;
        std::vector<Primitive> primitives_;
        std::vector<double> startTimes_;  ///< size() + 1 entries: start time of each primitive, then T
    };
}  // namespace flatlattice
