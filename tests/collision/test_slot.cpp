// The gap test of RA-L 2018: a wall with a vertical slot narrower than the body's diameter. The
// ellipsoid passes by rolling; the sphere of the same radius cannot pass at all.
#include "flatlattice/collision/EllipsoidValidityChecker.h"
#include "flatlattice/collision/PointCloudObstacles.h"
#include "flatlattice/core/Flatness.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/planner/LatticePlanner.h"

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/util/Console.h>
#include "ompl/OmplCompat.h"

#include <cmath>
#include <cstdio>

namespace ob = ompl::base;
using flatlattice::EllipsoidBody;
using flatlattice::Vec3;

namespace
{
    constexpr double kR = 0.35, kH = 0.1, kSlot = 0.55, kWallX = 2.0, kWallThickness = 0.04, kSpacing = 0.02;

    /// Points of a wall at x = 2 (two faces 4 cm apart) with a slot |y| < kSlot / 2 from floor to ceiling.
    std::vector<Vec3> slotWall()
    {
        std::vector<Vec3> pts;
        for (double x = kWallX; x <= kWallX + kWallThickness + 1e-9; x += kSpacing)
            for (double y = -3.0; y <= 3.0 + 1e-9; y += kSpacing)
                for (double z = 0.0; z <= 3.0 + 1e-9; z += kSpacing)
                    if (std::abs(y) >= kSlot / 2)
                        pts.emplace_back(x, y, z);
        return pts;
    }

    /// Roll needed for the half-width of the body's section across the slot to fit kSlot / 2:
    /// a body rolled by phi about x is sqrt(r^2 cos^2 phi + h^2 sin^2 phi) wide along y.
    double requiredRoll()
    {
        const double w = kSlot / 2;
        return std::acos(std::sqrt((w * w - kH * kH) / (kR * kR - kH * kH)));
    }

    struct Outcome
    {
        ob::PlannerStatus status;
        std::optional<flatlattice::Trajectory> trajectory;
        unsigned long long expansions;
    };

    Outcome plan(const EllipsoidBody &body, flatlattice::PrimitiveCheck mode, unsigned int maxExpansions)
    {
        // the paper's per-axis limits (its slot experiment)
        auto space = std::make_shared<flatlattice::FlatStateSpace>(
            3, 2, flatlattice::FlatLimits{5.0, 10.0, 100.0, flatlattice::LimitNorm::Infinity});
        space->setPositionBounds(Vec3(0, -1.5, 1.0), Vec3(4, 1.5, 2.0));
        auto si = std::make_shared<ob::SpaceInformation>(space);
        static const auto cloud = std::make_shared<flatlattice::PointCloudObstacles>(slotWall());
        flatlattice::EllipsoidCheckSettings settings;
        settings.mode = mode;
        si->setStateValidityChecker(std::make_shared<flatlattice::EllipsoidValidityChecker>(si, body, cloud, settings));
        si->setup();
        flatlattice::FlatState s, g;
        s.p() = Vec3(0.5, 0, 1.5);
        g.p() = Vec3(3.5, 0, 1.5);
        const auto pdef = flatlattice::makeProblemDefinition(si, s, g, 0.3);
        flatlattice::LatticePlanner planner(si);
        planner.setTau(0.2);
        planner.setUMax(10.0);
        planner.setUSamples(1);
        planner.setRho(100.0);
        planner.setMaxExpansions(maxExpansions);
        planner.setProblemDefinition(pdef);
        planner.setup();
        Outcome o;
        o.status = planner.solve(ob::plannerNonTerminatingCondition());
        o.trajectory = planner.getTrajectory();
        o.expansions = planner.expansions();
        return o;
    }

    /// Largest tilt of the trajectory while the body's centre is within the wall's x range.
    double tiltAtSlot(const flatlattice::Trajectory &traj)
    {
        double best = 0.0;
        for (double t = 0; t <= traj.duration(); t += 1e-3)
        {
            const auto s = traj.evaluate(t);
            if (s.p().x() >= kWallX && s.p().x() <= kWallX + kWallThickness)
                best = std::max(best, flatlattice::Flatness::tilt(s.a()));
        }
        return best;
    }
}  // namespace

TEST(Slot, EllipsoidRollsThroughAndTheSphereCannot)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const double needed = requiredRoll();
    EXPECT_NEAR(needed * 180 / M_PI, 40.3, 0.1);  // about 40 degrees, as the issue says
    for (auto mode : {flatlattice::PrimitiveCheck::Certified, flatlattice::PrimitiveCheck::Sampled})
    {
        const Outcome e = plan(EllipsoidBody(kR, kH), mode, 200000);
        ASSERT_EQ(e.status, ob::PlannerStatus::EXACT_SOLUTION) << e.status.asString();
        const double tilt = tiltAtSlot(*e.trajectory);
        std::printf(
            "%s: ellipsoid through the %.2f m slot with %llu expansions, tilt at the slot %.1f deg (needs "
            "%.1f)\n",
            mode == flatlattice::PrimitiveCheck::Certified ? "certified" : "sampled", kSlot, e.expansions,
            tilt * 180 / M_PI, needed * 180 / M_PI);
        EXPECT_GE(tilt, needed);
        // the centre really crosses the wall inside the slot
        bool crossed = false;
        for (double t = 0; t <= e.trajectory->duration(); t += 1e-3)
        {
            const auto s = e.trajectory->evaluate(t);
            if (std::abs(s.p().x() - kWallX) < 0.01)
            {
                crossed = true;
                EXPECT_LT(std::abs(s.p().y()), kSlot / 2);
            }
        }
        EXPECT_TRUE(crossed);
    }
    const Outcome sphere = plan(flatlattice::SphereBody(kR), flatlattice::PrimitiveCheck::Certified, 200000);
    // no solution exists on this lattice: the search runs out of states (exhausted), not of budget
    EXPECT_EQ(sphere.status, flatlattice::detail::kExhaustedStatus);
    std::printf("sphere: lattice exhausted after %llu expansions, no solution\n", sphere.expansions);
}
