/// @file YawAudit.h
/// @brief The dense-oracle audit of a plan with the yaw planned (flatlattice-reliability yaw and its
/// test): the quadrotor frame turned by the planned yaw against the whole cloud, the derivative
/// and flight limits, the yaw rate, the heading and the start and goal yaws, each measured without
/// the planner's own checks.
#pragma once

#include "MotionMetrics.h"
#include "RandomQueries.h"

#include "flatlattice/io/Scene.h"
#include "flatlattice/planner/LatticePlanner.h"

#include <ompl/base/PlannerTerminationCondition.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

namespace flatlattice::bench
{
    /// What planning and auditing a query of the yaw set gave: empty `problem` when the plan (if
    /// any) keeps every limit.
    struct YawAudit
    {
        ompl::base::PlannerStatus status;
        std::optional<Trajectory> trajectory;
        unsigned long long expansions = 0;
        std::string problem;   ///< the first limit broken, in words
        bool contact = false;  ///< the turned frame touches the cloud (DenseMotionOracle, 1 ms)
        SampledFlight flight;  ///< thrust, tilt, body rate, yaw rate and heading every millisecond
        bool ok() const { return problem.empty(); }
    };

    /// @brief Plans query `y` with the scene's planner settings within `maxExpansions` (no clock),
    /// then audits an exact solution: no contact of the turned frame with the cloud at any
    /// millisecond (DenseMotionOracle); positions in bounds and |v|, |a|, |j| within the limits
    /// (measureMotion, exact per primitive); thrust, tilt, roll/pitch rate, yaw rate (finite
    /// differences of the sampled yaw) and heading error within the scene's limits at every
    /// millisecond (sampleFlight), each with 1e-9 relative slack for rounding; the start's yaw
    /// and, when the goal gives one, the end's yaw within its tolerance.
    inline YawAudit auditYawQuery(const YawQuery &y, unsigned int maxExpansions)
    {
        const Scene &s = y.scene;
        YawAudit a;
        const auto planning = makeScenePlanning(s, "", {{"max_expansions", std::to_string(maxExpansions)}});
        planning.planner->setup();
        a.status = planning.planner->solve(ompl::base::plannerNonTerminatingCondition());
        auto &lattice = dynamic_cast<LatticePlanner &>(*planning.planner);
        a.expansions = lattice.expansions();
        if (a.status != ompl::base::PlannerStatus::EXACT_SOLUTION || !lattice.getTrajectory())
            return a;
        a.trajectory = lattice.getTrajectory();
        const Trajectory &t = *a.trajectory;
        std::ostringstream problem;
        const DenseMotionOracle oracle(s.compoundBody(), s.obstacles, nullptr);
        const MotionMetrics m = measureMotion(t, oracle, s.limits, s.limitNorm, s.boundsLow, s.boundsHigh);
        a.contact = !m.collisionFree;
        a.flight = sampleFlight(t, 1e-3, y.headingMinSpeed);
        const SampledFlight &f = a.flight;
        const double slack = 1e-9;
        if (a.contact)
            problem << "contact at " << oracle.firstContact(t) << " s; ";
        if (!m.limitsRespected)
            problem << "bounds or v/a/j limits broken; ";
        if (f.minThrust < s.thrustMin * (1 - slack) || f.maxThrust > s.thrustMax * (1 + slack))
            problem << "thrust [" << f.minThrust << ", " << f.maxThrust << "]; ";
        if (f.maxTiltDeg > s.tiltMax * (1 + slack))
            problem << "tilt " << f.maxTiltDeg << " deg; ";
        if (f.maxBodyRate > s.bodyRateMax * (1 + slack))
            problem << "roll/pitch rate " << f.maxBodyRate << " rad/s; ";
        if (f.maxYawRate > s.yawRateMax * (1 + slack))
            problem << "yaw rate " << f.maxYawRate << " rad/s; ";
        if (f.maxHeadingErrorDeg > s.fovHalfAngle * (1 + slack))
            problem << "heading " << f.maxHeadingErrorDeg << " deg off the velocity; ";
        if (std::abs(wrapAngle(t.start().yaw - s.start.yaw)) > slack)
            problem << "start yaw " << t.start().yaw << "; ";
        if (std::abs(wrapAngle(t.end().yaw - s.goalState.yaw)) > s.goalYawTolerance * (1 + slack) + slack)
            problem << "end yaw " << t.end().yaw << " against the goal's " << s.goalState.yaw << "; ";
        if ((t.end().p() - s.goal).norm() > s.goalTolerance + slack)
            problem << "end outside the goal ball; ";
        a.problem = problem.str();
        return a;
    }
}  // namespace flatlattice::bench
