/// @file ControlEffortObjective.h
/// @brief flatlattice's cost, the control effort plus rho times the duration, as an OMPL
/// optimization objective.
#pragma once

#include "flatlattice/core/Lqmt.h"
#include "flatlattice/ompl/FlatStateSpace.h"

#include <ompl/base/OptimizationObjective.h>
#include <ompl/config.h>
#include <ompl/control/Control.h>
#include <ompl/control/PathControl.h>

namespace flatlattice
{
    /// @brief The cost LatticePlanner minimises, sum over the controls of (|u|^2 + rho) tau, for
    /// OMPL's optimization API: a problem definition's objective (LatticePlanner's anytime search
    /// stops once it is satisfied), a benchmark's cost column, another planner's objective.
    ///
    /// On a control::SpaceInformation with a RealVectorControlSpace of the spatial dimension
    /// (FlatStatePropagator's setup), a control u held for `steps` propagation steps costs
    /// (|u|^2 + rho) steps dt exactly (with the yaw rate w among the controls, controlsYawRate,
    /// (|u|^2 + w^2 + rho) steps dt, the lattice's cost): controlCostFor(), pathCost(), and on OMPL 2.0, where control
    /// planners and PathControl::cost() ask for it, controlCost() and controlMotionCost(). Between
    /// two states, motionCost() is the least cost of any motion within the space's speed limit
    /// (the LQMT cost with the whole target state fixed, Lqmt::solve): a lower bound of every
    /// control path between them, so a geometric path's cost bounds what flying it costs (up to
    /// rounding: 1e-9 relative up to jerk, a few 1e-6 at snap over durations near 0.1 s). States
    /// cost nothing (stateCost() is the identity). Thread-safe.
    class ControlEffortObjective : public ompl::base::OptimizationObjective
    {
    public:
        /// @param si  a SpaceInformation whose state space is a FlatStateSpace; control costs need a
        ///            control::SpaceInformation with a RealVectorControlSpace of its dimension
        /// @param rho weight of time (1/s^(2k-1) units of the effort), finite and >= 0
        /// @throws std::invalid_argument naming the state space, the control space or rho
        ControlEffortObjective(const ompl::base::SpaceInformationPtr &si, double rho);

        double rho() const { return rho_; }

        /// (|u|^2 + rho) duration for the control u held for `duration` seconds.
        /// @throws std::invalid_argument without a control SpaceInformation, or for a duration < 0
        ompl::base::Cost controlCostFor(const ompl::control::Control *control, double duration) const;
        /// The sum of controlCostFor over a control path's controls (what OMPL 2.0's
        /// PathControl::cost() gives with this objective).
        ompl::base::Cost pathCost(const ompl::control::PathControl &path) const;

        ompl::base::Cost stateCost(const ompl::base::State *state) const override;
        /// The LQMT cost from s1 to s2, all derivatives of s2 fixed, over durations at least the
        /// least time the space's speed limit (when the objective was made) allows: no motion
        /// within that limit costs less.
        ompl::base::Cost motionCost(const ompl::base::State *s1, const ompl::base::State *s2) const override;

#if OMPL_VERSION_VALUE >= 2000000  // OMPL 2.0 measures controls (see src/ompl/OmplCompat.h)
        /// controlCostFor(control, steps dt).
        ompl::base::Cost controlCost(const ompl::control::Control *control, unsigned int steps) const override;
        /// controlCost(control, steps): the states add nothing.
        ompl::base::Cost controlMotionCost(const ompl::base::State *s1, const ompl::control::Control *control,
                                           unsigned int steps, const ompl::base::State *s2) const override;
#endif

    private:
        const FlatStateSpace *space_;
        double rho_;
        Lqmt lqmt_;                    ///< the motion bound, with the space's speed limit when the objective was made
        double step_ = 0.0;            ///< the propagation step, 0 without a control SpaceInformation
        unsigned int controlDim_ = 0;  ///< the control space's dimension, 0 without one
    };
}  // namespace flatlattice
