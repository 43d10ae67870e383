/// @file OmplCompat.h
/// @brief Where the OMPL versions flatlattice supports differ, and nowhere else (internal header).
///
/// Tested in CI: Debian's OMPL 1.5.2 and OMPL 2.0.2 built from source (`scripts/test --ompl`).
/// Every `#if` on OMPL's version in the project is in this file but one (ControlEffortObjective.h,
/// a public header, declares the overrides of 2.0's controlCost and controlMotionCost); the code
/// elsewhere calls these helpers. What differs, and what this file does about it:
///  - An exhausted search: OMPL >= 1.6 has `PlannerStatus::INFEASIBLE` (no solution exists); 1.5 has
///    no such status and the planner returns ABORT. `exhaustedStatus()`, `isExhausted()`.
///  - `control::StatePropagator::steer`: 1.5 declares `bool steer(from, to, result, double &duration)`,
///    2.0 `double steer(from, to, result)` returning the duration (negative when it fails). A
///    propagator that steers derives from `SteeringStatePropagator` and implements `steerTo()` once;
///    the override in the signature of the OMPL at hand is made here. The signature is detected from
///    OMPL's declaration, not guessed from the version.
///  - `ProblemDefinition::addSolutionPath(path, ...)` computes the path's cost with the objective on
///    2.0 (`control::PathControl::cost()` is real there, through `controlMotionCost`); on 1.5 a
///    control path costs the identity. `solutionCostIsComputed` says which; `objectiveCost()` is
///    a control path's cost under an objective on either (ControlEffortObjective's own sum on 1.5).
///  - `tools::Benchmark::RunProperties` is a struct deriving from std::map on 2.0 and an alias of the
///    map on 1.5: name the type (`Benchmark::RunProperties &`), never `std::map<...> &`, and both work.
#pragma once

#include "flatlattice/ompl/ControlEffortObjective.h"

#include <ompl/base/PlannerStatus.h>
#include <ompl/config.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/StatePropagator.h>

#include <optional>
#include <type_traits>

/// True when the OMPL compiled against is at least MAJOR.MINOR.PATCH.
#define FLATLATTICE_OMPL_AT_LEAST(major, minor, patch) \
    (OMPL_VERSION_VALUE >= ((major)*1000000 + (minor)*1000 + (patch)))

#define FLATLATTICE_OMPL_STR2(x) #x
#define FLATLATTICE_OMPL_STR(x) FLATLATTICE_OMPL_STR2(x)

namespace flatlattice::detail
{
    /// "MAJOR.MINOR.PATCH" of the OMPL headers compiled against (Debian's 1.5.2 defines OMPL_VERSION
    /// as an empty string, so this is made from the numeric macros).
    inline constexpr const char *kOmplVersion = FLATLATTICE_OMPL_STR(OMPL_MAJOR_VERSION) "." FLATLATTICE_OMPL_STR(
        OMPL_MINOR_VERSION) "." FLATLATTICE_OMPL_STR(OMPL_PATCH_VERSION);

    /// What solve() returns when the lattice is exhausted: no solution exists on it (within the bounds,
    /// limits and obstacles). INFEASIBLE where OMPL has it (>= 1.6), ABORT on 1.5.
    inline constexpr ompl::base::PlannerStatus::StatusType kExhaustedStatus =
#if FLATLATTICE_OMPL_AT_LEAST(1, 6, 0)
        ompl::base::PlannerStatus::INFEASIBLE;
#else
        ompl::base::PlannerStatus::ABORT;
#endif

    /// kExhaustedStatus as a PlannerStatus, for `return detail::exhaustedStatus();`.
    inline ompl::base::PlannerStatus exhaustedStatus()
    {
        return kExhaustedStatus;
    }

    /// Whether a status is the one of an exhausted lattice (kExhaustedStatus).
    inline bool isExhausted(const ompl::base::PlannerStatus &status)
    {
        return status == kExhaustedStatus;
    }

    /// Whether ProblemDefinition::addSolutionPath(path, ...) computes the solution's cost with the
    /// optimization objective (OMPL 2.0), or leaves it unset (1.5; the caller sets it if it must).
    inline constexpr bool solutionCostIsComputed = FLATLATTICE_OMPL_AT_LEAST(2, 0, 0);

    /// A control path's cost under an objective, where it can be measured: on 2.0 by
    /// PathControl::cost() (any objective); on 1.5, whose PathControl::cost() returns the identity,
    /// only a ControlEffortObjective's (its own sum over the controls); otherwise none.
    inline std::optional<ompl::base::Cost> objectiveCost(const ompl::control::PathControl &path,
                                                         const ompl::base::OptimizationObjectivePtr &objective)
    {
#if FLATLATTICE_OMPL_AT_LEAST(2, 0, 0)
        return path.cost(objective);
#else
        if (const auto *effort = dynamic_cast<const ControlEffortObjective *>(objective.get()))
            return effort->pathCost(path);
        return std::nullopt;
#endif
    }

    /// True when StatePropagator::steer returns the duration (OMPL 2.0's `double steer(from, to,
    /// result)`), false for 1.5's `bool steer(from, to, result, double &duration)`.
    inline constexpr bool steerReturnsDuration =
        std::is_same_v<decltype(&ompl::control::StatePropagator::steer),
                       double (ompl::control::StatePropagator::*)(const ompl::base::State *, const ompl::base::State *,
                                                                  ompl::control::Control *) const>;

    template <bool ReturnsDuration, class Base = ompl::control::StatePropagator>
    class SteeringBase;

    /// OMPL 2.0: double steer(from, to, result), the duration or < 0 on failure.
    template <class Base>
    class SteeringBase<true, Base> : public Base
    {
    public:
        using Base::Base;
        /// The control taking `from` to `to` into `result` and its duration; false when there is none.
        virtual bool steerTo(const ompl::base::State *from, const ompl::base::State *to, ompl::control::Control *result,
                             double &duration) const = 0;
        double steer(const ompl::base::State *from, const ompl::base::State *to,
                     ompl::control::Control *result) const override
        {
            double duration = -1.0;
            return steerTo(from, to, result, duration) && duration >= 0.0 ? duration : -1.0;
        }
        bool canSteer() const override { return true; }
    };

    /// OMPL 1.5: bool steer(from, to, result, double &duration).
    template <class Base>
    class SteeringBase<false, Base> : public Base
    {
    public:
        using Base::Base;
        /// The control taking `from` to `to` into `result` and its duration; false when there is none.
        virtual bool steerTo(const ompl::base::State *from, const ompl::base::State *to, ompl::control::Control *result,
                             double &duration) const = 0;
        bool steer(const ompl::base::State *from, const ompl::base::State *to, ompl::control::Control *result,
                   double &duration) const override
        {
            return steerTo(from, to, result, duration);
        }
        bool canSteer() const override { return true; }
    };

    /// Base of a state propagator that can steer: implement steerTo() (and propagate()); steer() and
    /// canSteer() are overridden in the OMPL version's signature.
    using SteeringStatePropagator = SteeringBase<steerReturnsDuration>;

    /// Calls a propagator's steer() in the signature of the OMPL at hand: the control's duration, or
    /// a negative value when it cannot steer.
    template <class Propagator = ompl::control::StatePropagator>
    double steerDuration(const Propagator &propagator, const ompl::base::State *from, const ompl::base::State *to,
                         ompl::control::Control *result)
    {
        if constexpr (steerReturnsDuration)
            return propagator.steer(from, to, result);
        else
        {
            double duration = -1.0;
            return propagator.steer(from, to, result, duration) ? duration : -1.0;
        }
    }
}  // namespace flatlattice::detail
