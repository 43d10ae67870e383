/// @file OmplPaths.h
/// @brief From OMPL solution paths to flatlattice's exact Trajectory, without the planner: a
/// control path (any planner on FlatStatePropagator's setup, LatticePlanner included) gives its
/// exact piecewise-polynomial trajectory; a geometric path a timed velocity-order one.
#pragma once

#include "flatlattice/Trajectory.h"

#include <ompl/control/PathControl.h>
#include <ompl/geometric/PathGeometric.h>

namespace flatlattice
{
    /// @brief The exact trajectory of a control path on a FlatStateSpace whose controls are
    /// RealVectorControlSpace inputs of the order's derivative (FlatStatePropagator's setup):
    /// from the first state, each control held for its duration.
    /// @throws std::invalid_argument if the path is empty, the spaces do not fit, or a state of
    /// the path is not where the previous input leads (to 1e-6 relative): then the path was not
    /// made by FlatStatePropagator and has no such trajectory
    Trajectory trajectoryOfControlPath(const ompl::control::PathControl &path);

    /// @brief A geometric path (FlatStateSpace or RealVectorStateSpace states; positions used)
    /// flown at constant `speed` along its straight segments: a velocity-order trajectory (order 1).
    /// Geometric planners give no timing; this is the fastest timing within a speed limit, and it
    /// has no acceleration (the speed jumps at every corner).
    /// @throws std::invalid_argument if the path is empty or speed is not finite and > 0
    Trajectory trajectoryOfGeometricPath(const ompl::geometric::PathGeometric &path, double speed);
}  // namespace flatlattice
