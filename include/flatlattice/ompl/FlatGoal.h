/// @file FlatGoal.h
/// @brief The goal region of a flat-output query, usable by every OMPL planner: the position
/// within a ball, velocity and acceleration within their own tolerances.
#pragma once

#include "flatlattice/ompl/FlatStateSpace.h"

#include <ompl/base/goals/GoalState.h>

#include <limits>

namespace flatlattice
{
    /// @brief Goal of a flat-output query: |p - g_p| <= positionTolerance,
    /// |v - g_v| <= velocityTolerance and |a - g_a| <= accelerationTolerance (Euclidean norms,
    /// closed balls; the tolerances of derivatives the state space does not hold are ignored), and
    /// with a finite yawTolerance the yaw within it of g's, modulo 2 pi (the space must hold a yaw).
    ///
    /// OMPL's GoalState measures the distance in the whole state space, so a planner on a
    /// FlatStateSpace of order 3 with a GoalState would have to match velocity and acceleration
    /// too; this region asks only for what the query asks for, and so puts OMPL's planners and
    /// LatticePlanner on the same goal. It is a GoalState (sampleGoal() gives the goal state), so
    /// LatticePlanner reads the goal position and its threshold (the position tolerance) from it,
    /// computes its admissible heuristic against the ball, and accepts a state only when
    /// isSatisfied() holds as well.
    ///
    /// distanceGoal() = |p - g_p| + max(0, |v - g_v| - velocityTolerance)
    ///                + max(0, |a - g_a| - accelerationTolerance) + max(0, |yaw - g_yaw| - yawTolerance):
    /// zero inside the region's position ball only when the derivatives fit, so planners that keep
    /// the closest state (approximate solutions) rank by it. Thread-safe.
    class FlatGoalRegion : public ompl::base::GoalState
    {
    public:
        /// @throws std::invalid_argument for a space flatlattice cannot read (readFlatState), a goal
        /// that is not finite, a negative or NaN tolerance, a non-finite position tolerance, or a
        /// finite yaw tolerance on a space without yaw
        FlatGoalRegion(const ompl::base::SpaceInformationPtr &si, const FlatState &goal, double positionTolerance,
                       double velocityTolerance = std::numeric_limits<double>::infinity(),
                       double accelerationTolerance = std::numeric_limits<double>::infinity(),
                       double yawTolerance = std::numeric_limits<double>::infinity());

        double distanceGoal(const ompl::base::State *st) const override;
        bool isSatisfied(const ompl::base::State *st) const override;
        bool isSatisfied(const ompl::base::State *st, double *distance) const override;

        const FlatState &goal() const { return goal_; }
        double positionTolerance() const { return getThreshold(); }
        double velocityTolerance() const { return velocityTolerance_; }
        double accelerationTolerance() const { return accelerationTolerance_; }
        /// +infinity: the yaw is free.
        double yawTolerance() const { return yawTolerance_; }

    private:
        /// Position distance and the derivatives' excess over their tolerances.
        void measure(const ompl::base::State *st, double &position, double &excess) const;

        FlatState goal_;
        double velocityTolerance_;
        double accelerationTolerance_;
        double yawTolerance_;
        unsigned int order_;  ///< derivatives the space holds (1 for a RealVectorStateSpace)
    };
}  // namespace flatlattice
