/// @file FlatStatePropagator.h
/// @brief Exact closed-form propagation of a FlatStateSpace under a constant order-k input.
#pragma once

#include "flatlattice/ompl/FlatStateSpace.h"

#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>

namespace flatlattice
{
    /// @brief StatePropagator for a control::SpaceInformation on a FlatStateSpace whose control
    /// space is a RealVectorControlSpace of the spatial dimension (the k-th derivative), and on a
    /// space with yaw optionally one more: the yaw rate (controlsYawRate).
    ///
    /// The chain of integrators under a constant input has the polynomial solution of Primitive,
    /// so propagation is exact for any duration, negative durations included (it runs backwards).
    /// The yaw turns at the control's yaw rate, or is held when the controls have none.
    /// Thread-safe.
    class FlatStatePropagator : public ompl::control::StatePropagator
    {
    public:
        /// @throws std::invalid_argument if the state space is not a FlatStateSpace or the control
        /// space is not a RealVectorControlSpace of the spatial dimension (or of one more, the yaw
        /// rate, on a space with yaw)
        explicit FlatStatePropagator(const ompl::control::SpaceInformationPtr &si);

        void propagate(const ompl::base::State *state, const ompl::control::Control *control, double duration,
                       ompl::base::State *result) const override;
        bool canPropagateBackward() const override { return true; }

    private:
        const FlatStateSpace *space_;
        bool yawRate_;  // the control's last value is the yaw rate
    };

    /// Whether the controls of `si` turn the yaw: a FlatStateSpace with yaw whose control space is
    /// a RealVectorControlSpace of the spatial dimension plus one, the yaw rate (rad/s) last.
    bool controlsYawRate(const ompl::control::SpaceInformation &si);

    /// Makes the RealVectorControlSpace for a FlatStateSpace: the order-th derivative bounded per axis
    /// by +-bound (+-boundZ for z), and installs FlatStatePropagator on a new SpaceInformation with
    /// the propagation step `stepSize` and controls of minSteps..maxSteps steps (OMPL's sampling
    /// planners draw their durations there; LatticePlanner needs maxSteps >= tau / stepSize).
    /// With `yawRateBound` > 0 (a space with yaw) the controls gain the yaw rate within
    /// +-yawRateBound (rad/s); with 0 the yaw is held.
    /// @throws std::invalid_argument for bounds or a step that are not finite and > 0, minSteps 0
    /// or above maxSteps, or a yaw-rate bound that is negative, not finite, or given for a space
    /// without yaw
    ompl::control::SpaceInformationPtr makeFlatControlSpaceInformation(const FlatStateSpacePtr &space, double bound,
                                                                       double boundZ, double stepSize,
                                                                       unsigned int minSteps = 1,
                                                                       unsigned int maxSteps = 10,
                                                                       double yawRateBound = 0.0);
}  // namespace flatlattice
