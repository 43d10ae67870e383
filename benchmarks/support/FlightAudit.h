/// @file FlightAudit.h
/// @brief An independent audit of a flight of the flight loop (flatlattice::flyScene): what it
/// promises, checked by brute force against the whole scene and a replay of the scans.
#pragma once

#include "MotionMetrics.h"

#include "flatlattice/flight/FlightLoop.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace flatlattice::bench
{
    /// What an audit found: empty `problem` when the flight keeps every promise.
    struct FlightAudit
    {
        std::string problem;   ///< the first promise broken, in words
        bool contact = false;  ///< the executed trajectory touches an obstacle of the whole scene
        bool ok() const { return problem.empty(); }
    };

    /// The settings of flight i of the reliability set (flatlattice-reliability fly and its tests):
    /// a sensor range of 2 to 5 m in steps of 0.5 by its index, plans bounded by 30,000 expansions
    /// (not the clock), at most 60 s of flight.
    inline FlightLoopSettings reliabilityFlightSettings(unsigned int i)
    {
        FlightLoopSettings s;
        s.sensorRange = 2.0 + 0.5 * (i % 7);
        s.planTimeLimit = std::numeric_limits<double>::infinity();
        s.planExpansions = 30000;
        s.maxFlightTime = 60.0;
        return s;
    }

    /// @brief The flight's promises, each checked without the loop's own machinery:
    /// - the executed trajectory touches no obstacle of the whole scene (DenseMotionOracle, 1 ms)
    ///   and keeps the bounds and the limits (measureMotion); its yaw starts at the start's, turns
    ///   within yaw_rate_max (not at all when the scene plans none) and keeps the heading
    ///   constraint (sampleFlight, 1 ms), and a flight that reaches the goal ends within the goal's
    ///   yaw tolerance;
    /// - the scans are the executed trajectory's positions every sensor period;
    /// - the vehicle hovering where the flight ends touches nothing;
    /// - every commitment starts where the executed trajectory is at its `from`, ends at rest
    ///   (the level body there touching nothing) unless it runs to the goal, touches nothing (the
    ///   oracle), and at every 1 ms sample keeps
    ///   every part of the body (turned by the sampled attitude and yaw) within range - its reach
    ///   of a scan made before its plan, one scan per part (brute force over
    ///   the scans; infinite ranges skip this).
    inline FlightAudit auditFlight(const Scene &scene, const FlightLoopSettings &s, const FlightResult &r)
    {
        FlightAudit out;
        auto fail = [&](const std::string &what)
        {
            if (out.problem.empty())
                out.problem = what;
        };
        const DenseMotionOracle oracle(scene.compoundBody(), scene.obstacles, nullptr);
        const CompoundBody body = scene.compoundBody();
        if (!oracle.collisionFree(r.executed))
        {
            out.contact = true;
            fail("the executed trajectory touches an obstacle at " + std::to_string(oracle.firstContact(r.executed)) +
                 " s");
        }
        // the vehicle at rest after its last motion hovers there, its body level (below jerk
        // control a primitive's attitude is its input's, not the hover's)
        auto hoverAt = [&](const FlatState &end)
        {
            Trajectory hover(scene.dim, scene.order, end);
            hover.append(Vec3::Zero(), 0.01);
            return hover;
        };
        if (!oracle.collisionFree(hoverAt(r.executed.end())))
            fail("the vehicle, hovering where the flight ends, touches an obstacle");
        const MotionMetrics m =
            measureMotion(r.executed, oracle, scene.limits, scene.limitNorm, scene.boundsLow, scene.boundsHigh);
        if (!m.limitsRespected)
            fail("the executed trajectory leaves the bounds or breaks a limit");
        // the yaw: continuous from the start's, within its rate limit and the heading constraint
        // every millisecond, and within the goal's tolerance where the flight ends there
        const SampledFlight f = sampleFlight(
            r.executed, 1e-3,
            std::isfinite(scene.fovHalfAngle) ? scene.fovMinSpeed : std::numeric_limits<double>::infinity());
        if (std::abs(wrapAngle(r.executed.start().yaw - scene.start.yaw)) > 1e-9)
            fail("the executed trajectory does not start at the start's yaw");
        if (f.maxYawRate > (scene.planYaw ? scene.yawRateMax : 0.0) * (1 + 1e-9) + 1e-9)
            fail("the yaw turns at " + std::to_string(f.maxYawRate) + " rad/s");
        if (f.maxHeadingErrorDeg > scene.fovHalfAngle * (1 + 1e-9))
            fail("the heading is " + std::to_string(f.maxHeadingErrorDeg) + " degrees off the velocity");
        if (r.status == FlightStatus::Reached && std::abs(wrapAngle(r.executed.end().yaw - scene.goalState.yaw)) >
                                                     scene.goalYawTolerance * (1 + 1e-9) + 1e-9)
            fail("the flight ends at yaw " + std::to_string(r.executed.end().yaw) + ", beyond the goal's tolerance");
        for (std::size_t i = 0; i < r.scans.size(); ++i)
            if ((r.scans[i] - r.executed.evaluate(static_cast<double>(i) * s.sensorPeriod).p()).norm() > 1e-9)
                fail("scan " + std::to_string(i) + " is not where the vehicle was");
        for (std::size_t k = 0; k < r.commitments.size(); ++k)
        {
            const Commitment &c = r.commitments[k];
            const std::string name = "commitment " + std::to_string(k);
            if (c.primitives.empty() || c.scans > r.scans.size() || c.from < c.planStart + s.replanPeriod - 1e-9 ||
                c.scans != static_cast<std::size_t>(std::floor(c.planStart / s.sensorPeriod + 1e-9)) + 1)
            {
                fail(name + " is malformed");
                continue;
            }
            Trajectory part(scene.dim, scene.order, c.primitives.front().start());
            for (const Primitive &p : c.primitives)
                part.append(p);
            if ((part.start().p() - r.executed.evaluate(c.from).p()).norm() > 1e-6 ||
                std::abs(wrapAngle(part.start().yaw - r.executed.evaluate(c.from).yaw)) > 1e-6)
                fail(name + " does not start where the vehicle is, at its yaw");
            for (unsigned int d = 1; d < scene.order && !c.toGoal; ++d)
                if (part.end().d[d].norm() > 1e-6)
                    fail(name + " does not end at rest");
            if (!oracle.collisionFree(part))
                fail(name + " touches an obstacle");
            if (!c.toGoal && !oracle.collisionFree(hoverAt(part.end())))
                fail(name + " ends where the body, level at rest, touches an obstacle");
            if (std::isinf(s.sensorRange))
                continue;
            bool inside = true;
            for (const TrajectorySample &sample : part.sample(1e-3))
            {
                const Eigen::Matrix3d R = CompoundBody::rotation(sample.state.a(), scene.order >= 2, sample.state.yaw);
                for (const BodyPart &bodyPart : body.parts())
                {
                    const Vec3 centre = sample.state.p() + R * bodyPart.offset;
                    double nearest = std::numeric_limits<double>::infinity();
                    for (std::size_t i = 0; i < c.scans; ++i)
                        nearest = std::min(nearest, (centre - r.scans[i]).norm());
                    inside = inside && nearest <= s.sensorRange - bodyPart.shape.reach() + 1e-9;
                }
                if (!inside)
                {
                    fail(name + " leaves the known space at " + std::to_string(sample.t) + " s");
                    break;
                }
            }
        }
        return out;
    }
}  // namespace flatlattice::bench
