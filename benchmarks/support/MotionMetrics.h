/// @file MotionMetrics.h
/// @brief What a benchmark reports about a returned motion, whichever planner produced it: the
/// exact trajectory behind an OMPL path, its effort, duration, tilt and speed, and an independent
/// dense check of collisions, bounds and limits.
#pragma once

#include "flatlattice/collision/Body.h"
#include "flatlattice/collision/Obstacles.h"
#include "flatlattice/collision/OccupancyGrid.h"
#include "flatlattice/core/Trajectory.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/ompl/OmplPaths.h"

#include <limits>
#include <memory>
#include <optional>
#include <vector>

namespace flatlattice
{
    /// @brief A brute-force collision check of a whole trajectory at small fixed time steps, built
    /// independently of the planners' own checks.
    ///
    /// The body's pose at t is its position with z_B from the acceleration (order >= 2; the input
    /// itself for order 2), hover for order 1, as EllipsoidValidityChecker poses it. At every
    /// instant i dt and at the end: point clouds (PointCloudObstacles, alone or in an
    /// ObstacleGroup) by the exact point-in-ellipsoid test over every point within the body's
    /// reach along x (all points, sorted once, no KD-tree or distance field); every other obstacle
    /// set by its own exact `collides` (FCL for meshes, OctoMaps and shapes); an occupancy grid by
    /// the cell of the position (a point robot, as GridValidityChecker).
    ///
    /// Thread-safe once built.
    class DenseMotionOracle
    {
    public:
        /// @param body       the body, or none for a point robot (then `grid` is required)
        /// @param obstacles  the obstacles (may be null when there are none)
        /// @param grid       the occupancy grid of a 2-D scene (may be null)
        /// @param dt         time step, seconds (default 1 ms)
        /// @param planeHeight height of a 2-D trajectory's plane, metres
        /// @throws std::invalid_argument for dt not finite and > 0, or neither a body nor a grid
        DenseMotionOracle(std::optional<CompoundBody> body, ObstaclesPtr obstacles,
                          std::shared_ptr<const OccupancyGrid> grid, double dt = 1e-3, double planeHeight = 0.0);

        /// The first instant (a multiple of dt, or the end) at which the body touches an obstacle;
        /// a negative value when there is none.
        double firstContact(const Trajectory &trajectory) const;
        bool collisionFree(const Trajectory &trajectory) const { return firstContact(trajectory) < 0.0; }

        double timeStep() const { return dt_; }
        /// The number of point-cloud points the oracle tests against.
        std::size_t pointCount() const { return points_.size(); }

    private:
        bool contact(const Vec3 &position, const Vec3 &acceleration, bool tilted, double yaw) const;

        std::optional<CompoundBody> body_;
        std::vector<ObstaclesPtr> others_;  // obstacle sets that are not point clouds
        std::vector<Vec3> points_;          // every cloud point, sorted by x
        std::shared_ptr<const OccupancyGrid> grid_;
        double dt_, planeHeight_;
    };

    /// The figures logged per run (units: SI, angles in radians).
    struct MotionMetrics
    {
        double controlEffort = 0.0;  ///< J_k, the integral of |u|^2 of the trajectory's order k
        double duration = 0.0;       ///< T, seconds
        double maxTilt = 0.0;        ///< largest angle between z_B and the vertical (0 for order 1)
        double maxSpeed = 0.0;       ///< largest |v|, exact
        bool collisionFree = false;  ///< DenseMotionOracle found no contact
        /// Every position within the bounds, and |v|, |a|, |j| (those the order defines, the
        /// input's included) within the limits in the given norm, all exact per primitive (1e-9
        /// relative slack for rounding).
        bool limitsRespected = false;
    };

    /// @brief Measures a trajectory. `limits` and `norm` as the planner was given them; `low` and
    /// `high` the position bounds (only the first dim() entries are used).
    MotionMetrics measureMotion(const Trajectory &trajectory, const DenseMotionOracle &oracle, const FlatLimits &limits,
                                LimitNorm norm, const Vec3 &low, const Vec3 &high);

    /// The flight quantities of a trajectory at its samples every dt seconds (Trajectory::sample),
    /// recomputed from the sampled acceleration and jerk: the dense oracle of the flight limits,
    /// independent of FlightLimits' exact extrema. Thrust f = |a + g e3| (m/s^2), tilt acos(n_z / f)
    /// (degrees), roll/pitch rate |j - (j . z_B) z_B| / f (rad/s; 0 below jerk control, where it
    /// is not defined).
    ///
    /// The yaw's rate is the difference of consecutive sampled yaws (wrapped into [-pi, pi]) over
    /// their time step, skipping a sample less than dt / 2 after the one the difference starts
    /// from (the end's, after a rounding of the duration), independent of the trajectory's own yaw
    /// rates. The heading error is the
    /// angle between the heading (cos yaw, sin yaw) and the horizontal velocity at the samples
    /// whose horizontal speed exceeds `headingMinSpeed` (0 when none does).
    struct SampledFlight
    {
        double minThrust = 0.0, maxThrust = 0.0, maxTiltDeg = 0.0, maxBodyRate = 0.0;
        double maxYawRate = 0.0, maxHeadingErrorDeg = 0.0;
    };
    SampledFlight sampleFlight(const Trajectory &trajectory, double dt = 1e-3,
                               double headingMinSpeed = std::numeric_limits<double>::infinity());
}  // namespace flatlattice
