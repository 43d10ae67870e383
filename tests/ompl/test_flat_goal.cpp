// FlatGoalRegion: the position ball and the derivative tolerances, sampling inside them, bad
// tolerances refused; LatticePlanner and OMPL's control planners end inside the region.
#include "flatlattice/ompl/FlatGoal.h"
#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/OmplPaths.h"
#include "flatlattice/planner/LatticePlanner.h"

#include "OmplTestUtil.h"
#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/control/SimpleSetup.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cmath>
#include <limits>

namespace ob = ompl::base;
namespace oc = ompl::control;
using flatlattice::FlatGoalRegion;
using flatlattice::FlatState;
using flatlattice::Trajectory;
using flatlattice::Vec3;
using flatlattice::test::controlSi;
using flatlattice::test::flat;

namespace
{
    // OMPL's seed must be set before its first generator exists: before main()
    const bool kSeeded = (ompl::RNG::setSeed(flatlattice::test::kSeed), true);

    constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST(FlatGoalRegion, PositionBallAndDerivativeTolerances)
{
    auto si = controlSi(3, 1.0, 0.1);
    FlatState goal;
    goal.p() = Vec3(1, 2, 3);
    goal.v() = Vec3(1, 0, 0);
    const FlatGoalRegion region(si, goal, 0.5, 0.2, 1.0);
    EXPECT_DOUBLE_EQ(region.positionTolerance(), 0.5);
    ob::ScopedState<> s(si->getStateSpace());
    FlatState x = goal;
    x.p() += Vec3(0.5, 0, 0);  // on the boundary: closed ball
    flat(si)->setFlatState(s.get(), x);
    double d = -1.0;
    EXPECT_TRUE(region.isSatisfied(s.get(), &d));
    EXPECT_DOUBLE_EQ(d, 0.5);
    x.v() += Vec3(0, 0.3, 0);  // 0.1 over the velocity tolerance
    flat(si)->setFlatState(s.get(), x);
    EXPECT_FALSE(region.isSatisfied(s.get(), &d));
    EXPECT_NEAR(d, 0.6, 1e-12);
    EXPECT_NEAR(region.distanceGoal(s.get()), 0.6, 1e-12);
    x.v() = goal.v();
    x.a() = Vec3(0, 0, 1.5);
    flat(si)->setFlatState(s.get(), x);
    EXPECT_FALSE(region.isSatisfied(s.get()));
    x.a() = Vec3(0, 0, 0.9);
    flat(si)->setFlatState(s.get(), x);
    EXPECT_TRUE(region.isSatisfied(s.get()));
    x.v() = Vec3(std::nan(""), 0, 0);
    flat(si)->setFlatState(s.get(), x);
    EXPECT_FALSE(region.isSatisfied(s.get()));  // NaN never satisfies

    // the goal state OMPL's planners sample is the goal itself
    ob::ScopedState<> sampled(si->getStateSpace());
    region.sampleGoal(sampled.get());
    EXPECT_EQ(flat(si)->getFlatState(sampled.get()).p(), goal.p());

    EXPECT_THROW(FlatGoalRegion(si, goal, -0.1), std::invalid_argument);
    EXPECT_THROW(FlatGoalRegion(si, goal, kInf), std::invalid_argument);
    EXPECT_THROW(FlatGoalRegion(si, goal, 0.5, std::nan("")), std::invalid_argument);
    EXPECT_THROW(FlatGoalRegion(si, goal, 0.5, 1.0, -1.0), std::invalid_argument);
    FlatState bad = goal;
    bad.v().x() = kInf;
    EXPECT_THROW(FlatGoalRegion(si, bad, 0.5), std::invalid_argument);
}

TEST(FlatGoalRegion, AYawWithinItsToleranceModuloAWholeTurn)
{
    constexpr double kPi = 3.14159265358979323846;
    auto space = std::make_shared<flatlattice::FlatStateSpace>(3, 2, flatlattice::FlatLimits{}, true);
    space->setPositionBounds(Vec3::Zero(), Vec3::Constant(4.0));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State *) { return true; });
    si->setup();
    FlatState goal;
    goal.p() = Vec3(1, 2, 3);
    goal.yaw = 3.0;
    const FlatGoalRegion region(si, goal, 0.5, kInf, kInf, 0.25);
    EXPECT_EQ(region.yawTolerance(), 0.25);
    ob::ScopedState<> s(space);
    FlatState x = goal;
    for (const auto &[yaw, inside] : std::vector<std::pair<double, bool>>{
             {3.0, true}, {3.2, true}, {-3.05, true} /* 3.233 modulo 2 pi */, {2.7, false}, {-2.8, false}})
    {
        x.yaw = yaw;
        space->setFlatState(s.get(), x);
        EXPECT_EQ(region.isSatisfied(s.get()), inside) << yaw;
    }
    x.yaw = 2.5;  // 0.25 beyond the tolerance
    space->setFlatState(s.get(), x);
    EXPECT_NEAR(region.distanceGoal(s.get()), 0.25, 1e-12);
    x.yaw = 3.0 - 2.0 * kPi;
    space->setFlatState(s.get(), x);
    EXPECT_TRUE(region.isSatisfied(s.get()));
    // free by default; a finite tolerance needs a space with yaw, and a finite goal yaw
    EXPECT_TRUE(std::isinf(FlatGoalRegion(si, goal, 0.5).yawTolerance()));
    EXPECT_THROW(FlatGoalRegion(si, goal, 0.5, kInf, kInf, -0.1), std::invalid_argument);
    FlatState nanYaw = goal;
    nanYaw.yaw = std::nan("");
    EXPECT_THROW(FlatGoalRegion(si, nanYaw, 0.5, kInf, kInf, 0.1), std::invalid_argument);
    auto noYaw = controlSi(3, 1.0, 0.1);
    EXPECT_THROW(FlatGoalRegion(noYaw, goal, 0.5, kInf, kInf, 0.1), std::invalid_argument);
    EXPECT_NO_THROW(FlatGoalRegion(noYaw, goal, 0.5));
}

TEST(FlatGoalRegion, LatticePlannerAndOmplPlannersEndInsideIt)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    for (const bool lattice : {true, false})
    {
        auto si = controlSi(2, 2.0, 0.1);
        flat(si)->setPositionBounds(Vec3(-1, -1, -1), Vec3(4, 4, 4));
        si->setup();
        oc::SimpleSetup ss(si);
        ob::ScopedState<> start(si->getStateSpace());
        flat(si)->setFlatState(start.get(), FlatState{});
        ss.setStartState(start);
        FlatState goal;
        goal.p() = Vec3(2, 1, 0.5);
        // the velocity tolerance is the goal's only: the lattice's own parameter is left at infinity
        auto region = std::make_shared<FlatGoalRegion>(si, goal, 0.4, 0.5);
        ss.setGoal(region);
        if (lattice)
        {
            auto planner = std::make_shared<flatlattice::LatticePlanner>(si);
            planner->setTau(0.5);
            planner->setUMax(2.0);
            ss.setPlanner(planner);
        }
        else
            ss.setPlanner(std::make_shared<oc::RRT>(si));
        ss.setup();
        // a budget in iterations (RRT polls the condition once per iteration), not seconds
        auto calls = std::make_shared<unsigned long>(0);
        const ob::PlannerStatus status =
            ss.solve(ob::PlannerTerminationCondition([calls] { return ++*calls > 200000; }));
        ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << (lattice ? "lattice" : "RRT");
        const oc::PathControl &path = ss.getSolutionPath();
        const ob::State *end = path.getState(path.getStateCount() - 1);
        EXPECT_TRUE(region->isSatisfied(end)) << (lattice ? "lattice" : "RRT");
        EXPECT_LE((flat(si)->getFlatState(end).v()).norm(), 0.5 + 1e-12);
        const Trajectory t = flatlattice::trajectoryOfControlPath(path);
        EXPECT_LE((t.end().p() - goal.p()).norm(), 0.4 + 1e-9);
    }
}
