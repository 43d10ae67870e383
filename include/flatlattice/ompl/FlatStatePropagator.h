/// @file FlatStatePropagator.h
/// @brief Exact closed-form propagation of a FlatStateSpace under a constant order-k input.
#pragma once

#include "flatlattice/ompl/FlatStateSpace.h"

#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>

namespace flatlattice
{
    /// @brief StatePropagator for a control::SpaceInformation on a FlatStateSpace whose control
    /// space is a RealVectorControlSpace of the spatial dimension (the k-th derivative).
    ///
    /// The chain of integrators under a constant input has the polynomial solution of Primitive,
    /// so propagation is exact for any duration, negative durations included (it runs backwards).
    /// On a space with yaw the yaw is held (the controls are the position's input). Thread-safe.
    class FlatStatePropagator : public ompl::control::StatePropagator
    {
    public:
        /// @throws std::invalid_argument if the state space is not a FlatStateSpace or the control
        /// space is not a RealVectorControlSpace of the spatial dimension
        explicit FlatStatePropagator(const ompl::control::SpaceInformationPtr &si);

        void propagate(const ompl::base::State *state, const ompl::control::Control *control, double duration,
                       ompl::base::State *result) const override;
        bool canPropagateBackward() const override { return true; }

    private:
        const FlatStateSpace *space_;
    };

    /// Makes the RealVectorControlSpace for a FlatStateSpace: the order-th derivative bounded per axis
    /// by +-bound (+-boundZ for z), and installs FlatStatePropagator on a new SpaceInformation with
    /// the propagation step `stepSize` and controls of minSteps..maxSteps steps (OMPL's sampling
    /// planners draw their durations there; LatticePlanner needs maxSteps >= tau / stepSize).
    /// @throws std::invalid_argument for bounds or a step that are not finite and > 0, or
    /// minSteps 0 or above maxSteps
    ompl::control::SpaceInformationPtr makeFlatControlSpaceInformation(const FlatStateSpacePtr &space, double bound,
                                                                       double boundZ, double stepSize,
                                                                       unsigned int minSteps = 1,
                                                                       unsigned int maxSteps = 10);
}  // namespace flatlattice
