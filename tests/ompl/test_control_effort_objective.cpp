#include "flatlattice/ompl/ControlEffortObjective.h"
#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/ompl/OmplPaths.h"

#include "TestUtil.h"
#include "ompl/OmplCompat.h"

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

namespace ob = ompl::base;
namespace oc = ompl::control;
using flatlattice::ControlEffortObjective;
using flatlattice::FlatLimits;
using flatlattice::FlatStateSpace;
using flatlattice::Trajectory;
using flatlattice::Vec3;

namespace
{
    std::shared_ptr<FlatStateSpace> space3(unsigned int order, double vMax = 4.0)
    {
        auto space = std::make_shared<FlatStateSpace>(3, order, FlatLimits{vMax, 50.0, 500.0});
        space->setPositionBounds(Vec3::Constant(-100), Vec3::Constant(100));
        return space;
    }
}  // namespace

// (|u|^2 + rho) duration per control; over a control path the trajectory's own cost, on every
// order; on OMPL 2.0 also through controlCost, controlMotionCost and PathControl::cost.
TEST(ControlEffortObjective, AControlPathCostsTheTrajectorysCost)
{
    flatlattice::test::Random rng;
    for (unsigned int order = 1; order <= 4; ++order)
    {
        const auto space = space3(order, 1e6);
        const auto csi = flatlattice::makeFlatControlSpaceInformation(space, 5.0, 5.0, 0.1, 1, 10);
        csi->setStateValidityChecker([](const ob::State *) { return true; });
        csi->setup();
        const double rho = 7.5;
        const ControlEffortObjective objective(csi, rho);
        EXPECT_EQ(objective.rho(), rho);
        const Trajectory t = flatlattice::test::randomTrajectory(rng, 3, order, 6, 0.4);
        const oc::PathControl path = flatlattice::toPathControl(t, csi);
        EXPECT_NEAR(objective.pathCost(path).value(), t.cost(rho), 1e-9 * t.cost(rho));
        const Vec3 u = t.primitives()[2].input();
        EXPECT_NEAR(objective.controlCostFor(path.getControl(2), 0.4).value(), (u.squaredNorm() + rho) * 0.4,
                    1e-12 * (u.squaredNorm() + rho));
        EXPECT_EQ(objective.stateCost(path.getState(1)).value(), 0.0);
        const auto measured =
            flatlattice::detail::objectiveCost(path, std::make_shared<ControlEffortObjective>(csi, rho));
        ASSERT_TRUE(measured.has_value());
        EXPECT_NEAR(measured->value(), t.cost(rho), 1e-9 * t.cost(rho));
#if OMPL_VERSION_VALUE >= 2000000
        EXPECT_EQ(objective.controlCost(path.getControl(2), 4).value(),
                  objective.controlCostFor(path.getControl(2), 4 * 0.1).value());
        EXPECT_EQ(objective.controlMotionCost(path.getState(2), path.getControl(2), 4, path.getState(3)).value(),
                  objective.controlCost(path.getControl(2), 4).value());
#endif
    }
    // with the yaw rate among the controls, a turning trajectory's control path costs its cost,
    // the yaw's effort w^2 tau included
    auto yawSpace = std::make_shared<flatlattice::FlatStateSpace>(3, 3, flatlattice::FlatLimits{1e6, 1e6, 1e6}, true);
    yawSpace->setPositionBounds(Vec3::Constant(-1e6), Vec3::Constant(1e6));
    const auto csi = flatlattice::makeFlatControlSpaceInformation(yawSpace, 5.0, 5.0, 0.1, 1, 10, 2.0);
    csi->setStateValidityChecker([](const ob::State *) { return true; });
    csi->setup();
    Trajectory turning(3, 3, flatlattice::FlatState{});
    turning.append(Vec3(1, 2, 0), 0.4, 1.5);
    turning.append(Vec3(0, -1, 3), 0.3, -0.5);
    const ControlEffortObjective objective(csi, 2.0);
    const double expected = (5.0 + 2.25 + 2.0) * 0.4 + (10.0 + 0.25 + 2.0) * 0.3;
    EXPECT_NEAR(turning.cost(2.0), expected, 1e-12 * expected);
    EXPECT_NEAR(objective.pathCost(flatlattice::toPathControl(turning, csi)).value(), expected, 1e-12 * expected);
}

// The motion cost between two states bounds the cost of every motion between them within the speed
// limit: random primitives and trajectories within it (the oracle: their exact cost), orders 1-4.
TEST(ControlEffortObjective, MotionCostNeverExceedsAMotionWithinTheSpeedLimit)
{
    flatlattice::test::Random rng;
    const double vMax = 4.0, rho = 3.0;
    for (unsigned int order = 1; order <= 4; ++order)
    {
        const auto space = space3(order, vMax);
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([](const ob::State *) { return true; });
        si->setup();
        const ControlEffortObjective objective(si, rho);
        ob::ScopedState<> a(space), b(space);
        int checked = 0, tight = 0;
        double worst = -1.0;
        for (int i = 0; i < 3000; ++i)
        {
            const Trajectory t = flatlattice::test::randomTrajectory(rng, 3, order, 1 + i % 3);
            if (t.maxMagnitude(1, flatlattice::LimitNorm::Infinity) > vMax)
                continue;
            space->setFlatState(a.get(), t.start());
            space->setFlatState(b.get(), t.end());
            const double bound = objective.motionCost(a.get(), b.get()).value(), cost = t.cost(rho);
            // A single primitive is the least-effort motion between its own end states (its
            // polynomial solves the Euler-Lagrange equation), so there the bound equals the cost
            // and only rounding parts them: 1e-9 relative up to jerk; at snap, over durations near
            // 0.1 s, the closed form's terms c_n / T^n, n up to 7, cancel to a few 1e-6 (measured:
            // at most 3.3e-6 in this test's 3,000 motions).
            const double slack = order == 4 ? 1e-5 : 1e-9;
            ASSERT_LE(bound, cost * (1 + slack)) << "order " << order << ", case " << i;
            worst = std::max(worst, bound / cost - 1);
            tight += bound > 0.5 * cost;
            ++checked;
        }
        EXPECT_GT(checked, 300) << "order " << order;
        EXPECT_GT(tight, checked / 10) << "order " << order;  // a bound, not a zero
        std::printf("order %u: %d motions, the bound at most %.3g above their cost\n", order, checked, worst);
        // at rest, staying costs nothing; moving, a state cannot return to itself for free
        flatlattice::FlatState rest;
        rest.p() = Vec3(1, 2, 3);
        space->setFlatState(a.get(), rest);
        EXPECT_EQ(objective.motionCost(a.get(), a.get()).value(), 0.0);
    }
}

TEST(ControlEffortObjective, MisuseIsRefusedNamingTheCulprit)
{
    const auto space = space3(2);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State *) { return true; });
    si->setup();
    auto message = [](auto &&f) { return flatlattice::test::invalidArgumentOf(f); };
    EXPECT_NE(message([&] { ControlEffortObjective(si, -1.0); }).find("rho must be finite and >= 0"),
              std::string::npos);
    EXPECT_NE(message([&] { ControlEffortObjective(si, std::nan("")); }).find("rho"), std::string::npos);
    auto rv = std::make_shared<ob::RealVectorStateSpace>(3);
    rv->setBounds(-1, 1);
    auto rvsi = std::make_shared<ob::SpaceInformation>(rv);
    EXPECT_NE(message([&] { ControlEffortObjective(rvsi, 1.0); }).find("needs a FlatStateSpace"), std::string::npos);
    auto controls = std::make_shared<oc::RealVectorControlSpace>(space, 2);
    auto wrong = std::make_shared<oc::SpaceInformation>(space, controls);
    EXPECT_NE(message([&] { ControlEffortObjective(wrong, 1.0); }).find("RealVectorControlSpace of dimension 3"),
              std::string::npos);
    const ControlEffortObjective geometric(si, 1.0);
    auto csi = flatlattice::makeFlatControlSpaceInformation(space, 1.0, 1.0, 0.1);
    oc::Control *c = csi->allocControl();
    EXPECT_NE(message([&] { geometric.controlCostFor(c, 1.0); }).find("need a control SpaceInformation"),
              std::string::npos);
    const ControlEffortObjective control(csi, 1.0);
    EXPECT_NE(message([&] { control.controlCostFor(c, -0.1); }).find("duration must be >= 0"), std::string::npos);
    csi->freeControl(c);
}
