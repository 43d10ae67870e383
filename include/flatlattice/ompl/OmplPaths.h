/// @file OmplPaths.h
/// @brief Between OMPL paths and flatlattice's exact Trajectory, without the planner: a control
/// path (any planner on FlatStatePropagator's setup, LatticePlanner included) gives its exact
/// piecewise-polynomial trajectory, a geometric path a timed velocity-order one; a trajectory
/// gives a dense geometric path or its control path.
#pragma once

#include "flatlattice/core/Trajectory.h"

#include <ompl/base/SpaceInformation.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>

namespace flatlattice
{
    /// @brief The exact trajectory of a control path on a FlatStateSpace whose controls are
    /// RealVectorControlSpace inputs of the order's derivative (FlatStatePropagator's setup):
    /// from the first state, each control held for its duration (on a space with yaw, the yaw
    /// turned at the control's yaw rate where controlsYawRate, else held).
    /// @throws std::invalid_argument if the path is empty, the spaces do not fit, or a state of
    /// the path is not where the previous input leads (to 1e-6 relative; its yaw to 1e-6 rad): then
    /// the path was not made by FlatStatePropagator and has no such trajectory
    Trajectory trajectoryOfControlPath(const ompl::control::PathControl &path);

    /// @brief A geometric path (FlatStateSpace or RealVectorStateSpace states; positions used)
    /// flown at constant `speed` along its straight segments: a velocity-order trajectory (order 1).
    /// Geometric planners give no timing; this is the fastest timing within a speed limit, and it
    /// has no acceleration (the speed jumps at every corner). On a space with yaw the yaw turns along
    /// each segment by the shorter arc to the next state's, at a constant rate.
    /// @throws std::invalid_argument if the path is empty, speed is not finite and > 0, or two
    /// states at the same position differ in yaw
    Trajectory trajectoryOfGeometricPath(const ompl::geometric::PathGeometric &path, double speed);

    /// Dense geometric path of `trajectory` with a state every dt seconds (and at every junction),
    /// in the state space of si (a FlatStateSpace, or a RealVectorStateSpace for position only).
    /// @throws std::invalid_argument if dt <= 0 or the space does not hold the trajectory's dimension
    ompl::geometric::PathGeometric toPathGeometric(const Trajectory &trajectory,
                                                   const ompl::base::SpaceInformationPtr &si, double dt);
    /// Control path of `trajectory`: the states at the junctions, the inputs (and, where
    /// controlsYawRate, the yaw rates) as RealVectorControlSpace controls, the durations.
    /// @throws std::invalid_argument if a duration is not a whole multiple of the propagation step
    /// size, the spaces do not fit, or the trajectory turns its yaw and the controls have no yaw
    /// rate
    ompl::control::PathControl toPathControl(const Trajectory &trajectory,
                                             const ompl::control::SpaceInformationPtr &si);
}  // namespace flatlattice
