#include "flatlattice/core/PrimitiveValidityChecker.h"
#include "flatlattice/ompl/ControlEffortObjective.h"
#include "flatlattice/ompl/FlatGoal.h"
#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/ompl/OmplPaths.h"
#include "flatlattice/planner/LatticePlanner.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/control/SimpleSetup.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>
#include "ompl/OmplCompat.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <queue>
#include <set>
#include <sstream>

namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace oc = ompl::control;
using flatlattice::FlatLimits;
using flatlattice::FlatState;
using flatlattice::FlatStateSpace;
using flatlattice::LatticePlanner;
using flatlattice::Vec3;

namespace
{
    /// Vertical cylinders (discs in 2-D) as obstacles, a plain function of position.
    struct Obstacles
    {
        std::vector<std::pair<Vec3, double>> balls;
        /// Outside every disc; with an allowance, outside every disc shrunk by allowance * r^-1.
        bool free(const Vec3 &p, double allowance = 0.0) const
        {
            for (const auto &[c, r] : balls)
                if ((p - c).head<2>().norm() <= r - allowance / r)
                    return false;
            return true;
        }
    };

    /// A budget in expansions, never in seconds.
    ob::PlannerTerminationCondition neverTerminate()
    {
        return ob::plannerNonTerminatingCondition();
    }

    std::shared_ptr<FlatStateSpace> makeSpace(unsigned int dim, unsigned int order)
    {
        auto space = std::make_shared<FlatStateSpace>(dim, order, FlatLimits{2.0, 2.0, 4.0});
        space->setPositionBounds(Vec3(-1, -3, 0), Vec3(7, 3, 3));
        return space;
    }

    void setStartGoal(const ob::SpaceInformationPtr &si, const ob::ProblemDefinitionPtr &pdef, const Vec3 &start,
                      const Vec3 &goal, double tolerance)
    {
        ob::ScopedState<> s(si->getStateSpace()), g(si->getStateSpace());
        FlatState fs, fg;
        fs.p() = start;
        fg.p() = goal;
        flatlattice::writeFlatState(si->getStateSpace().get(), fs, s.get());
        flatlattice::writeFlatState(si->getStateSpace().get(), fg, g.get());
        pdef->clearStartStates();
        pdef->addStartState(s);
        pdef->setGoalState(g, tolerance);
    }

    /// Independent checks of a returned trajectory: continuity, limits and collisions at 1 ms.
    /// A plain state checker is called at most `spacing` metres apart along each primitive (the
    /// SI's resolution times the diagonal of the position bounds); a path through two free samples
    /// that close penetrates a disc of radius r by at most about spacing^2 / (8 r), so the discs
    /// are shrunk by twice that (the path's bend included).
    void expectSound(const flatlattice::Trajectory &traj, const Obstacles &obstacles, const LatticePlanner &planner,
                     const Vec3 &goal, double tolerance)
    {
        const auto *space = dynamic_cast<const FlatStateSpace *>(planner.getSpaceInformation()->getStateSpace().get());
        ASSERT_NE(space, nullptr);
        const ob::RealVectorBounds bounds = space->getPositionBounds();
        double diagonal = 0.0;
        for (std::size_t i = 0; i < bounds.low.size(); ++i)
            diagonal += (bounds.high[i] - bounds.low[i]) * (bounds.high[i] - bounds.low[i]);
        const double spacing =
            planner.getSpaceInformation()->getStateValidityCheckingResolution() * std::sqrt(diagonal);
        const double allowance = spacing * spacing / 4.0;
        const double dt = 1e-3;
        for (double t = 0.0; t <= traj.duration(); t += dt)
        {
            const FlatState s = traj.evaluate(t);
            ASSERT_TRUE(obstacles.free(s.p(), allowance)) << "collision at t = " << t;
            if (traj.order() >= 2)
            {
                ASSERT_LE(s.v().cwiseAbs().maxCoeff(), planner.getVMax() * (1 + 1e-9)) << "t = " << t;
            }
            if (traj.order() >= 3)
            {
                ASSERT_LE(s.a().cwiseAbs().maxCoeff(), planner.getAMax() * (1 + 1e-9)) << "t = " << t;
            }
        }
        for (std::size_t i = 1; i < traj.size(); ++i)
            EXPECT_TRUE(traj.primitives()[i].start().equalTo(traj.primitives()[i - 1].end(), traj.order()));
        EXPECT_LE((traj.end().p() - goal).norm(), tolerance);
    }

    const Obstacles kPillar{{{Vec3(3.0, 0.0, 0.0), 1.0}}};

    /// The limits of the random disc problems (velocity 1.5, acceleration 1.5, jerk 3, Euclidean).
    const FlatLimits kDiscLimits{1.5, 1.5, 3.0};

    /// The space of the random disc problems: planar, positions in [-4, 4]^2.
    std::shared_ptr<FlatStateSpace> discSpace(unsigned int order, bool yaw = false)
    {
        auto space = std::make_shared<FlatStateSpace>(2, order, kDiscLimits, yaw);
        space->setPositionBounds(Vec3(-4, -4, 0), Vec3(4, 4, 1));
        return space;
    }

    /// Up to three random discs in the 2-D test box, none touching the start at the origin.
    Obstacles randomDiscs(flatlattice::test::Random &rng)
    {
        Obstacles obstacles;
        for (int i = 0; i < 3; ++i)
            obstacles.balls.push_back({rng.vector(2.5, 2), rng.uniform(0.3, 0.8)});
        obstacles.balls.erase(std::remove_if(obstacles.balls.begin(), obstacles.balls.end(),
                                             [](const auto &b) { return b.first.norm() < b.second + 0.2; }),
                              obstacles.balls.end());
        return obstacles;
    }

    /// randomDiscs() moved into a box of half-width `box` (centres scaled by box / 2.5, radii by
    /// box / radiusDivisor).
    Obstacles randomDiscsIn(flatlattice::test::Random &rng, double box, double radiusDivisor)
    {
        Obstacles obstacles;
        for (const auto &[c, r] : randomDiscs(rng).balls)
            obstacles.balls.push_back({c * box / 2.5, r * box / radiusDivisor});
        return obstacles;
    }

    /// A SpaceInformation checking the discs, and a problem from the origin to `goal` within `tolerance`.
    std::pair<ob::SpaceInformationPtr, ob::ProblemDefinitionPtr> discProblem(
        const std::shared_ptr<FlatStateSpace> &space, const Obstacles &obstacles, const Vec3 &goal, double tolerance)
    {
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([space, obstacles](const ob::State *s)
                                    { return obstacles.free(space->getPosition(s)); });
        si->setup();
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        setStartGoal(si, pdef, Vec3::Zero(), goal, tolerance);
        return {si, pdef};
    }

    /// The pillar problem with jerk control and 25 controls, where the plain search grows.
    std::shared_ptr<LatticePlanner> jerkPillarPlanner()
    {
        auto space = std::make_shared<FlatStateSpace>(2, 3, FlatLimits{3.0, 4.0, 30.0});
        space->setPositionBounds(Vec3(-1, -3, 0), Vec3(7, 3, 0));
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([space](const ob::State *st) { return kPillar.free(space->getPosition(st)); });
        si->setup();
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        setStartGoal(si, pdef, Vec3::Zero(), Vec3(6, 0, 0), 0.5);
        auto planner = std::make_shared<LatticePlanner>(si);
        planner->setTau(0.3);
        planner->setUMax(10.0);
        planner->setUSamples(2);
        planner->setRho(20.0);
        planner->setEpsilon(1.0);  // the paper's A*, one solve to the lattice optimum
        planner->setAnytime(false);
        planner->setProblemDefinition(pdef);
        return planner;
    }
    /// Sets the planner up and solves to its own budget: its plan, or null unless the solution is exact.
    const flatlattice::Trajectory *exactPlan(LatticePlanner &planner)
    {
        planner.setup();
        if (planner.solve(neverTerminate()) != ob::PlannerStatus::EXACT_SOLUTION)
            return nullptr;
        return &*planner.getTrajectory();
    }
}  // namespace

class LatticePlannerGeometric : public ::testing::TestWithParam<std::tuple<unsigned int, unsigned int>>
{
};

// OMPL's PlannerTest sequence (clear, solve, clear, solve, solve twice, always-terminating, tiny
// time limit) in a SimpleSetup with nothing flatlattice-specific but the planner.
TEST_P(LatticePlannerGeometric, ConformanceAndSoundSolutions)
{
    const auto [dim, order] = GetParam();
    auto space = makeSpace(dim, order);
    og::SimpleSetup ss(space);
    ss.setStateValidityChecker([&](const ob::State *s) { return kPillar.free(space->getPosition(s)); });
    auto planner = std::make_shared<LatticePlanner>(ss.getSpaceInformation());
    planner->setTau(0.5);
    planner->setMaxExpansions(200000);
    ss.setPlanner(planner);
    const double z = dim == 3 ? 1.0 : 0.0;
    const Vec3 start(0, 0, z), goal(6, 0, z);
    setStartGoal(ss.getSpaceInformation(), ss.getProblemDefinition(), start, goal, 0.5);
    ss.setup();

    ASSERT_EQ(ss.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    ASSERT_TRUE(planner->getTrajectory());
    const double cost = planner->getTrajectory()->cost(planner->getRho());
    EXPECT_TRUE(ss.getSolutionPath().check());
    expectSound(*planner->getTrajectory(), kPillar, *planner, goal, 0.5);
    EXPECT_GT(planner->expansions(), 0u);

    ss.clear();
    ASSERT_EQ(ss.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_DOUBLE_EQ(planner->getTrajectory()->cost(planner->getRho()), cost);
    // solving again without clear() returns the same solution
    ASSERT_EQ(ss.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_DOUBLE_EQ(planner->getTrajectory()->cost(planner->getRho()), cost);

    ss.clear();
    EXPECT_EQ(ss.solve(ob::plannerAlwaysTerminatingCondition()), ob::PlannerStatus::TIMEOUT);
    EXPECT_FALSE(planner->getTrajectory());
    // solving on after a timeout, without clear(), still finds the start
    ASSERT_EQ(ss.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_DOUBLE_EQ(planner->getTrajectory()->cost(planner->getRho()), cost);
    ss.clear();
    const auto tiny = ss.solve(1e-6);
    EXPECT_TRUE(tiny == ob::PlannerStatus::TIMEOUT || tiny == ob::PlannerStatus::APPROXIMATE_SOLUTION ||
                tiny == ob::PlannerStatus::EXACT_SOLUTION);

    // planner data: expanded states and primitives with costs
    ss.clear();
    ss.solve(neverTerminate());
    ob::PlannerData data(ss.getSpaceInformation());
    planner->getPlannerData(data);
    EXPECT_GT(data.numVertices(), planner->expansions());
    EXPECT_EQ(data.numStartVertices(), 1u);
    std::vector<unsigned int> edges;
    ASSERT_GT(data.getEdges(0, edges), 0u);
    ob::Cost c;
    ASSERT_TRUE(data.getEdgeWeight(0, edges[0], &c));
    EXPECT_GE(c.value(), planner->getRho() * planner->getTau());
    // progress properties
    const auto &props = planner->getPlannerProgressProperties();
    EXPECT_EQ(props.at("expansions INTEGER")(), std::to_string(planner->expansions()));
    EXPECT_EQ(props.at("search exhausted BOOLEAN")(), "0");
}

INSTANTIATE_TEST_SUITE_P(DimsAndOrders, LatticePlannerGeometric,
                         ::testing::Combine(::testing::Values(2u, 3u), ::testing::Values(1u, 2u, 3u, 4u)));

TEST(LatticePlanner, ControlSetupReturnsACheckedPathControl)
{
    for (unsigned int dim = 2; dim <= 3; ++dim)
    {
        auto space = makeSpace(dim, 2);
        auto csi = flatlattice::makeFlatControlSpaceInformation(space, 2.0, 2.0, 0.25);
        oc::SimpleSetup ss(csi);
        ss.setStateValidityChecker([&](const ob::State *s) { return kPillar.free(space->getPosition(s)); });
        auto planner = std::make_shared<LatticePlanner>(ss.getSpaceInformation());
        planner->setTau(0.5);
        ss.setPlanner(planner);
        setStartGoal(ss.getSpaceInformation(), ss.getProblemDefinition(), Vec3(0, 0, 1), Vec3(6, 0, 1), 0.5);
        ss.setup();
        ASSERT_EQ(ss.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
        const auto &path = ss.getSolutionPath();
        EXPECT_TRUE(path.check());
        ASSERT_EQ(path.getControlCount(), planner->getTrajectory()->size());
        for (std::size_t i = 0; i < path.getControlCount(); ++i)
            EXPECT_DOUBLE_EQ(path.getControlDuration(i), 0.5);
        ss.clear();
        EXPECT_EQ(ss.solve(ob::plannerAlwaysTerminatingCondition()), ob::PlannerStatus::TIMEOUT);
        // tau must be a multiple of the propagation step
        planner->setTau(0.3);
        EXPECT_THROW(planner->setup(), ompl::Exception);
    }
}

// The anytime search adds each improvement to the problem definition; OMPL ranks exact solutions
// without an objective by length, so the planner replaces its earlier, dearer ones: the problem
// definition's solution is the planner's last, and another planner's solution stays.
TEST(LatticePlanner, TheProblemDefinitionHoldsTheLatestSolutionOnly)
{
    for (const bool control : {false, true})
    {
        auto space = makeSpace(2, 2);
        ob::SpaceInformationPtr si;
        if (control)
            si = flatlattice::makeFlatControlSpaceInformation(space, 2.0, 2.0, 0.25);
        else
            si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([&](const ob::State *s) { return kPillar.free(space->getPosition(s)); });
        si->setup();
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        setStartGoal(si, pdef, Vec3::Zero(), Vec3(6, 0, 0), 0.5);
        // another planner's solution, shorter than any of ours
        auto foreign = std::make_shared<og::PathGeometric>(si, pdef->getStartState(0));
        pdef->addSolutionPath(foreign, false, 0.0, "Other");
        LatticePlanner planner(si);
        planner.setTau(0.5);
        planner.setEpsilon(5.0);
        planner.setAnytime(true);
        planner.setAnalyticExpansion(false);  // (a shot finds the best plan at once here)
        std::vector<double> costs;
        pdef->setIntermediateSolutionCallback([&](const ob::Planner *, const std::vector<const ob::State *> &,
                                                  const ob::Cost &c) { costs.push_back(c.value()); });
        planner.setProblemDefinition(pdef);
        planner.setup();
        ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION) << "control " << control;
        ASSERT_GE(costs.size(), 2u) << "the anytime search improved on its first solution";
        EXPECT_LT(costs.back(), costs.front());
        const double last = planner.getTrajectory()->cost(planner.getRho());
        EXPECT_DOUBLE_EQ(costs.back(), last);
        const std::vector<ob::PlannerSolution> solutions = pdef->getSolutions();
        ASSERT_EQ(solutions.size(), 2u) << "control " << control;
        const auto ours = std::find_if(solutions.begin(), solutions.end(),
                                       [](const ob::PlannerSolution &s) { return s.plannerName_ == "LatticePlanner"; });
        ASSERT_NE(ours, solutions.end());
        EXPECT_TRUE(std::any_of(solutions.begin(), solutions.end(),
                                [&](const ob::PlannerSolution &s) { return s.path_ == foreign; }));
        if (control)
        {
            const auto *path = dynamic_cast<const oc::PathControl *>(ours->path_.get());
            ASSERT_NE(path, nullptr);
            EXPECT_NEAR(flatlattice::trajectoryOfControlPath(*path).cost(planner.getRho()), last, 1e-9 * last);
        }
        else
        {
            // the dense path starts and ends where the trajectory does
            const auto *path = dynamic_cast<const og::PathGeometric *>(ours->path_.get());
            ASSERT_NE(path, nullptr);
            EXPECT_TRUE(flatlattice::readFlatState(space.get(), path->getState(0))
                            .equalTo(planner.getTrajectory()->start(), 2));
            EXPECT_TRUE(flatlattice::readFlatState(space.get(), path->getState(path->getStateCount() - 1))
                            .equalTo(planner.getTrajectory()->end(), 2));
        }
        // solving again without clear() adds the same solution again, in place of itself
        ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
        EXPECT_EQ(pdef->getSolutionCount(), 2u);
    }
}

// Resolution optimality: A* with epsilon = 1 finds Dijkstra's cost on the same lattice, and
// epsilon = 2 stays within twice that cost, with analytic expansion too (its shots end off the
// lattice, and may cost less than the lattice optimum). Goals are lattice states with a tiny
// tolerance, where the heuristic (LQMT to the nearest point of the goal ball) is admissible.
TEST(LatticePlanner, EpsilonOneMatchesDijkstra)
{
    flatlattice::test::Random rng;
    int compared = 0;
    for (int trial = 0; trial < 12; ++trial)
    {
        const unsigned int order = 1 + trial % 3;
        auto space = discSpace(order);
        const Obstacles obstacles = randomDiscs(rng);
        // the goal: the end of a random lattice walk from the start
        const double tau = 0.5, uMax = 1.0;
        flatlattice::Trajectory walk(2, order, FlatState{});
        for (int i = 0; i < 6; ++i)
            walk.append(Vec3(uMax * rng.integer(-1, 1), uMax * rng.integer(-1, 1), 0.0), tau);
        const Vec3 goal = walk.end().p();
        if (!obstacles.free(goal) || goal.cwiseAbs().maxCoeff() > 3.5)
            continue;
        double costs[4];
        const double eps[4] = {0.0, 1.0, 2.0, 2.0};
        bool ok = true;
        for (int e = 0; e < 4; ++e)
        {
            const auto [si, pdef] = discProblem(space, obstacles, goal, 1e-6);
            LatticePlanner planner(si);
            planner.setTau(tau);
            planner.setUMax(uMax);
            planner.setEpsilon(eps[e]);
            planner.setAnalyticExpansion(e == 3);
            planner.setMaxExpansions(300000);
            planner.setProblemDefinition(pdef);
            planner.setup();
            const auto status = planner.solve(neverTerminate());
            if (status != ob::PlannerStatus::EXACT_SOLUTION)
            {
                ok = false;
                break;
            }
            costs[e] = planner.getTrajectory()->cost(planner.getRho());
        }
        if (!ok)
            continue;
        ++compared;
        EXPECT_NEAR(costs[1], costs[0], 1e-9 * costs[0]) << "order " << order << " trial " << trial;
        EXPECT_GE(costs[2], costs[0] * (1 - 1e-12));
        EXPECT_LE(costs[2], 2.0 * costs[0] * (1 + 1e-12));
        EXPECT_LE(costs[3], 2.0 * costs[0] * (1 + 1e-12)) << "order " << order << " trial " << trial;
    }
    EXPECT_GE(compared, 6);
}

// The same with real goal regions: balls and per-axis boxes of radius 0.3-0.8 around points off
// the lattice, with velocity and acceleration tolerances, where the heuristic is Lqmt::costToBall
// or Lqmt::costToBox (each order meets both goal tests, with and without a velocity tolerance).
// These bounds are admissible but not always consistent: seed 590 holds a ball goal (order 3, trial
// 6) where A* without re-opening expanded states returns a dearer plan than Dijkstra (and a clang
// build found a per-axis one at seed 515).
TEST(LatticePlanner, PlanningYawIsRefusedWhereItCannotBe)
{
    auto setupMessage = [](const std::function<void(LatticePlanner &)> &configure,
                           const ob::SpaceInformationPtr &si) -> std::string
    {
        LatticePlanner planner(si);
        configure(planner);
        try
        {
            planner.setup();
        }
        catch (const ompl::Exception &e)
        {
            return e.what();
        }
        return "";
    };
    auto yawSpace = std::make_shared<FlatStateSpace>(3, 3, FlatLimits{2.0, 4.0, 20.0}, true);
    yawSpace->setPositionBounds(Vec3::Zero(), Vec3::Constant(4.0));
    auto yawSi = std::make_shared<ob::SpaceInformation>(yawSpace);
    yawSi->setStateValidityChecker([](const ob::State *) { return true; });
    yawSi->setup();
    // a yaw to plan needs the bound of its inputs, and less than half a turn per primitive
    EXPECT_NE(setupMessage([](LatticePlanner &) {}, yawSi).find("set yaw_rate_max"), std::string::npos);
    EXPECT_EQ(setupMessage([](LatticePlanner &p) { p.setYawRateMax(1.0); }, yawSi), "");
    EXPECT_NE(setupMessage([](LatticePlanner &p) { p.setYawRateMax(16.0); }, yawSi).find("yaw_rate_max * tau"),
              std::string::npos);
    // a goal yaw needs a space that holds one
    auto plainSpace = std::make_shared<FlatStateSpace>(3, 3, FlatLimits{2.0, 4.0, 20.0});
    plainSpace->setPositionBounds(Vec3::Zero(), Vec3::Constant(4.0));
    auto plainSi = std::make_shared<ob::SpaceInformation>(plainSpace);
    plainSi->setStateValidityChecker([](const ob::State *) { return true; });
    plainSi->setup();
    EXPECT_NE(setupMessage([](LatticePlanner &p) { p.setGoalYawTolerance(0.1); }, plainSi)
                  .find("goal_yaw_tolerance = 0.1 needs a FlatStateSpace with yaw"),
              std::string::npos);
    EXPECT_EQ(setupMessage([](LatticePlanner &p) { p.setYawRateMax(1.0); }, plainSi), "");  // a held yaw meets it
    // controls of the position's input only: no yaw there; with the yaw rate among them, bounds
    // that hold the lattice's yaw rates
    auto controlYaw =
        std::make_shared<oc::SpaceInformation>(yawSpace, std::make_shared<oc::RealVectorControlSpace>(yawSpace, 3));
    controlYaw->setStateValidityChecker([](const ob::State *) { return true; });
    controlYaw->setStatePropagator([](const ob::State *, const oc::Control *, double, ob::State *) {});
    const std::string onControls = setupMessage([](LatticePlanner &p) { p.setYawRateMax(1.0); }, controlYaw);
    EXPECT_NE(onControls.find("planning yaw on a control::SpaceInformation needs the yaw rate among its controls"),
              std::string::npos)
        << onControls;
    auto slowYaw = flatlattice::makeFlatControlSpaceInformation(yawSpace, 10.0, 10.0, 0.1, 1, 10, 0.5);
    slowYaw->setStateValidityChecker([](const ob::State *) { return true; });
    const std::string slow = setupMessage([](LatticePlanner &p) { p.setYawRateMax(1.0); }, slowYaw);
    EXPECT_NE(slow.find("yaw-rate bounds [-0.5, 0.5] do not hold the lattice's yaw rates +-1"), std::string::npos)
        << slow;
}

namespace
{
    /// A 2-D velocity-control problem with yaw: the checker's verdict from the flat state.
    ob::SpaceInformationPtr yawSi(std::function<bool(const FlatState &)> valid)
    {
        auto space = std::make_shared<FlatStateSpace>(2, 1, FlatLimits{1.5, 1.5, 3.0}, true);
        space->setPositionBounds(Vec3(-2, -2, 0), Vec3(2, 2, 1));
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([space, valid](const ob::State *st) { return valid(space->getFlatState(st)); });
        si->setup();
        return si;
    }

    /// LatticePlanner at tau 0.5, u_max 1, yaw rates within 1 rad/s (13 yaws a turn), a goal yaw.
    std::unique_ptr<LatticePlanner> yawPlanner(const ob::SpaceInformationPtr &si, const FlatState &start,
                                               const FlatState &goal, double yawTolerance)
    {
        auto planner = std::make_unique<LatticePlanner>(si);
        planner->setTau(0.5);
        planner->setUMax(1.0);
        planner->setYawRateMax(1.0);
        planner->setGoalYawTolerance(yawTolerance);
        planner->setProblemDefinition(flatlattice::makeProblemDefinition(si, start, goal, 0.3));
        planner->setup();
        return planner;
    }
}  // namespace

// With yaw-rate controls and a plain state checker, the primitives are checked by the control
// SpaceInformation's own propagation, the yaw rate in the control: every state PathControl::check()
// asks about was validated while planning, bit for bit (sampled lattice states would leave some
// unasked), and the plan turns to the goal's yaw.
TEST(LatticePlanner, YawRateControlsAreCheckedByTheirOwnPropagation)
{
    // the states check() asks about that planning did not, with the planner's collision_samples
    auto missedByCheck = [](const std::string &samples)
    {
        auto space = std::make_shared<FlatStateSpace>(2, 1, FlatLimits{1.5, 1.5, 3.0}, true);
        space->setPositionBounds(Vec3(-2, -2, 0), Vec3(2, 2, 1));
        auto csi = flatlattice::makeFlatControlSpaceInformation(space, 1.0, 1.0, 0.1, 1, 10, 1.0);
        EXPECT_EQ(csi->getControlSpace()->getDimension(), 3u);  // x, y and the yaw rate
        auto seen = std::make_shared<std::set<std::array<double, 3>>>();
        // a wall at x in [0.45, 0.55] with an opening at y in [0.25, 0.75], passable at any yaw
        csi->setStateValidityChecker(
            [space, seen](const ob::State *st)
            {
                const FlatState s = space->getFlatState(st);
                seen->insert({s.p().x(), s.p().y(), s.yaw});
                return !(s.p().x() >= 0.45 && s.p().x() <= 0.55 && (s.p().y() < 0.25 || s.p().y() > 0.75));
            });
        csi->setup();
        FlatState start, goal;
        goal.p() = Vec3(1, 0, 0);
        goal.yaw = 1.0;
        LatticePlanner planner(csi);
        planner.setTau(0.5);
        planner.setUMax(1.0);
        planner.setYawRateMax(1.0);
        planner.setGoalYawTolerance(0.3);
        if (!samples.empty())
            planner.params().setParam("collision_samples", samples);
        planner.setProblemDefinition(flatlattice::makeProblemDefinition(csi, start, goal, 0.3));
        planner.setup();
        EXPECT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
        const auto *path = planner.getProblemDefinition()->getSolutionPath()->as<oc::PathControl>();
        if (path == nullptr || csi->getControlSpace()->getDimension() != 3u)
        {
            ADD_FAILURE() << "no control path with yaw-rate controls";
            return std::size_t{0};
        }
        EXPECT_LE(std::abs(flatlattice::wrapAngle(planner.getTrajectory()->end().yaw - goal.yaw)), 0.3 + 1e-12);
        double turned = 0.0;
        for (std::size_t i = 0; i < path->getControlCount(); ++i)
            turned += std::abs(path->getControl(i)->as<oc::RealVectorControlSpace::ControlType>()->values[2]);
        EXPECT_GT(turned, 0.0);
        const auto planned = *seen;
        seen->clear();
        EXPECT_TRUE(path->check());
        EXPECT_GT(seen->size(), 10u);
        std::size_t missed = 0;
        for (const auto &s : *seen)
            missed += planned.count(s) == 0 ? 1 : 0;
        return missed;
    };
    EXPECT_EQ(missedByCheck(""), 0u);
    EXPECT_GT(missedByCheck("5"), 0u);  // sampled lattice states: some that check() sees were never asked about
}

TEST(LatticePlanner, AYawPathThroughAHalfTurnIsAShortMotion)
{
    // Valid only near yaw +-pi: from 2.9 to -2.9 the plan turns through pi, and its dense OMPL
    // path must be a chain of short motions that PathGeometric::check() accepts (a yaw compared
    // as a number would make the step from 3.1 to -3.1 a motion through yaw 0).
    const auto si = yawSi([](const FlatState &s) { return std::abs(flatlattice::wrapAngle(s.yaw)) > 2.4; });
    FlatState start, goal;
    start.yaw = 2.9;
    goal.p() = Vec3(1, 0, 0);
    goal.yaw = -2.9;
    const auto planner = yawPlanner(si, start, goal, 0.1);
    ASSERT_EQ(planner->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    const auto *path = planner->getProblemDefinition()->getSolutionPath()->as<ompl::geometric::PathGeometric>();
    double longest = 0.0;
    for (std::size_t i = 1; i < path->getStateCount(); ++i)
        longest = std::max(longest, si->distance(path->getState(i - 1), path->getState(i)));
    EXPECT_LT(longest, 0.3);
    EXPECT_TRUE(path->check());
    EXPECT_LE(std::abs(flatlattice::wrapAngle(planner->getTrajectory()->end().yaw - goal.yaw)), 0.1 + 1e-12);
}

TEST(LatticePlanner, AReusedSolutionKeepsItsYaw)
{
    // reuse_solution answers a start on the last plan with the rest of it: turning as it did, so
    // it ends at the goal's yaw, and only while it does
    const auto si = yawSi([](const FlatState &) { return true; });
    FlatState start, goal;
    goal.p() = Vec3(1.5, 0, 0);
    goal.yaw = 2.0;
    const auto planner = yawPlanner(si, start, goal, 0.3);
    planner->setReuseSolution(true);
    ASSERT_EQ(planner->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    const flatlattice::Trajectory first = *planner->getTrajectory();
    ASSERT_GE(first.size(), 2u);
    ASSERT_GT(first.maxYawRate(), 0.0);
    const auto pdef = planner->getProblemDefinition();
    ob::ScopedState<> s(si);
    flatlattice::writeFlatState(si->getStateSpace().get(), first.primitives()[1].start(), s.get());
    pdef->clearStartStates();
    pdef->addStartState(s);
    ASSERT_EQ(planner->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_TRUE(planner->lastSolutionReused());
    EXPECT_EQ(planner->expansions(), 0u);
    const flatlattice::Trajectory &rest = *planner->getTrajectory();
    EXPECT_EQ(rest.size(), first.size() - 1);
    EXPECT_NEAR(flatlattice::wrapAngle(rest.end().yaw - first.end().yaw), 0.0, 1e-12);
    EXPECT_LE(std::abs(flatlattice::wrapAngle(rest.end().yaw - goal.yaw)), 0.3 + 1e-12);
}

TEST(LatticePlanner, AGoalYawNoLatticeYawReachesIsRefused)
{
    // the yaws the lattice reaches are the start's plus multiples of 2 pi / 13 (0.483 rad): a goal
    // at pi/2 within 0.05 of none of them is an invalid goal at once (it used to exhaust the
    // lattice), within 0.3 it is planned
    const auto si = yawSi([](const FlatState &) { return true; });
    FlatState start, goal;
    goal.p() = Vec3(1, 0, 0);
    goal.yaw = 0.5 * 3.14159265358979323846;
    EXPECT_EQ(yawPlanner(si, start, goal, 0.05)->solve(neverTerminate()), ob::PlannerStatus::INVALID_GOAL);
    EXPECT_EQ(yawPlanner(si, start, goal, 0.3)->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    // two steps of the lattice's yaw from the start, to 1e-9 (rounding); and a start yaw that is not a
    // number is an invalid start
    goal.yaw = 2.0 * 2.0 * 3.14159265358979323846 / 13.0;
    EXPECT_EQ(yawPlanner(si, start, goal, 1e-9)->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    start.yaw = std::nan("");
    EXPECT_EQ(yawPlanner(si, start, goal, 0.3)->solve(neverTerminate()), ob::PlannerStatus::INVALID_START);
}

TEST(LatticePlanner, EpsilonOneMatchesDijkstraWithAYawGoal)
{
    // Yaw planned beside the position, the goal asking for a yaw: the heuristic (the LQMT bound
    // over the durations the yaw's turn needs, and the yaw's own bound) stays admissible, so
    // epsilon 1 returns Dijkstra's cost, and the plan keeps the yaw rate and ends at the goal's yaw;
    // at epsilon 2 too, where shots turn the yaw to the goal's, within twice that cost.
    constexpr double kPi = 3.14159265358979323846;
    int compared = 0, turnedShots = 0;
    flatlattice::test::Random rng(733);
    for (int trial = 0; trial < 24; ++trial)
    {
        const unsigned int order = 1 + trial % 3;
        auto space = discSpace(order, true);
        const Obstacles obstacles = randomDiscs(rng);
        FlatState start, goal;
        goal.p() = rng.vector(2.5, 2);
        start.yaw = rng.uniform(-kPi, kPi);
        goal.yaw = rng.uniform(-kPi, kPi);
        const double radius = rng.uniform(0.3, 0.8), yawTolerance = rng.uniform(0.05, 0.4);
        if (!obstacles.free(goal.p()))
            continue;
        double costs[3];
        bool ok = true;
        for (int e = 0; e < 3; ++e)
        {
            auto si = std::make_shared<ob::SpaceInformation>(space);
            si->setStateValidityChecker([space, obstacles](const ob::State *st)
                                        { return obstacles.free(space->getPosition(st)); });
            si->setup();
            LatticePlanner planner(si);
            planner.setTau(0.5);
            planner.setUMax(1.0);
            planner.setYawRateMax(1.0);
            planner.setGoalYawTolerance(yawTolerance);
            planner.setEpsilon(e == 0 ? 0.0 : static_cast<double>(e));  // (2: shots, which turn the yaw too)
            planner.setMaxExpansions(200000);
            planner.setProblemDefinition(flatlattice::makeProblemDefinition(si, start, goal, radius));
            const flatlattice::Trajectory *plan = exactPlan(planner);
            if (plan != nullptr && planner.analyticPieces() > 0 && plan->primitives().back().yawRate() != 0.0)
                ++turnedShots;
            if (plan == nullptr)
            {
                ok = false;
                break;
            }
            const auto &traj = *plan;
            costs[e] = traj.cost(planner.getRho());
            EXPECT_LE((traj.end().p() - goal.p()).norm(), radius * (1 + 1e-12));
            EXPECT_LE(std::abs(flatlattice::wrapAngle(traj.end().yaw - goal.yaw)), yawTolerance + 1e-12);
            EXPECT_LE(traj.maxYawRate(), 1.0);
            if (std::abs(flatlattice::wrapAngle(start.yaw - goal.yaw)) > yawTolerance)
            {
                EXPECT_GT(traj.yawEffort(), 0.0);  // it turned
            }
        }
        if (!ok)
            continue;
        ++compared;
        EXPECT_NEAR(costs[1], costs[0], 1e-9 * costs[0]) << "order " << order << " trial " << trial;
        EXPECT_LE(costs[2], 2.0 * costs[0] * (1 + 1e-12)) << "order " << order << " trial " << trial;
    }
    std::printf("%d problems compared, %d plans at epsilon 2 end with a shot that turns\n", compared, turnedShots);
    EXPECT_GE(compared, 14);
    EXPECT_GE(turnedShots, 5);
}

TEST(LatticePlanner, EpsilonOneMatchesDijkstraWithGoalRegions)
{
    int compared = 0;
    for (const unsigned int seed : {515u, 590u})
    {
        flatlattice::test::Random rng(seed);
        for (int trial = 0; trial < 32; ++trial)
        {
            const unsigned int order = 1 + trial % 4;
            const double jMax = 3.0;
            auto space = std::make_shared<FlatStateSpace>(2, order, FlatLimits{1.5, 1.5, jMax});
            space->setPositionBounds(Vec3(-4, -4, 0), Vec3(4, 4, 1));
            const Obstacles obstacles = randomDiscs(rng);
            const Vec3 goal = rng.vector(2.5, 2);
            const double radius = rng.uniform(0.3, 0.8);
            if (!obstacles.free(goal))
                continue;
            const int norm = (trial / 4) % 2 == 0 ? 0 : 2;
            const double vTol = (trial / 8) % 2 == 0 ? 0.6 : std::numeric_limits<double>::infinity();
            const double aTol = order >= 3 && trial % 4 == 2 ? 1.0 : std::numeric_limits<double>::infinity();
            double costs[2];
            bool ok = true;
            for (int e = 0; e < 2; ++e)
            {
                const auto [si, pdef] = discProblem(space, obstacles, goal, radius);
                LatticePlanner planner(si);
                planner.setTau(0.5);
                planner.setUMax(order == 4 ? 6.0 : 1.0);
                planner.setEpsilon(e == 0 ? 0.0 : 1.0);
                planner.setGoalPositionNorm(norm);
                planner.setGoalVelocityTolerance(vTol);
                planner.setGoalAccelerationTolerance(aTol);
                planner.setMaxExpansions(order == 4 ? 60000 : 300000);
                planner.setProblemDefinition(pdef);
                const flatlattice::Trajectory *plan = exactPlan(planner);
                if (plan == nullptr)
                {
                    ok = false;
                    break;
                }
                const auto &traj = *plan;
                costs[e] = traj.cost(planner.getRho());
                const Vec3 d = traj.end().p() - goal;
                EXPECT_LE(norm == 0 ? d.cwiseAbs().maxCoeff() : d.norm(), radius * (1 + 1e-12));
                if (order >= 2)
                {
                    EXPECT_LE(traj.end().v().norm(), vTol);
                }
                if (order >= 3)
                {
                    EXPECT_LE(traj.end().a().norm(), aTol);
                }
            }
            if (!ok)
                continue;
            ++compared;
            EXPECT_NEAR(costs[1], costs[0], 1e-9 * costs[0]) << "seed " << seed << " order " << order << " trial "
                                                             << trial << " norm " << norm << " radius " << radius;
        }
    }
    EXPECT_GE(compared, 32);
}

TEST(LatticePlanner, PerAxisGoalNormIsTheAuthorsTest)
{
    // the box |p_i - g_i| <= r holds the ball |p - g| <= r: never a dearer plan
    auto space = makeSpace(2, 2);
    double costs[2];
    for (int norm : {2, 0})
    {
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([&](const ob::State *s) { return kPillar.free(space->getPosition(s)); });
        si->setup();
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        setStartGoal(si, pdef, Vec3::Zero(), Vec3(6, 0.3, 0), 0.5);
        LatticePlanner planner(si);
        planner.setTau(0.5);
        planner.params().setParam("goal_position_norm", std::to_string(norm));
        planner.setProblemDefinition(pdef);
        planner.setup();
        ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
        costs[norm == 0] = planner.getTrajectory()->cost(planner.getRho());
        const Vec3 d = planner.getTrajectory()->end().p() - Vec3(6, 0.3, 0);
        EXPECT_LE(norm == 0 ? d.cwiseAbs().maxCoeff() : d.norm(), 0.5);
    }
    EXPECT_LE(costs[1], costs[0]);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    LatticePlanner planner(si);
    EXPECT_THROW(planner.setGoalPositionNorm(1), ompl::Exception);
    EXPECT_THROW(planner.setGoalAccelerationTolerance(-1.0), ompl::Exception);
    EXPECT_THROW(planner.setGoalAccelerationTolerance(std::nan("")), ompl::Exception);
}

// Hierarchical planning (RA-L 2018, section V): the order-2 plan guides the order-3 search.
TEST(LatticePlanner, HierarchicalFollowsAPriorAndStaysSound)
{
    unsigned long long expansions[2] = {0, 0};
    double costs[2] = {0, 0};
    for (int h = 0; h < 2; ++h)
    {
        const auto plannerPtr = jerkPillarPlanner();
        LatticePlanner &planner = *plannerPtr;
        ASSERT_TRUE(planner.params().setParam("hierarchical", h == 1 ? "1" : "0"));
        EXPECT_EQ(planner.isHierarchical(), h == 1);
        planner.setup();
        ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
        expectSound(*planner.getTrajectory(), kPillar, planner, Vec3(6, 0, 0), 0.5);
        expansions[h] = planner.expansions();
        costs[h] = planner.getTrajectory()->cost(planner.getRho());
        if (h == 1)
        {
            EXPECT_GT(planner.priorExpansions(), 0u);
            EXPECT_EQ(planner.getPlannerProgressProperties().at("prior expansions INTEGER")(),
                      std::to_string(planner.priorExpansions()));
        }
    }
    std::printf("plain: %llu expansions, cost %.2f; hierarchical: %llu expansions, cost %.2f\n", expansions[0],
                costs[0], expansions[1], costs[1]);
    EXPECT_LT(expansions[1], expansions[0]);      // the point of the prior, on this problem
    EXPECT_GE(costs[1], costs[0] * (1 - 1e-12));  // the plain search is resolution-optimal
}

TEST(LatticePlanner, HierarchicalSolvesWithinABudgetThePlainSearchExceeds)
{
    // the problem above: the plain search needs 1,763 expansions; a budget of 1,000 stops it
    for (int h = 0; h < 2; ++h)
    {
        const auto plannerPtr = jerkPillarPlanner();
        LatticePlanner &planner = *plannerPtr;
        planner.setMaxExpansions(1000);
        planner.setHierarchical(h == 1);
        planner.setHierarchicalShare(1.0);  // the prior may use the whole budget too
        planner.setup();
        const auto status = planner.solve(neverTerminate());
        if (h == 0)
        {
            EXPECT_EQ(status, ob::PlannerStatus::APPROXIMATE_SOLUTION);
        }
        else
        {
            ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION);
            // the real goal region, whatever the prior's end
            EXPECT_LE((planner.getTrajectory()->end().p() - Vec3(6, 0, 0)).norm(), 0.5);
        }
    }
}

TEST(LatticePlanner, HierarchicalFallsBackWhenThePriorFails)
{
    // velocity control reaches positions on a 1 m grid only (tau 0.5, inputs -2, 0, 2): the goal
    // ball at (0.5, 0) of radius 0.1 is out of its reach, so the order-1 prior exhausts its
    // lattice; acceleration control reaches it, with the plain heuristic
    auto space = std::make_shared<FlatStateSpace>(2, 2, FlatLimits{2.0, 2.0, 4.0});
    space->setPositionBounds(Vec3(-1, -1, 0), Vec3(2, 1, 0));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State *) { return true; });
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    setStartGoal(si, pdef, Vec3::Zero(), Vec3(0.5, 0, 0), 0.1);
    LatticePlanner planner(si);
    planner.setTau(0.5);
    planner.setUMax(2.0);
    planner.setHierarchical(true);
    planner.setProblemDefinition(pdef);
    planner.setup();
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_GT(planner.priorExpansions(), 0u);  // the prior ran and failed
    EXPECT_LE((planner.getTrajectory()->end().p() - Vec3(0.5, 0, 0)).norm(), 0.1);
}

TEST(LatticePlanner, HierarchicalTakesAGivenPriorAndFallsBack)
{
    auto space = makeSpace(2, 2);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([&](const ob::State *st) { return kPillar.free(space->getPosition(st)); });
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    setStartGoal(si, pdef, Vec3::Zero(), Vec3(6, 0, 0), 0.5);
    // a prior of our own: velocity control around the pillar
    flatlattice::Trajectory prior(2, 1, FlatState{});
    prior.append(Vec3(1.5, 1.5, 0), 1.5);
    prior.append(Vec3(1.5, -1.5, 0), 1.5);
    prior.append(Vec3(1.0, 0.0, 0), 1.5);
    LatticePlanner planner(si);
    planner.setTau(0.5);
    planner.setHierarchical(true);
    planner.setPriorTrajectory(prior);
    planner.setProblemDefinition(pdef);
    planner.setup();
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner.priorExpansions(), 0u);  // given, not planned
    expectSound(*planner.getTrajectory(), kPillar, planner, Vec3(6, 0, 0), 0.5);

    // a prior of another dimension is misuse
    planner.setPriorTrajectory(flatlattice::Trajectory(3, 1, FlatState{}));
    planner.setup();
    EXPECT_THROW(planner.solve(neverTerminate()), ompl::Exception);

    // velocity control has no lower order: a warning, and the plain heuristic
    auto plain = std::make_shared<ob::SpaceInformation>(std::make_shared<ob::RealVectorStateSpace>(2));
    plain->getStateSpace()->as<ob::RealVectorStateSpace>()->setBounds(-1, 7);
    plain->setStateValidityChecker(
        [&](const ob::State *st)
        {
            const auto *v = st->as<ob::RealVectorStateSpace::StateType>()->values;
            return kPillar.free(Vec3(v[0], v[1], 0));
        });
    plain->setup();
    auto pdef2 = std::make_shared<ob::ProblemDefinition>(plain);
    setStartGoal(plain, pdef2, Vec3::Zero(), Vec3(6, 0, 0), 0.5);
    LatticePlanner velocity(plain);
    velocity.setHierarchical(true);
    velocity.setPriorTrajectory(prior);  // ignored below order 2, like the planned prior
    velocity.setProblemDefinition(pdef2);
    velocity.setup();
    EXPECT_EQ(velocity.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(velocity.priorExpansions(), 0u);
}

// A prior that leads away (hover at the start for 30 s): the guided search follows it and exceeds a
// budget the plain search meets; with patience it drops the prior once it has come no closer to the
// goal for 1,000 expansions, keeps its graph and solves within the budget.
TEST(LatticePlanner, HierarchicalPatienceDropsAMisleadingPrior)
{
    flatlattice::Trajectory misleading(2, 1, FlatState{});
    misleading.append(Vec3::Zero(), 30.0);
    unsigned long long expansions[3] = {};
    ob::PlannerStatus status[3];
    const double patience[3] = {0.0, 20.0, -1.0};  // -1: the plain search
    for (int i = 0; i < 3; ++i)
    {
        auto planner = jerkPillarPlanner();
        planner->setMaxExpansions(6000);
        if (patience[i] >= 0.0)
        {
            planner->setHierarchical(true);
            planner->setPriorTrajectory(misleading);
            planner->setHierarchicalPatience(patience[i]);
        }
        planner->setup();
        status[i] = planner->solve(neverTerminate());
        expansions[i] = planner->expansions();
        if (status[i] == ob::PlannerStatus::EXACT_SOLUTION)
            expectSound(*planner->getTrajectory(), kPillar, *planner, Vec3(6, 0, 0), 0.5);
    }
    ASSERT_EQ(status[2], ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_NE(status[0], ob::PlannerStatus::EXACT_SOLUTION) << "patience 0 follows the prior to the budget";
    EXPECT_EQ(expansions[0], 6000u);
    ASSERT_EQ(status[1], ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_GT(expansions[1], 1000u);  // it followed the prior first
    std::printf("expansions: plain %llu, patience 20 %llu, patience 0 %llu (budget)\n", expansions[2], expansions[1],
                expansions[0]);

    auto planner = jerkPillarPlanner();
    EXPECT_THROW(planner->setHierarchicalPatience(-1.0), ompl::Exception);
    EXPECT_EQ(planner->getHierarchicalPatience(), 0.0);  // off by default
    planner->params().setParam("hierarchical_patience", "5");
    EXPECT_EQ(planner->getHierarchicalPatience(), 5.0);
}

TEST(LatticePlanner, PlansOnAPlainRealVectorStateSpace)
{
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds b(3);
    b.setLow(-1);
    b.setHigh(7);
    space->setBounds(b);
    og::SimpleSetup ss(space);
    ss.setStateValidityChecker(
        [&](const ob::State *s)
        {
            const double *x = s->as<ob::RealVectorStateSpace::StateType>()->values;
            return kPillar.free(Vec3(x[0], x[1], x[2]));
        });
    ss.setPlanner(flatlattice::allocLatticePlanner(ss.getSpaceInformation()));
    setStartGoal(ss.getSpaceInformation(), ss.getProblemDefinition(), Vec3(0, 0, 1), Vec3(6, 0, 1), 0.5);
    ASSERT_EQ(ss.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_TRUE(ss.getSolutionPath().check());
    EXPECT_EQ(ss.getPlanner()->as<LatticePlanner>()->getOrder(), 1u);
}

TEST(LatticePlanner, RunsInsideOmplBenchmarkNextToRRTConnect)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    auto space = makeSpace(3, 2);
    og::SimpleSetup ss(space);
    ss.setStateValidityChecker([&](const ob::State *s) { return kPillar.free(space->getPosition(s)); });
    setStartGoal(ss.getSpaceInformation(), ss.getProblemDefinition(), Vec3(0, 0, 1), Vec3(6, 0, 1), 0.5);
    ompl::tools::Benchmark bench(ss, "flatlattice_test");
    auto lattice = std::make_shared<LatticePlanner>(ss.getSpaceInformation());
    lattice->setTau(0.5);
    bench.addPlanner(lattice);
    bench.addPlanner(std::make_shared<og::RRTConnect>(ss.getSpaceInformation()));
    ompl::tools::Benchmark::Request request(5.0, 1000.0, 2, 0.05, false, false, false);
    bench.benchmark(request);
    const std::string log = flatlattice::test::tempDir() + "lattice_benchmark_test.log";
    ASSERT_TRUE(bench.saveResultsToFile(log.c_str()));
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find("geometric_LatticePlanner"), std::string::npos);
    EXPECT_NE(text.str().find("geometric_RRTConnect"), std::string::npos);
    EXPECT_NE(text.str().find("tau = 0.5"), std::string::npos);  // declared parameters are logged
    const auto &exp = bench.getRecordedExperimentData();
    ASSERT_EQ(exp.planners.size(), 2u);
    ASSERT_EQ(exp.planners[0].runs.size(), 2u);
    EXPECT_EQ(exp.planners[0].runs[0].at("solved BOOLEAN"), "1");
    std::remove(log.c_str());
}

namespace
{
    /// A checker that validates whole primitives (by dense sampling) and counts how it is called.
    class WholePrimitiveChecker : public ob::StateValidityChecker, public flatlattice::PrimitiveValidityChecker
    {
    public:
        WholePrimitiveChecker(const ob::SpaceInformationPtr &si, const FlatStateSpace *space)
          : ob::StateValidityChecker(si), space_(space)
        {
        }
        bool isValid(const ob::State *s) const override
        {
            ++stateCalls;
            return kPillar.free(space_->getPosition(s));
        }
        bool isPrimitiveValid(const flatlattice::Primitive &p) const override
        {
            ++primitiveCalls;
            for (int i = 0; i <= 100; ++i)
                if (!kPillar.free(p.derivative(0, p.duration() * i / 100.0)))
                    return false;
            return true;
        }
        mutable int stateCalls = 0;
        mutable int primitiveCalls = 0;

    private:
        const FlatStateSpace *space_;
    };
}  // namespace

TEST(LatticePlanner, UsesAWholePrimitiveCheckerWhenOffered)
{
    auto space = makeSpace(3, 2);
    og::SimpleSetup ss(space);
    auto checker = std::make_shared<WholePrimitiveChecker>(ss.getSpaceInformation(), space.get());
    ss.setStateValidityChecker(checker);
    auto planner = std::make_shared<LatticePlanner>(ss.getSpaceInformation());
    planner->setTau(0.5);
    ss.setPlanner(planner);
    setStartGoal(ss.getSpaceInformation(), ss.getProblemDefinition(), Vec3(0, 0, 1), Vec3(6, 0, 1), 0.5);
    ss.setup();
    ASSERT_EQ(ss.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    expectSound(*planner->getTrajectory(), kPillar, *planner, Vec3(6, 0, 1), 0.5);
    EXPECT_GT(checker->primitiveCalls, 0);
    // states are checked by isValid() only for the start and the goal, never along primitives
    EXPECT_LE(checker->stateCalls, 4);
}

// A planner that outlives its thread's spare shape cache (here a function-local static, destroyed
// after the main thread's thread_local objects): at exit its search must not hand its cache's room
// to the destroyed spare, which holds the freed room of a smaller search (a double free at exit,
// which makes this test's process fail, without the guard).
TEST(LatticePlanner, APlannerDestroyedAfterItsThreadsSpareShapeCacheLeavesItAlone)
{
    auto plan = [](const std::shared_ptr<LatticePlanner> &planner, const ob::SpaceInformationPtr &si, const Vec3 &goal)
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        setStartGoal(si, pdef, Vec3(0, 0, 1), goal, 0.5);
        planner->setProblemDefinition(pdef);
        planner->setup();
        EXPECT_EQ(planner->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    };
    auto space = makeSpace(3, 2);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([space](const ob::State *st) { return kPillar.free(space->getPosition(st)); });
    si->setup();
    // the long-lived planner: a search around the pillar, with many shapes
    static const std::shared_ptr<LatticePlanner> longLived = std::make_shared<LatticePlanner>(si);
    longLived->setTau(0.5);
    longLived->setEpsilon(1.0);
    longLived->setThreads(1);
    plan(longLived, si, Vec3(6, 0, 1));
    // a smaller search after it, whose room the spare keeps
    {
        auto small = std::make_shared<LatticePlanner>(si);
        small->setTau(0.5);
        small->setThreads(1);
        plan(small, si, Vec3(1, 0, 1));
    }
    EXPECT_GT(longLived->expansions(), 10u);
}

// At order 1 with a whole-primitive checker the geometric path is the lattice's states alone: the
// primitives are straight segments the space interpolates exactly, so check() tests the checked
// motions; the path has the dense path's length. With a plain state checker, or a path_resolution,
// it stays dense (check() must see the sampled states).
TEST(LatticePlanner, AnOrderOneGeometricPathHoldsTheLatticeStatesWithAWholePrimitiveChecker)
{
    auto plan = [](bool whole, double resolution, unsigned int order = 1)
    {
        auto space = makeSpace(3, order);
        auto ss = std::make_shared<og::SimpleSetup>(space);
        if (whole)
            ss->setStateValidityChecker(
                std::make_shared<WholePrimitiveChecker>(ss->getSpaceInformation(), space.get()));
        else
            ss->setStateValidityChecker([space](const ob::State *st) { return kPillar.free(space->getPosition(st)); });
        auto planner = std::make_shared<LatticePlanner>(ss->getSpaceInformation());
        planner->setTau(0.5);
        planner->setThreads(1);  // (WholePrimitiveChecker's counters are not atomic)
        planner->setPathResolution(resolution);
        ss->setPlanner(planner);
        setStartGoal(ss->getSpaceInformation(), ss->getProblemDefinition(), Vec3(0, 0, 1), Vec3(6, 0, 1), 0.5);
        ss->setup();
        EXPECT_EQ(ss->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
        return std::make_pair(ss, planner);
    };
    const auto [ss, planner] = plan(true, 0.0);
    const og::PathGeometric &path = ss->getSolutionPath();
    const flatlattice::Trajectory &traj = *planner->getTrajectory();
    ASSERT_GE(traj.size(), 3u);
    ASSERT_EQ(path.getStateCount(), traj.size() + 1);
    const auto *space = ss->getStateSpace()->as<FlatStateSpace>();
    EXPECT_EQ(space->getPosition(path.getState(0)), traj.start().p());
    for (std::size_t i = 0; i < traj.size(); ++i)
        EXPECT_EQ(space->getPosition(path.getState(i + 1)), traj.primitives()[i].end().p()) << i;
    // every state check() asks about lies on a primitive (the certified motions), between the
    // path's states as well as at them
    std::size_t asked = 0;
    double farthest = 0.0;
    ss->getSpaceInformation()->setStateValidityChecker(
        [&](const ob::State *st)
        {
            const Vec3 x = space->getPosition(st);
            double nearest = std::numeric_limits<double>::infinity();
            for (const flatlattice::Primitive &p : traj.primitives())
            {
                const Vec3 a = p.start().p(), b = p.end().p();
                const double f = std::clamp((x - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-300), 0.0, 1.0);
                nearest = std::min(nearest, (a + f * (b - a) - x).norm());
            }
            farthest = std::max(farthest, nearest);
            ++asked;
            return true;
        });
    EXPECT_TRUE(path.check());
    EXPECT_GT(asked, 2 * path.getStateCount());
    EXPECT_LT(farthest, 1e-9);
    const auto dense = plan(true, 0.01);
    EXPECT_GT(dense.first->getSolutionPath().getStateCount(), 10 * path.getStateCount());
    const auto sampled = plan(false, 0.0);
    EXPECT_GT(sampled.first->getSolutionPath().getStateCount(), sampled.second->getTrajectory()->size() + 1);
    EXPECT_TRUE(sampled.first->getSolutionPath().check());
    // at order 2 the interpolation is not the primitive: dense with the same checker
    const auto second = plan(true, 0.0, 2);
    EXPECT_GT(second.first->getSolutionPath().getStateCount(), 2 * second.second->getTrajectory()->size() + 1);
}

namespace
{
    /// Whole primitives against discs at 21 instants: the same answer for the planner and the oracle.
    class DiscPrimitiveChecker : public ob::StateValidityChecker, public flatlattice::PrimitiveValidityChecker
    {
    public:
        DiscPrimitiveChecker(const ob::SpaceInformationPtr &si, Obstacles obstacles)
          : ob::StateValidityChecker(si), obstacles_(std::move(obstacles))
        {
        }
        bool isValid(const ob::State *s) const override
        {
            return si_->satisfiesBounds(s) &&
                   obstacles_.free(flatlattice::readFlatState(si_->getStateSpace().get(), s).p());
        }
        bool isPrimitiveValid(const flatlattice::Primitive &p) const override
        {
            for (int i = 0; i <= 20; ++i)
                if (!obstacles_.free(p.derivative(0, p.duration() * i / 20.0)))
                    return false;
            return true;
        }

    private:
        Obstacles obstacles_;
    };

    /// The lattice of the brute-force comparisons: tau 0.5, inputs {-1, 0, 1} per axis, rho 3.
    constexpr double kBruteTau = 0.5, kBruteUMax = 1.0, kBruteRho = 3.0;

    /// order 2: v in {-1, -0.5, ..., 1}; order 3: a in {-0.5, 0, 0.5}, |v| <= 0.4
    std::array<double, 4> bruteForceLimits(unsigned int order)
    {
        return order == 2 ? std::array<double, 4>{0.0, 1.2, 1.0, 0.0} : std::array<double, 4>{0.0, 0.4, 0.8, 1.0};
    }

    /// A 2-D (or 3-D) space of the order and limits above (per axis, as the brute force bounds
    /// them), positions in [-box, box]^dim.
    std::shared_ptr<FlatStateSpace> bruteForceSpace(unsigned int order, double box, unsigned int dim = 2)
    {
        const auto limits = bruteForceLimits(order);
        auto space = std::make_shared<FlatStateSpace>(
            dim, order, FlatLimits{limits[1], limits[2], 1.0, flatlattice::LimitNorm::Infinity});
        const double z = dim == 3 ? box : 0.0;
        space->setPositionBounds(Vec3(-box, -box, -z), Vec3(box, box, z));
        return space;
    }

    /// A planner on the lattice and limits bruteForceLatticeCost() searches.
    void setLikeBruteForce(LatticePlanner &planner, unsigned int order, double epsilon)
    {
        const auto limits = bruteForceLimits(order);
        planner.setTau(kBruteTau);
        planner.setUMax(kBruteUMax);
        planner.setRho(kBruteRho);
        planner.setEpsilon(epsilon);
        planner.setVMax(limits[1]);
        planner.setAMax(limits[2]);
        planner.setJMax(limits[3] > 0.0 ? limits[3] : 1.0);
    }

    /// A start drawn near the box's left side, its velocity on the lattice (up to `speedSteps`
    /// steps per axis) and, at order 3 when `accelerate`, its acceleration too.
    FlatState bruteForceStart(flatlattice::test::Random &rng, unsigned int order, double box, int speedSteps,
                              bool accelerate)
    {
        FlatState start;
        start.p() = Vec3(rng.uniform(-0.9, -0.6) * box, rng.uniform(-0.9, 0.9) * box, 0.0);
        const double vStep = order == 2 ? kBruteUMax * kBruteTau : kBruteUMax * kBruteTau * kBruteTau / 2.0;
        for (int a = 0; a < 2; ++a)
        {
            start.v()[a] = vStep * rng.integer(-speedSteps, speedSteps);
            if (order == 3 && accelerate)
                start.a()[a] = kBruteUMax * kBruteTau * rng.integer(-1, 1);
        }
        return start;
    }

    /// An independent Dijkstra over the lattice, nothing cached: every child primitive is built from
    /// its parent's state and checked for the limits (per axis, over the whole primitive), the
    /// position bounds (its exact bounding box) and the checker. The optimal cost to the goal ball,
    /// or infinity; `expanded` counts the states expanded (when the goal is out of reach: every
    /// state the lattice reaches, each once, keyed by its rounded derivatives). In 2-D, or in 3-D
    /// with inputs {-1, 0, 1} on z too.
    double bruteForceLatticeCost(const FlatState &start, unsigned int order, const Vec3 &low, const Vec3 &high,
                                 const DiscPrimitiveChecker &checker, const Vec3 &goal, double radius,
                                 std::size_t &expanded, unsigned int dim = 2)
    {
        const double tau = kBruteTau, uMax = kBruteUMax, rho = kBruteRho;
        const auto limits = bruteForceLimits(order);
        expanded = 0;
        using Key = std::array<long long, 9>;
        auto keyOf = [order](const FlatState &s)
        {
            Key k{};
            for (unsigned int m = 0; m < order; ++m)
                for (int a = 0; a < 3; ++a)
                    k[3 * m + a] = std::llround(s.d[m][a] * 1e6);
            return k;
        };
        const int zInputs = dim == 3 ? 1 : 0;
        std::vector<FlatState> states{start};
        std::vector<double> g{0.0};
        std::vector<bool> closed{false};
        std::map<Key, int> index{{keyOf(start), 0}};
        using Entry = std::pair<double, int>;
        std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
        open.push({0.0, 0});
        while (!open.empty())
        {
            const int i = open.top().second;
            open.pop();
            if (closed[i])
                continue;
            closed[i] = true;
            const FlatState s = states[i];
            if ((s.p() - goal).norm() <= radius)
                return g[i];
            ++expanded;
            for (int ux = -1; ux <= 1; ++ux)
                for (int uy = -1; uy <= 1; ++uy)
                    for (int uz = -zInputs; uz <= zInputs; ++uz)
                    {
                        const Vec3 u(ux * uMax, uy * uMax, uz * uMax);
                        const flatlattice::Primitive q(s, u, tau, order, dim);
                        bool ok = true;
                        for (unsigned int m = 1; m <= std::min(order, 3u); ++m)
                            ok = ok && q.maxMagnitude(m, flatlattice::LimitNorm::Infinity) <= limits[m] * (1 + 1e-12);
                        Vec3 lo, hi;
                        q.range(0, lo, hi);
                        ok = ok && (lo.array() >= low.array()).all() && (hi.array() <= high.array()).all();
                        if (!ok || !checker.isPrimitiveValid(q))
                            continue;
                        const FlatState e = q.end();
                        const double cost = g[i] + (u.squaredNorm() + rho) * tau;
                        const auto [it, added] = index.emplace(keyOf(e), static_cast<int>(states.size()));
                        if (added)
                        {
                            states.push_back(e);
                            g.push_back(cost);
                            closed.push_back(false);
                        }
                        else if (closed[it->second] || g[it->second] <= cost)
                            continue;
                        g[it->second] = cost;
                        open.push({cost, it->second});
                    }
        }
        return std::numeric_limits<double>::infinity();
    }
}  // namespace

// The planner's search (with what it caches per lattice velocity and input: the limits and the
// primitive's bounding box) keeps the optimum of an uncached brute-force Dijkstra, on problems where
// the limits, the bounds and obstacles all prune children: moving starts, tight boxes, and (the
// last 12 trials) starts off the lattice, whose cache is keyed by the step count too.
TEST(LatticePlanner, MatchesAnUncachedBruteForceLatticeSearch)
{
    flatlattice::test::Random rng;
    int compared = 0, unsolvable = 0, comparedOff = 0;
    for (int trial = 0; trial < 36; ++trial)
    {
        const unsigned int order = trial % 3 == 2 ? 3 : 2;
        const double box = order == 2 ? 2.0 : 0.8;
        auto space = bruteForceSpace(order, box);
        const Obstacles obstacles = randomDiscsIn(rng, box, 2.5);
        // a moving start on the lattice, inside the limits, near a side of the box and often heading
        // out of it; the goal near the opposite side, so that paths outside the box would be shorter
        FlatState start = bruteForceStart(rng, order, box, 2, true);
        const bool offLattice = trial >= 24;
        if (offLattice)
        {
            // shifted off the lattice by a fraction of a step (no whole number of steps brings the
            // shift back onto it within the box), still inside the limits
            const double vStep = order == 2 ? kBruteUMax * kBruteTau : kBruteUMax * kBruteTau * kBruteTau / 2.0;
            for (int a = 0; a < 2; ++a)
            {
                start.v()[a] += (start.v()[a] > 0.0 ? -1.0 : 1.0) * vStep * rng.uniform(0.1, 0.9) / std::sqrt(2.0);
                if (order == 3)
                    start.a()[a] += (start.a()[a] > 0.0 ? -1.0 : 1.0) * kBruteUMax * kBruteTau * rng.uniform(0.1, 0.9) /
                                    std::sqrt(3.0);
            }
        }
        const Vec3 goal(rng.uniform(0.5, 0.8) * box, rng.uniform(-0.9, 0.9) * box, 0.0);
        if (!obstacles.free(goal) || !obstacles.free(start.p()))
            continue;
        const double radius = order == 2 ? 0.3 : 0.15;

        auto si = std::make_shared<ob::SpaceInformation>(space);
        auto checker = std::make_shared<DiscPrimitiveChecker>(si, obstacles);
        si->setStateValidityChecker(checker);
        si->setup();
        std::size_t reachable = 0;
        const double expected = bruteForceLatticeCost(start, order, Vec3(-box, -box, 0), Vec3(box, box, 0), *checker,
                                                      goal, radius, reachable);
        for (double epsilon : {0.0, 1.0})
        {
            auto pdef = std::make_shared<ob::ProblemDefinition>(si);
            ob::ScopedState<> s(space), g(space);
            FlatState fg;
            fg.p() = goal;
            flatlattice::writeFlatState(space.get(), start, s.get());
            flatlattice::writeFlatState(space.get(), fg, g.get());
            pdef->addStartState(s);
            pdef->setGoalState(g, radius);
            LatticePlanner planner(si);
            setLikeBruteForce(planner, order, epsilon);
            planner.setProblemDefinition(pdef);
            planner.setup();
            const auto status = planner.solve(neverTerminate());
            if (std::isinf(expected))
            {
                EXPECT_EQ(status, flatlattice::detail::kExhaustedStatus)
                    << "trial " << trial;  // the graph is exhausted
                // one state per lattice point: Dijkstra expands each reachable one once, and A* (its
                // children queued as unchecked candidates) holds each once, found by its key
                if (epsilon == 0.0)
                {
                    EXPECT_EQ(planner.expansions(), reachable) << "trial " << trial;
                }
                EXPECT_EQ(planner.getPlannerProgressProperties().at("states INTEGER")(), std::to_string(reachable))
                    << "trial " << trial << " epsilon " << epsilon;
                continue;
            }
            ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << "trial " << trial << " epsilon " << epsilon;
            EXPECT_NEAR(planner.getTrajectory()->cost(kBruteRho), expected, 1e-9 * expected)
                << "trial " << trial << " order " << order << " epsilon " << epsilon;
        }
        ++(std::isinf(expected) ? unsolvable : compared);
        comparedOff += offLattice && !std::isinf(expected);
    }
    EXPECT_GE(compared, 20);
    EXPECT_GE(comparedOff, 5);
    std::printf("compared %d problems with the brute-force search, %d unsolvable on the lattice\n", compared,
                unsolvable);
}

// A search stopped by its termination condition goes on at the next solve() on the same problem,
// but not after the SpaceInformation's checker was replaced (a replanning loop's map that grew):
// that is a new problem, searched with the new checker, and the old one may be gone by then (the
// search holds the checker it was made with; a resumed search read the freed one, which
// AddressSanitizer reported in a flight).
TEST(LatticePlanner, AReplacedValidityCheckerMakesANewProblem)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    auto space = std::make_shared<FlatStateSpace>(2, 2, FlatLimits{1.5, 2.0, 1.0});
    space->setPositionBounds(Vec3(-4, -4, 0), Vec3(4, 4, 0));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(std::make_shared<DiscPrimitiveChecker>(si, Obstacles{}));
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    setStartGoal(si, pdef, Vec3(-3, 0, 0), Vec3(3, 0, 0), 0.3);
    LatticePlanner planner(si);
    planner.setProblemDefinition(pdef);
    planner.setTau(0.5);
    planner.setUMax(1.0);
    planner.setEpsilon(1.0);
    planner.setAnytime(false);
    planner.setup();
    int polls = 0;
    const ob::PlannerTerminationCondition soon([&] { return ++polls > 30; });
    ASSERT_NE(planner.solve(soon), ob::PlannerStatus::EXACT_SOLUTION);
    // a wall across the straight line, y in [-2.5, 2.5]; the first checker's last owner let go
    Obstacles wall;
    for (double y = -2.5; y <= 2.5 + 1e-9; y += 0.25)
        wall.balls.push_back({Vec3(0, y, 0), 0.2});
    si->setStateValidityChecker(std::make_shared<DiscPrimitiveChecker>(si, wall));
    si->setup();
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    const flatlattice::Trajectory &t = *planner.getTrajectory();
    for (const auto &sample : t.sample(1e-3))
        ASSERT_TRUE(wall.free(sample.state.p())) << "through the new wall at " << sample.t << " s";
    // the same checker again: the search goes on (here: its solution stands)
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner.getTrajectory()->size(), t.size());
}

namespace
{
    /// A goal region no state satisfies: the search must exhaust the lattice.
    class NowhereGoal : public ob::GoalRegion
    {
    public:
        using ob::GoalRegion::GoalRegion;
        double distanceGoal(const ob::State *) const override { return 1.0; }
    };

    /// The expansions of a Dijkstra search (epsilon 0) on the brute-force lattice from `start` to
    /// a goal no state meets, which must exhaust the lattice.
    unsigned long long exhaustedExpansions(const ob::SpaceInformationPtr &si, const FlatState &start,
                                           unsigned int order)
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> s(si->getStateSpace());
        flatlattice::writeFlatState(si->getStateSpace().get(), start, s.get());
        pdef->addStartState(s);
        pdef->setGoal(std::make_shared<NowhereGoal>(si));
        LatticePlanner planner(si);
        setLikeBruteForce(planner, order, 0.0);
        planner.setProblemDefinition(pdef);
        planner.setup();
        EXPECT_EQ(planner.solve(neverTerminate()), flatlattice::detail::kExhaustedStatus);
        return planner.expansions();
    }
}  // namespace

// Duplicate detection, against the brute-force search's own keys (rounded derivatives): with the
// goal out of reach Dijkstra expands every state the lattice reaches exactly once, so the planner's
// expansions count the distinct lattice points, on moving starts among random discs.
TEST(LatticePlanner, ExpandsEachReachableLatticePointOnce)
{
    flatlattice::test::Random rng;
    for (int trial = 0; trial < 6; ++trial)
    {
        const unsigned int order = trial % 2 == 0 ? 2 : 3;
        const double box = order == 2 ? 1.0 : 0.5;
        auto space = bruteForceSpace(order, box);
        const Obstacles obstacles = randomDiscsIn(rng, box, 5.0);
        const FlatState start = bruteForceStart(rng, order, box, 1, false);
        if (!obstacles.free(start.p()))
            continue;
        auto si = std::make_shared<ob::SpaceInformation>(space);
        auto checker = std::make_shared<DiscPrimitiveChecker>(si, obstacles);
        si->setStateValidityChecker(checker);
        si->setup();
        std::size_t reachable = 0;
        const double cost = bruteForceLatticeCost(start, order, Vec3(-box, -box, 0), Vec3(box, box, 0), *checker,
                                                  Vec3(100, 100, 0), 0.0, reachable);
        ASSERT_TRUE(std::isinf(cost));
        EXPECT_EQ(exhaustedExpansions(si, start, order), reachable) << "trial " << trial << " order " << order;
        EXPECT_GT(reachable, order == 2 ? 1000u : 100u) << "trial " << trial;
        std::printf("trial %d, order %u: %zu lattice points reached\n", trial, order, reachable);
    }
}

// The same in 3-D, where the limits on z prune children too (the shape cache factors a child's
// limits, box and end by axis under the per-axis norm: a z verdict, box or end taken from the wrong
// input or ignored changes the points reached or the cost), on moving starts among random discs:
// the lattice exhausted at epsilon 0 (children checked when made), and the cost to a goal ball at
// epsilon 1 (lazy candidates, whose children's ends come from the shape cache).
TEST(LatticePlanner, MatchesTheBruteForceLatticeSearchIn3D)
{
    flatlattice::test::Random rng;
    int exhausted = 0, solved = 0;
    for (int trial = 0; trial < 5; ++trial)
    {
        const unsigned int order = trial % 2 == 0 ? 2 : 3;
        const double box = order == 2 ? 0.5 : 0.3;
        auto space = bruteForceSpace(order, box, 3);
        const Obstacles obstacles = randomDiscsIn(rng, box, 5.0);
        FlatState start = bruteForceStart(rng, order, box, 1, false);
        start.p().z() = rng.uniform(-0.5, 0.5) * box;
        start.v().z() =
            (order == 2 ? kBruteUMax * kBruteTau : kBruteUMax * kBruteTau * kBruteTau / 2.0) * rng.integer(-1, 1);
        const Vec3 goal(rng.uniform(0.5, 0.8) * box, rng.uniform(-0.8, 0.8) * box, rng.uniform(-0.8, 0.8) * box);
        if (!obstacles.free(start.p()) || !obstacles.free(goal))
            continue;
        auto si = std::make_shared<ob::SpaceInformation>(space);
        auto checker = std::make_shared<DiscPrimitiveChecker>(si, obstacles);
        si->setStateValidityChecker(checker);
        si->setup();
        const Vec3 low(-box, -box, -box), high(box, box, box);
        std::size_t reachable = 0;
        ASSERT_TRUE(
            std::isinf(bruteForceLatticeCost(start, order, low, high, *checker, Vec3(100, 100, 0), 0.0, reachable, 3)));
        if (reachable < 100)
            continue;  // a start whose every child leaves the box or meets a disc
        EXPECT_EQ(exhaustedExpansions(si, start, order), reachable) << "trial " << trial << " order " << order;
        std::printf("trial %d, order %u: %zu lattice points reached in 3-D\n", trial, order, reachable);
        ++exhausted;
        const double radius = order == 2 ? 0.15 : 0.1;
        std::size_t expanded = 0;
        const double expected = bruteForceLatticeCost(start, order, low, high, *checker, goal, radius, expanded, 3);
        if (std::isinf(expected))
            continue;
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> s(space), g(space);
        FlatState fg;
        fg.p() = goal;
        flatlattice::writeFlatState(space.get(), start, s.get());
        flatlattice::writeFlatState(space.get(), fg, g.get());
        pdef->addStartState(s);
        pdef->setGoalState(g, radius);
        LatticePlanner planner(si);
        setLikeBruteForce(planner, order, 1.0);
        planner.setProblemDefinition(pdef);
        planner.setup();
        ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION) << "trial " << trial;
        EXPECT_NEAR(planner.getTrajectory()->cost(kBruteRho), expected, 1e-9 * expected)
            << "trial " << trial << " order " << order;
        ++solved;
    }
    EXPECT_GE(exhausted, 3);
    EXPECT_GE(solved, 2);
}

namespace
{
    /// Six random discs in the 8 m box and a start and goal 7 m apart across it; false when either
    /// is blocked.
    bool randomDiscProblem(flatlattice::test::Random &rng, Obstacles &obstacles, Vec3 &start, Vec3 &goal)
    {
        for (int i = 0; i < 6; ++i)
            obstacles.balls.push_back({rng.vector(3.0, 2), rng.uniform(0.3, 0.8)});
        start = Vec3(-3.5, rng.uniform(-3.0, 3.0), 0.0);
        goal = Vec3(3.5, rng.uniform(-3.0, 3.0), 0.0);
        return obstacles.free(start) && obstacles.free(goal);
    }

    /// The disc check, counting its calls and remembering the primitives it passed.
    class CountingDiscChecker : public DiscPrimitiveChecker
    {
    public:
        using DiscPrimitiveChecker::DiscPrimitiveChecker;
        bool isPrimitiveValid(const flatlattice::Primitive &p) const override
        {
            const bool valid = DiscPrimitiveChecker::isPrimitiveValid(p);
            const std::lock_guard<std::mutex> lock(mutex_);
            ++checks_;
            if (valid)
                passed_.push_back({p.start().p(), p.start().v(), p.input()});
            return valid;
        }
        std::size_t checks() const { return checks_; }
        bool passed(const flatlattice::Primitive &p) const
        {
            for (const auto &q : passed_)
                if ((q[0] - p.start().p()).norm() < 1e-9 && (q[1] - p.start().v()).norm() < 1e-9 &&
                    (q[2] - p.input()).norm() < 1e-12)
                    return true;
            return false;
        }

    private:
        mutable std::mutex mutex_;
        mutable std::size_t checks_ = 0;
        mutable std::vector<std::array<Vec3, 3>> passed_;
    };
}  // namespace

TEST(LatticePlanner, ChecksAChildOnlyWhenItReachesTheTop)
{
    // Lazy edges: on an anchored lattice a child is checked when it reaches the top of the open
    // list, not when it is made. Every primitive of the plan must have been checked (and passed),
    // and the checks must be close to one per expansion: checking each new child at once costs
    // about three per expansion here (the test fails so when the lazy queueing is switched off).
    flatlattice::test::Random rng(2024);
    double checksPerExpansion = 0.0;
    int solved = 0;
    for (int trial = 0; trial < 12; ++trial)
    {
        auto space = std::make_shared<FlatStateSpace>(2, 2, FlatLimits{1.0, 1.0, 1.0});
        space->setPositionBounds(Vec3(-4, -4, 0), Vec3(4, 4, 0));
        Obstacles obstacles;
        Vec3 start, goal;
        if (!randomDiscProblem(rng, obstacles, start, goal))
            continue;
        auto si = std::make_shared<ob::SpaceInformation>(space);
        auto checker = std::make_shared<CountingDiscChecker>(si, obstacles);
        si->setStateValidityChecker(checker);
        si->setup();
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        setStartGoal(si, pdef, start, goal, 0.4);
        LatticePlanner planner(si);
        planner.setTau(0.5);
        planner.setUMax(1.0);
        planner.setRho(10.0);
        planner.setThreads(1);                // (checks run ahead check children that never reach the top)
        planner.setAnalyticExpansion(false);  // (its shots are checked in full, not lazily)
        planner.setProblemDefinition(pdef);
        planner.setup();
        if (planner.solve(neverTerminate()) != ob::PlannerStatus::EXACT_SOLUTION)
            continue;
        ++solved;
        for (const auto &p : planner.getTrajectory()->primitives())
            EXPECT_TRUE(checker->passed(p)) << "trial " << trial << ": a primitive of the plan was never checked";
        // a child is a state only once a candidate of it has passed: every state but the start is
        // reached by a checked primitive, so the planner data is a tree over all of them
        ob::PlannerData data(si);
        planner.getPlannerData(data);
        EXPECT_EQ(std::to_string(data.numVertices()), planner.getPlannerProgressProperties().at("states INTEGER")())
            << "trial " << trial;
        EXPECT_EQ(data.numEdges() + 1, data.numVertices()) << "trial " << trial;
        checksPerExpansion += static_cast<double>(checker->checks()) / static_cast<double>(planner.expansions());
    }
    ASSERT_GE(solved, 6);
    checksPerExpansion /= solved;
    std::printf("%.2f checks per expansion over %d problems\n", checksPerExpansion, solved);
    EXPECT_LT(checksPerExpansion, 2.0);
}

namespace
{
    /// The disc check with shape tokens: a shape's 21 instants as offsets from its start, checked
    /// wherever the planner moves it. Counts the tokens made and the checks of each kind.
    class TokenDiscChecker : public CountingDiscChecker
    {
    public:
        using CountingDiscChecker::CountingDiscChecker;
        flatlattice::ShapeToken shapeToken(const flatlattice::Primitive &p) const override
        {
            auto shape = std::make_unique<Shape>();
            shape->start = p.start();
            shape->input = p.input();
            for (int i = 0; i <= 20; ++i)
                shape->offsets.push_back(p.derivative(0, p.duration() * i / 20.0) - p.start().p());
            const std::lock_guard<std::mutex> lock(mutex_);
            shapes_.push_back(std::move(shape));
            return shapes_.back().get();
        }
        std::optional<bool> isTranslatedValid(flatlattice::ShapeToken token, const Vec3 &start) const override
        {
            const auto &shape = *static_cast<const Shape *>(token);
            {
                const std::lock_guard<std::mutex> lock(mutex_);
                ++translated_;
            }
            for (const Vec3 &d : shape.offsets)
                if (!isFree(start + d))
                    return false;
            return true;
        }
        std::size_t tokens() const { return shapes_.size(); }
        std::size_t translated() const { return translated_; }
        /// Whether two tokens were made for one shape (the planner asks once per shape and input).
        bool tokenAskedTwice() const
        {
            for (std::size_t i = 0; i < shapes_.size(); ++i)
                for (std::size_t j = 0; j < i; ++j)
                {
                    bool same = (shapes_[i]->input - shapes_[j]->input).norm() < 1e-12;
                    for (unsigned int m = 1; m < flatlattice::kMaxOrder; ++m)
                        same = same && (shapes_[i]->start.d[m] - shapes_[j]->start.d[m]).norm() < 1e-9;
                    if (same)
                        return true;
                }
            return false;
        }

    private:
        struct Shape : flatlattice::ShapeTokenData
        {
            FlatState start;
            Vec3 input;
            std::vector<Vec3> offsets;
        };
        bool isFree(const Vec3 &p) const
        {
            auto state = si_->allocState();
            flatlattice::FlatState f;
            f.p() = p;
            flatlattice::writeFlatState(si_->getStateSpace().get(), f, state);
            const bool free = isValid(state);
            si_->freeState(state);
            return free;
        }
        mutable std::mutex mutex_;
        mutable std::vector<std::unique_ptr<Shape>> shapes_;
        mutable std::size_t translated_ = 0;
    };
}  // namespace

TEST(LatticePlanner, ChecksAShapeFromManyStartsThroughItsToken)
{
    // A checker with shape tokens gets the same plans as without them, each of its shapes is
    // asked for once, and nearly every check goes through a token.
    flatlattice::test::Random rng(2025);
    int solved = 0;
    for (int trial = 0; trial < 10; ++trial)
    {
        Obstacles obstacles;
        Vec3 start, goal;
        if (!randomDiscProblem(rng, obstacles, start, goal))
            continue;
        const unsigned int order = 2 + static_cast<unsigned int>(trial % 2);
        auto plan = [&](const std::shared_ptr<CountingDiscChecker> &checker, const ob::SpaceInformationPtr &si)
        {
            si->setStateValidityChecker(checker);
            si->setup();
            auto pdef = std::make_shared<ob::ProblemDefinition>(si);
            setStartGoal(si, pdef, start, goal, 0.4);
            auto planner = std::make_unique<LatticePlanner>(si);
            planner->setTau(0.5);
            planner->setUMax(1.0);
            planner->setRho(10.0);
            planner->setThreads(1);                // (checks run ahead would count in the plain checker's checks)
            planner->setAnalyticExpansion(false);  // (shots are checked in full, never through a token)
            planner->setProblemDefinition(pdef);
            planner->setup();
            const auto status = planner->solve(neverTerminate());
            return std::make_pair(status == ob::PlannerStatus::EXACT_SOLUTION, std::move(planner));
        };
        auto space = std::make_shared<FlatStateSpace>(2, order, FlatLimits{1.0, 1.0, 1.0});
        space->setPositionBounds(Vec3(-4, -4, 0), Vec3(4, 4, 0));
        auto plainSi = std::make_shared<ob::SpaceInformation>(space),
             tokenSi = std::make_shared<ob::SpaceInformation>(space);
        auto plainChecker = std::make_shared<CountingDiscChecker>(plainSi, obstacles);
        auto tokenChecker = std::make_shared<TokenDiscChecker>(tokenSi, obstacles);
        const auto [plainSolved, plainPlanner] = plan(plainChecker, plainSi);
        const auto [tokenSolved, tokenPlanner] = plan(tokenChecker, tokenSi);
        ASSERT_EQ(plainSolved, tokenSolved) << "trial " << trial;
        EXPECT_EQ(plainPlanner->expansions(), tokenPlanner->expansions()) << "trial " << trial;
        if (!plainSolved)
            continue;
        ++solved;
        EXPECT_NEAR(plainPlanner->getTrajectory()->cost(10.0), tokenPlanner->getTrajectory()->cost(10.0), 1e-9)
            << "trial " << trial;
        EXPECT_FALSE(tokenChecker->tokenAskedTwice()) << "trial " << trial;
        EXPECT_GT(tokenChecker->translated(), 0u);
        // whole primitives only where a token cannot be used (a box near the bounds, or none)
        EXPECT_LT(tokenChecker->checks(), plainChecker->checks() / 4) << "trial " << trial;
        EXPECT_GE(tokenChecker->translated() + tokenChecker->checks(), plainChecker->checks());
    }
    EXPECT_GE(solved, 5);
}

namespace
{
    class NotARegion : public ob::Goal
    {
    public:
        using ob::Goal::Goal;
        bool isSatisfied(const ob::State *) const override { return false; }
    };
}  // namespace

TEST(LatticePlanner, BadInputGetsTheRightStatus)
{
    auto space = makeSpace(3, 2);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([&](const ob::State *s) { return kPillar.free(space->getPosition(s)); });
    si->setup();
    auto run = [&](const Vec3 &start, const Vec3 &startVelocity, const Vec3 &goal)
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        setStartGoal(si, pdef, start, goal, 0.5);
        if (startVelocity != Vec3::Zero())
        {
            ob::ScopedState<FlatStateSpace> s(space);
            FlatState fs;
            fs.p() = start;
            fs.v() = startVelocity;
            space->setFlatState(s.get(), fs);
            pdef->clearStartStates();
            pdef->addStartState(s);
        }
        LatticePlanner planner(si);
        planner.setProblemDefinition(pdef);
        return planner.solve(neverTerminate());
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(run(Vec3(-5, 0, 1), Vec3::Zero(), Vec3(6, 0, 1)), ob::PlannerStatus::INVALID_START);   // out of bounds
    EXPECT_EQ(run(Vec3(3, 0, 0.5), Vec3::Zero(), Vec3(6, 0, 1)), ob::PlannerStatus::INVALID_START);  // in collision
    EXPECT_EQ(run(Vec3(nan, 0, 1), Vec3::Zero(), Vec3(6, 0, 1)), ob::PlannerStatus::INVALID_START);
    EXPECT_EQ(run(Vec3(0, 0, 1), Vec3(1.9, 0, 0), Vec3(6, 0, 1)), ob::PlannerStatus::EXACT_SOLUTION);
    // velocity limit 2 (the FlatStateSpace bounds hold it too)
    EXPECT_EQ(run(Vec3(0, 0, 1), Vec3(2.5, 0, 0), Vec3(6, 0, 1)), ob::PlannerStatus::INVALID_START);
    EXPECT_EQ(run(Vec3(0, 0, 1), Vec3::Zero(), Vec3(3, 0, 0.5)), ob::PlannerStatus::INVALID_GOAL);
    EXPECT_EQ(run(Vec3(0, 0, 1), Vec3::Zero(), Vec3(60, 0, 1)), ob::PlannerStatus::INVALID_GOAL);

    // a goal type it cannot use
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    setStartGoal(si, pdef, Vec3(0, 0, 1), Vec3(6, 0, 1), 0.5);
    pdef->setGoal(std::make_shared<NotARegion>(si));
    LatticePlanner planner(si);
    planner.setProblemDefinition(pdef);
    EXPECT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE);

    // unsupported state spaces and parameters
    auto so = std::make_shared<ob::RealVectorStateSpace>(4);
    so->setBounds(0, 1);
    EXPECT_THROW(LatticePlanner(std::make_shared<ob::SpaceInformation>(so)), ompl::Exception);
    LatticePlanner p(si);
    EXPECT_THROW(p.setTau(0.0), ompl::Exception);
    EXPECT_THROW(p.setTau(nan), ompl::Exception);
    EXPECT_THROW(p.setEpsilon(0.5), ompl::Exception);
    EXPECT_THROW(p.setUMax(-1.0), ompl::Exception);
    EXPECT_THROW(p.setUSamples(0), ompl::Exception);
    EXPECT_THROW(p.setUSamples(51), ompl::Exception);  // 103^3 inputs: refused
    EXPECT_THROW(p.setVMax(0.0), ompl::Exception);
    EXPECT_THROW(p.setLimitNorm(1), ompl::Exception);
    EXPECT_THROW(p.setOrder(3), ompl::Exception);
    EXPECT_THROW(p.setMaxExpansions(0), ompl::Exception);
    // parameters by name, as a Benchmark or config file sets them
    EXPECT_TRUE(p.params().setParam("tau", "0.25"));
    EXPECT_DOUBLE_EQ(p.getTau(), 0.25);
    EXPECT_FALSE(p.params().setParam("tau", "-1"));
}

TEST(LatticePlanner, ReportsAnExhaustedGraphDistinctlyFromATimeout)
{
    // the goal sits inside a ring of obstacles: no lattice path reaches it
    auto space = std::make_shared<FlatStateSpace>(2, 1, FlatLimits{1.0, 1.0, 1.0});
    space->setPositionBounds(Vec3(-2, -2, 0), Vec3(2, 2, 1));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(
        [&](const ob::State *s)
        {
            const double r = space->getPosition(s).head<2>().norm();
            return r < 0.5 || r > 0.9;
        });
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    setStartGoal(si, pdef, Vec3(1.5, 1.5, 0), Vec3(0, 0, 0), 0.2);
    LatticePlanner planner(si);
    planner.setProblemDefinition(pdef);
    planner.setTau(0.5);
    EXPECT_EQ(planner.solve(neverTerminate()), flatlattice::detail::kExhaustedStatus);
    EXPECT_EQ(planner.getPlannerProgressProperties().at("search exhausted BOOLEAN")(), "1");
    // and it says what pruned the children: the ring, and the bounds around it
    EXPECT_GT(planner.prunedInCollision(), 0u);
    EXPECT_GT(planner.prunedOutOfBounds(), 0u);
    EXPECT_EQ(planner.getPlannerProgressProperties().at("pruned in collision INTEGER")(),
              std::to_string(planner.prunedInCollision()));
    // a budget in expansions ends it with an approximate solution instead
    planner.clear();
    planner.setMaxExpansions(5);
    EXPECT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::APPROXIMATE_SOLUTION);
    EXPECT_TRUE(planner.getTrajectory());
}

// The README's setup (jerk control, FlatLimits{5, 10, 60}, every planner setting at its default)
// reaches its goal: the default input keeps one step of tau within the acceleration limit. With the
// jerk limit as the input bound (60 x 0.2 s = 12 > 10) every child of the start broke the limit and
// the lattice was exhausted after one expansion; an explicit u_max 60 still is, and says why.
TEST(LatticePlanner, DefaultsSolveTheReadmeSetup)
{
    auto space = std::make_shared<FlatStateSpace>(3, 3, FlatLimits{5.0, 10.0, 60.0});
    space->setPositionBounds(Vec3(-1, -3, 0), Vec3(12, 3, 3));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State *) { return true; });
    si->setup();
    FlatState start, goal;
    start.p() = Vec3(0, 0, 1);
    goal.p() = Vec3(11, 0, 1);
    auto pdef = flatlattice::makeProblemDefinition(si, start, goal, 0.5);
    LatticePlanner planner(si);
    planner.setProblemDefinition(pdef);
    planner.setMaxExpansions(20000);
    EXPECT_DOUBLE_EQ(planner.getUMax(), 50.0);  // min(j_max, a_max / tau)
    planner.setup();
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_LE((planner.getTrajectory()->end().p() - goal.p()).norm(), 0.5);
    EXPECT_LE(planner.getTrajectory()->maxMagnitude(2, flatlattice::LimitNorm::Euclidean), 10.0 * (1 + 1e-9));

    LatticePlanner old(si);
    old.setProblemDefinition(pdef);
    old.setUMax(60.0);
    old.setup();
    EXPECT_EQ(old.solve(neverTerminate()), flatlattice::detail::kExhaustedStatus);
    EXPECT_EQ(old.expansions(), 1u);
    EXPECT_EQ(old.prunedBeyondLimits(), 26u);  // every input but 0; the zero input is the start again
    EXPECT_EQ(old.getPlannerProgressProperties().at("pruned beyond limits INTEGER")(), "26");
    EXPECT_EQ(old.prunedInCollision(), 0u);
}

// Unset, rho is u_max^2: effort and time weigh alike in a primitive at the input's bound, whatever
// the order and units. The prior searches weigh time as the planner they guide.
TEST(LatticePlanner, RhoDefaultsToTheInputBoundSquared)
{
    EXPECT_FALSE(flatlattice::LatticePlannerSettings{}.rho.has_value());
    auto space = std::make_shared<FlatStateSpace>(3, 3, FlatLimits{5.0, 10.0, 60.0});
    space->setPositionBounds(Vec3(-1, -3, 0), Vec3(12, 3, 3));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State *) { return true; });
    si->setup();
    LatticePlanner planner(si);
    EXPECT_DOUBLE_EQ(planner.getRho(), 2500.0);  // u_max = min(j_max, a_max / tau) = 50
    EXPECT_EQ(planner.params().getParam("rho")->getValue(), "2500");
    planner.setUMax(7.0);
    EXPECT_DOUBLE_EQ(planner.getRho(), 49.0);
    planner.setTau(0.5);  // (u_max is set: rho follows it, not the default input bound)
    EXPECT_DOUBLE_EQ(planner.getRho(), 49.0);
    planner.setRho(3.0);
    EXPECT_DOUBLE_EQ(planner.getRho(), 3.0);
    flatlattice::LatticePlannerSettings unset = planner.settings();
    unset.uMax.reset();
    unset.rho.reset();
    unset.tau = 0.2;
    planner.setSettings(unset);
    EXPECT_FALSE(planner.settings().rho.has_value());
    EXPECT_DOUBLE_EQ(planner.getRho(), 2500.0);
    // the order-2 prior's own default would be 10^2 (u_max = a_max): it takes the guided 2,500
    EXPECT_DOUBLE_EQ(*flatlattice::lowerOrderSettings(planner.settings()).rho, 2500.0);
    EXPECT_DOUBLE_EQ(flatlattice::timeWeight(flatlattice::lowerOrderSettings(planner.settings())), 2500.0);

    // the search's costs are (|u|^2 + 2500) tau
    FlatState start, goal;
    start.p() = Vec3(0, 0, 1);
    goal.p() = Vec3(11, 0, 1);
    auto pdef = flatlattice::makeProblemDefinition(si, start, goal, 0.5);
    std::vector<double> costs;
    pdef->setIntermediateSolutionCallback([&](const ob::Planner *, const std::vector<const ob::State *> &,
                                              const ob::Cost &c) { costs.push_back(c.value()); });
    planner.setProblemDefinition(pdef);
    planner.setMaxExpansions(20000);
    planner.setup();
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    const flatlattice::Trajectory &t = *planner.getTrajectory();
    ASSERT_FALSE(costs.empty());
    EXPECT_NEAR(costs.back(), t.controlEffort() + 2500.0 * t.duration(), 1e-9 * costs.back());
}

// Settings that can only end in an exhausted search, or in controls outside the control space, are
// refused at setup with the cause.
TEST(LatticePlanner, SetupRefusesInputsNoPrimitiveCanUse)
{
    auto space = std::make_shared<FlatStateSpace>(3, 3, FlatLimits{10.0, 10.0, 10.0});
    space->setPositionBounds(Vec3(0, 0, 0), Vec3(10, 10, 6));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State *) { return true; });
    si->setup();
    auto message = [](LatticePlanner &p) -> std::string
    {
        try
        {
            p.setup();
        }
        catch (const ompl::Exception &e)
        {
            return e.what();
        }
        return "";
    };
    LatticePlanner planner(si);
    planner.setUMax(30.0);  // beyond the jerk limit 10: every primitive of a non-zero input breaks it
    EXPECT_NE(message(planner).find("u_max = 30 exceeds the jerk limit 10"), std::string::npos) << message(planner);
    planner.setUMax(10.0);
    planner.setUMaxZ(12.0);
    EXPECT_NE(message(planner).find("u_max_z = 12 exceeds the jerk limit 10"), std::string::npos);
    planner.setUMaxZ(10.0);
    EXPECT_EQ(message(planner), "");

    // a control space: its bounds must hold the inputs, its durations the primitive's steps
    auto accel = std::make_shared<FlatStateSpace>(3, 2, FlatLimits{2.0, 2.0, 4.0});
    accel->setPositionBounds(Vec3(0, 0, 0), Vec3(10, 10, 6));
    auto csi = flatlattice::makeFlatControlSpaceInformation(accel, 1.0, 1.0, 0.1);
    EXPECT_EQ(csi->getMinControlDuration(), 1u);
    EXPECT_EQ(csi->getMaxControlDuration(), 10u);
    csi->setStateValidityChecker([](const ob::State *) { return true; });
    csi->setup();
    LatticePlanner control(csi);
    control.setTau(0.5);
    control.setUMax(2.0);
    EXPECT_NE(message(control).find("do not hold the lattice's inputs +-2 (u_max)"), std::string::npos)
        << message(control);
    control.setUMax(1.0);
    control.setUMaxZ(1.0);
    EXPECT_EQ(message(control), "");
    control.setTau(2.0);  // 20 steps of 0.1 s, beyond the 10 allowed
    EXPECT_NE(message(control).find("beyond the SpaceInformation's maximum control duration of 10 steps"),
              std::string::npos)
        << message(control);
    // controls that cannot hold the 3-D inputs: refused at setup, before any search
    auto narrow = std::make_shared<oc::SpaceInformation>(accel, std::make_shared<oc::RealVectorControlSpace>(accel, 2));
    narrow->setStatePropagator([](const ob::State *, const oc::Control *, double, ob::State *) {});
    narrow->setPropagationStepSize(0.1);
    narrow->setStateValidityChecker([](const ob::State *) { return true; });
    narrow->setup();
    LatticePlanner onNarrow(narrow);
    EXPECT_NE(message(onNarrow).find("is not a RealVectorControlSpace of dimension 3"), std::string::npos)
        << message(onNarrow);
    EXPECT_THROW(flatlattice::makeFlatControlSpaceInformation(accel, 1.0, 1.0, 0.1, 0, 10), std::invalid_argument);
    EXPECT_THROW(flatlattice::makeFlatControlSpaceInformation(accel, 1.0, 1.0, 0.1, 5, 4), std::invalid_argument);
}

TEST(LatticePlanner, ASecondSolveContinuesAStoppedSearch)
{
    // uninterrupted: the reference expansions and cost
    const auto reference = jerkPillarPlanner();
    reference->setup();
    ASSERT_EQ(reference->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    const double cost = reference->getTrajectory()->cost(reference->getRho());

    // stopped by max_expansions between two expansions, then resumed: the same search exactly
    const auto planner = jerkPillarPlanner();
    planner->setMaxExpansions(400);
    planner->setup();
    EXPECT_EQ(planner->solve(neverTerminate()), ob::PlannerStatus::APPROXIMATE_SOLUTION);
    EXPECT_EQ(planner->expansions(), 400u);
    planner->setMaxExpansions(1000000);
    ASSERT_EQ(planner->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner->expansions(), reference->expansions());
    EXPECT_EQ(planner->getTrajectory()->cost(planner->getRho()), cost);

    // stopped by the termination condition inside expansions (every 37th poll), resumed until it
    // solves: the same plan; an interrupted state is expanded again, at most once per solve()
    const auto interrupted = jerkPillarPlanner();
    interrupted->setup();
    unsigned int solves = 0;
    ob::PlannerStatus status = ob::PlannerStatus::TIMEOUT;
    while (status != ob::PlannerStatus::EXACT_SOLUTION && solves < 100000)
    {
        int polls = 0;
        status = interrupted->solve(ob::PlannerTerminationCondition([&] { return ++polls > 37; }));
        ++solves;
    }
    ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_GT(solves, 10u);
    EXPECT_EQ(interrupted->getTrajectory()->cost(interrupted->getRho()), cost);
    EXPECT_GE(interrupted->expansions(), reference->expansions());
    EXPECT_LE(interrupted->expansions(), reference->expansions() + solves);
}

TEST(LatticePlanner, PlansAgainForAStartOrGoalGivenAfterASuccess)
{
    auto space = makeSpace(2, 2);
    auto [si, pdef] = discProblem(space, kPillar, Vec3(6, 0, 0), 0.5);
    LatticePlanner planner(si);
    planner.setProblemDefinition(pdef);
    planner.setup();
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner.getTrajectory()->start().p(), Vec3::Zero());
    const unsigned long long first = planner.expansions();
    // the same problem: the same solution, no search
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner.expansions(), first);

    // a start state added: planned from it
    ob::ScopedState<> s(space);
    FlatState fs;
    fs.p() = Vec3(0, 2, 0);
    flatlattice::writeFlatState(space.get(), fs, s.get());
    pdef->addStartState(s);
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner.getTrajectory()->start().p(), Vec3(0, 2, 0));
    EXPECT_LE((planner.getTrajectory()->end().p() - Vec3(6, 0, 0)).norm(), 0.5);

    // the goal moved (the same GoalState object): planned to the new goal
    auto *goal = pdef->getGoal()->as<ob::GoalState>();
    ob::ScopedState<> g(space);
    FlatState fg;
    fg.p() = Vec3(5, -2, 0);
    flatlattice::writeFlatState(space.get(), fg, g.get());
    goal->setState(g);
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_LE((planner.getTrajectory()->end().p() - Vec3(5, -2, 0)).norm(), 0.5);
}

TEST(LatticePlanner, EverySettingReachesThePriorSearches)
{
    // A value other than the default for every declared parameter; a parameter added without a
    // value here fails the test.
    const std::map<std::string, std::string> values{{"order", "3"},
                                                    {"tau", "0.25"},
                                                    {"u_max", "8"},
                                                    {"u_max_z", "6"},
                                                    {"u_samples", "2"},
                                                    {"rho", "7"},
                                                    {"epsilon", "2.5"},
                                                    {"v_max", "3"},
                                                    {"a_max", "5"},
                                                    {"j_max", "20"},
                                                    {"thrust_min", "1"},
                                                    {"thrust_max", "30"},
                                                    {"tilt_max", "60"},
                                                    {"body_rate_max", "4"},
                                                    {"yaw_rate_max", "2"},
                                                    {"yaw_samples", "2"},
                                                    {"goal_yaw_tolerance", "0.3"},
                                                    {"fov_half_angle", "40"},
                                                    {"fov_min_speed", "0.8"},
                                                    {"limit_norm", "0"},
                                                    {"goal_velocity_tolerance", "0.75"},
                                                    {"goal_acceleration_tolerance", "1.5"},
                                                    {"goal_position_norm", "0"},
                                                    {"hierarchical", "1"},
                                                    {"hierarchical_patience", "3"},
                                                    {"hierarchical_share", "0.5"},
                                                    {"anytime", "0"},
                                                    {"anytime_factor", "0.25"},
                                                    {"reuse_solution", "1"},
                                                    {"geodesic_bound", "1"},
                                                    {"held_yaw", "0"},
                                                    {"analytic_expansion", "0"},
                                                    {"max_expansions", "12345"},
                                                    {"max_states", "54321"},
                                                    {"collision_samples", "7"},
                                                    {"path_resolution", "0.02"},
                                                    {"threads", "7"}};
    // what the prior does not take: its order, its own input bounds, the flight limits and the
    // goal's yaw and the heading (a guide: its yaw is free at the goal)
    // (and max_expansions is its share, half of 12,345)
    const std::map<std::string, std::string> lowered{
        {"order", "2"},           {"hierarchical", "1"},   {"max_expansions", "6172"},
        {"thrust_min", "0"},      {"thrust_max", "inf"},   {"tilt_max", "inf"},
        {"body_rate_max", "inf"}, {"reuse_solution", "0"}, {"goal_yaw_tolerance", "inf"},
        {"fov_half_angle", "inf"}};
    auto space3 = std::make_shared<FlatStateSpace>(3, 3, FlatLimits{2.0, 2.0, 4.0});
    LatticePlanner planner(std::make_shared<ob::SpaceInformation>(space3));
    std::map<std::string, std::string> defaults;
    planner.params().getParams(defaults);
    for (const auto &[name, value] : defaults)
    {
        ASSERT_TRUE(values.count(name)) << "no test value for the parameter " << name;
        if (name != "order")  // (the space's)
        {
            EXPECT_NE(value, values.at(name)) << name << ": the test value is the default";
        }
        ASSERT_TRUE(planner.params().setParam(name, values.at(name))) << name;
    }
    std::map<std::string, std::string> params;
    planner.params().getParams(params);
    auto space2 = std::make_shared<FlatStateSpace>(3, 2, FlatLimits{2.0, 2.0, 4.0});
    LatticePlanner lower(std::make_shared<ob::SpaceInformation>(space2));
    lower.setSettings(flatlattice::lowerOrderSettings(planner.settings()));
    std::map<std::string, std::string> lowerParams;
    lower.params().getParams(lowerParams);
    for (const auto &[name, value] : params)
    {
        if (name == "u_max" || name == "u_max_z")
            continue;  // the lower order's defaults (its input is another derivative)
        EXPECT_EQ(lowerParams.at(name), lowered.count(name) ? lowered.at(name) : value) << name;
    }
    EXPECT_FALSE(lower.settings().uMax.has_value());
    // a prior returns its first plan, whether or not the planner goes on improving its own
    flatlattice::LatticePlannerSettings improving = planner.settings();
    improving.anytime = true;
    EXPECT_FALSE(flatlattice::lowerOrderSettings(improving).anytime);
    // the chain ends at velocity control
    EXPECT_FALSE(flatlattice::lowerOrderSettings(lower.settings()).hierarchical);
    EXPECT_THROW(flatlattice::lowerOrderSettings(flatlattice::lowerOrderSettings(lower.settings())), ompl::Exception);
}

TEST(LatticePlanner, PriorsUseTheirShareOfTheBudgetOnly)
{
    // The pillar problem at jerk: its order-2 prior needs more than 5 expansions. With a share of
    // 5 of 1,000 expansions the chain is abandoned and the search is the plain one, exactly.
    const auto plain = jerkPillarPlanner();
    plain->setMaxExpansions(100000);
    plain->setup();
    ASSERT_EQ(plain->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);

    const auto guided = jerkPillarPlanner();
    guided->setMaxExpansions(100000);
    guided->setHierarchical(true);
    guided->setup();
    ASSERT_EQ(guided->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    ASSERT_GT(guided->priorExpansions(), 5u);  // (the premise)
    ASSERT_LE(guided->priorExpansions(), 10000u);

    const auto starved = jerkPillarPlanner();
    starved->setMaxExpansions(100000);
    starved->setHierarchical(true);
    starved->setHierarchicalShare(5e-5);  // 5 expansions for the order-2 prior, 1 for its own
    starved->setup();
    ASSERT_EQ(starved->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_LE(starved->priorExpansions(), 6u);
    EXPECT_EQ(starved->expansions(), plain->expansions());
    EXPECT_EQ(starved->getTrajectory()->cost(10.0), plain->getTrajectory()->cost(10.0));

    EXPECT_THROW(starved->setHierarchicalShare(0.0), ompl::Exception);
    EXPECT_THROW(starved->setHierarchicalShare(1.5), ompl::Exception);
    EXPECT_FALSE(starved->params().setParam("hierarchical_share", "2"));
}

// The anytime search against Dijkstra on random disc problems with goal balls: its solutions come
// cheaper each time, through OMPL's intermediate-solution callback and the "best cost" property,
// and the last one, proven at epsilon 1, has Dijkstra's cost.
TEST(LatticePlanner, AnytimeSolutionsImproveToTheDijkstraCost)
{
    flatlattice::test::Random rng(11);
    int compared = 0, improved = 0, cheaper = 0;
    for (int trial = 0; trial < 12; ++trial)
    {
        const unsigned int order = 1 + trial % 3;
        auto space = discSpace(order);
        const Obstacles obstacles = randomDiscs(rng);
        const Vec3 goal(rng.uniform(-3.5, 3.5), rng.uniform(-3.5, 3.5), 0.0);
        if (!obstacles.free(goal))
            continue;
        auto plan = [&](bool anytime, std::vector<double> *reported, bool shots = false)
        {
            const auto [si, pdef] = discProblem(space, obstacles, goal, 0.4);
            LatticePlanner planner(si);
            planner.setTau(0.5);
            planner.setUMax(1.0);
            planner.setEpsilon(anytime ? 6.0 : 0.0);
            planner.setAnytime(anytime);
            planner.setAnalyticExpansion(shots);
            planner.setMaxExpansions(300000);
            planner.setProblemDefinition(pdef);
            if (reported != nullptr)
                pdef->setIntermediateSolutionCallback(
                    [&](const ob::Planner *p, const std::vector<const ob::State *> &states, const ob::Cost c)
                    {
                        EXPECT_EQ(p, &planner);
                        EXPECT_FALSE(states.empty());
                        reported->push_back(c.value());
                        EXPECT_EQ(std::stod(planner.getPlannerProgressProperties().at("best cost REAL")()), c.value());
                    });
            planner.setup();
            const auto status = planner.solve(neverTerminate());
            return status == ob::PlannerStatus::EXACT_SOLUTION ? planner.getTrajectory()->cost(planner.getRho()) : -1.0;
        };
        const double dijkstra = plan(false, nullptr);
        if (dijkstra < 0.0)
            continue;
        std::vector<double> reported;
        const double anytime = plan(true, &reported);
        ++compared;
        ASSERT_FALSE(reported.empty());
        for (std::size_t i = 1; i < reported.size(); ++i)
            EXPECT_LT(reported[i], reported[i - 1]) << "trial " << trial;
        improved += reported.size() > 1 ? 1 : 0;
        EXPECT_EQ(anytime, reported.back());
        EXPECT_NEAR(anytime, dijkstra, 1e-9 * dijkstra) << "order " << order << " trial " << trial;
        // with analytic expansion the solutions improve too, and end no dearer than the lattice's
        // optimum (cheaper where a shot is)
        std::vector<double> withShots;
        const double shot = plan(true, &withShots, true);
        ASSERT_FALSE(withShots.empty());
        for (std::size_t i = 1; i < withShots.size(); ++i)
            EXPECT_LT(withShots[i], withShots[i - 1]) << "trial " << trial;
        EXPECT_EQ(shot, withShots.back());
        EXPECT_LE(shot, dijkstra * (1 + 1e-9)) << "order " << order << " trial " << trial;
        cheaper += shot < dijkstra * (1 - 1e-9) ? 1 : 0;
    }
    EXPECT_GE(compared, 8);
    EXPECT_GE(improved, 2);  // (the first solution is not always the optimum: the test has teeth)
    EXPECT_GE(cheaper, 2);   // (and shots do find cheaper plans)
}

// Analytic expansion: inflated searches over random discs at orders 1-4, goals as balls and boxes,
// some with a velocity tolerance (the planner's, or a FlatGoalRegion's own). Each plan passes the
// independent checks (collisions and limits at 1 ms, continuity, the goal) and holds its inputs
// within u_max; many end with a shot, an input off the lattice's grid, those towards a region's
// velocity tolerance too; the same searches without shots expand more states in all.
TEST(LatticePlanner, AnalyticExpansionEndsPlansSoundlyInTheGoal)
{
    flatlattice::test::Random rng(21);
    int solved = 0, shot = 0, regionShots = 0;
    unsigned long long withShots = 0, without = 0;
    for (int trial = 0; trial < 40; ++trial)
    {
        const unsigned int order = 1 + static_cast<unsigned int>(trial % 4);
        auto space = discSpace(order);
        const Obstacles obstacles = randomDiscs(rng);
        const Vec3 goal(rng.uniform(-3.5, 3.5), rng.uniform(-3.5, 3.5), 0.0);
        const double tolerance = rng.uniform(0.2, 0.6);
        const bool perAxis = trial % 3 == 1;
        const double velocityTolerance = order >= 2 && trial % 5 == 2 ? 0.3 : std::numeric_limits<double>::infinity();
        const bool region = order >= 2 && trial % 5 == 4;  // the tolerance the region's own
        if (!obstacles.free(goal))
            continue;
        auto plan = [&](bool shots, std::optional<flatlattice::Trajectory> &out)
        {
            const auto [si, pdef] = discProblem(space, obstacles, goal, tolerance);
            if (region)
            {
                FlatState g;
                g.p() = goal;
                pdef->setGoal(std::make_shared<flatlattice::FlatGoalRegion>(si, g, tolerance, 0.3));
            }
            LatticePlanner planner(si);
            planner.setTau(0.5);
            planner.setUMax(1.0);
            planner.setEpsilon(3.0);
            planner.setAnytime(false);
            planner.setGoalPositionNorm(perAxis ? 0 : 2);
            planner.setGoalVelocityTolerance(velocityTolerance);
            planner.setAnalyticExpansion(shots);
            planner.setMaxExpansions(100000);
            planner.setProblemDefinition(pdef);
            planner.setup();
            if (planner.solve(neverTerminate()) != ob::PlannerStatus::EXACT_SOLUTION)
                return planner.expansions();
            out = *planner.getTrajectory();
            if (shots)
            {
                const flatlattice::Trajectory &t = *out;
                SCOPED_TRACE("order " + std::to_string(order) + " trial " + std::to_string(trial));
                // the ball's test is the Euclidean one: a box's corner lies sqrt(2) of its half-width out
                expectSound(t, obstacles, planner, goal, perAxis ? tolerance * std::sqrt(2.0) : tolerance);
                const Vec3 off = t.end().p() - goal;
                EXPECT_LE(perAxis ? off.cwiseAbs().maxCoeff() : off.norm(), tolerance);
                if (order >= 2 && (region || !std::isinf(velocityTolerance)))
                {
                    EXPECT_LE(t.end().v().norm(), region ? 0.3 : velocityTolerance);
                }
                // the limits' exact extrema (the Euclidean norm), and the inputs within u_max
                const double bound[4] = {0.0, kDiscLimits.velocity, kDiscLimits.acceleration, kDiscLimits.jerk};
                for (const auto &p : t.primitives())
                {
                    EXPECT_LE(p.input().cwiseAbs().maxCoeff(), 1.0 * (1 + 1e-12));
                    for (unsigned int m = 1; m <= std::min(order, 3u); ++m)
                        EXPECT_LE(p.maxNorm(m), bound[m] * (1 + 1e-9)) << "derivative " << m;
                }
                EXPECT_TRUE(pdef->getSolutionPath()->check());
            }
            return planner.expansions();
        };
        std::optional<flatlattice::Trajectory> a, b;
        const unsigned long long e1 = plan(true, a);
        const unsigned long long e0 = plan(false, b);
        if (!a)
            continue;
        ++solved;
        withShots += e1;
        without += e0;
        // on the grid, an input is a multiple of u_max / u_samples (1 here)
        const Vec3 &last = a->primitives().back().input();
        if ((last - last.array().round().matrix()).cwiseAbs().maxCoeff() > 1e-9)
        {
            ++shot;
            regionShots += region ? 1 : 0;
        }
    }
    std::printf("%d of %d plans end with a shot; %llu expansions with shots, %llu without\n", shot, solved, withShots,
                without);
    EXPECT_GE(solved, 25);
    EXPECT_GE(shot, solved / 2);
    EXPECT_GE(regionShots, 3);
    EXPECT_LT(withShots, without);
}

// A search stopped (by max_expansions) while a shot waits in the open list, not yet the cheapest
// entry, returns that shot as its exact solution rather than the closest state as an approximate
// one, anytime or not; the plan passes the independent checks.
TEST(LatticePlanner, AStoppedSearchReturnsTheShotItHolds)
{
    flatlattice::test::Random rng(23);
    int adopted[2] = {0, 0};
    for (int trial = 0; trial < 30; ++trial)
    {
        const unsigned int order = 2 + static_cast<unsigned int>(trial % 2);
        auto space = discSpace(order);
        const Obstacles obstacles = randomDiscs(rng);
        const Vec3 goal(rng.uniform(-3.5, 3.5), rng.uniform(-3.5, 3.5), 0.0);
        if (!obstacles.free(goal))
            continue;
        for (const bool anytime : {false, true})
            for (unsigned int cap = 1; cap <= 6; ++cap)
            {
                const auto [si, pdef] = discProblem(space, obstacles, goal, 0.4);
                LatticePlanner planner(si);
                planner.setTau(0.5);
                planner.setUMax(1.0);
                planner.setEpsilon(4.0);
                planner.setAnytime(anytime);
                planner.setMaxExpansions(cap);
                planner.setProblemDefinition(pdef);
                // the expansions at each anytime solution: a goal state taken from the open list
                // comes before the cap is reached, the shot a stopped search holds at the cap
                std::vector<unsigned long long> at;
                pdef->setIntermediateSolutionCallback([&](const ob::Planner *, const std::vector<const ob::State *> &,
                                                          const ob::Cost &) { at.push_back(planner.expansions()); });
                planner.setup();
                const ob::PlannerStatus status = planner.solve(neverTerminate());
                // (a search that is not anytime returns a goal state it takes at once, below the cap)
                const bool stoppedWithIt = anytime ? !at.empty() && at.back() == cap : planner.expansions() == cap;
                if (status != ob::PlannerStatus::EXACT_SOLUTION || !stoppedWithIt)
                    continue;
                ASSERT_GT(planner.analyticPieces(), 0u) << "trial " << trial << " cap " << cap;
                SCOPED_TRACE("trial " + std::to_string(trial) + " cap " + std::to_string(cap));
                expectSound(*planner.getTrajectory(), obstacles, planner, goal, 0.4);
                EXPECT_TRUE(pdef->getSolutionPath()->check());
                EXPECT_FALSE(pdef->hasApproximateSolution());
                ++adopted[anytime ? 1 : 0];
            }
    }
    std::printf("stopped searches that returned their shot: %d, anytime %d\n", adopted[0], adopted[1]);
    EXPECT_GE(adopted[0], 5);
    EXPECT_GE(adopted[1], 5);
}

// With every search setting left at its default (anytime from epsilon 5), the jerk pillar problem
// gets a first solution after fewer expansions than the paper's A* at epsilon 1 needs, and solve()
// returns a plan no dearer than that search's optimum (its cost without analytic expansion).
TEST(LatticePlanner, DefaultsGiveAFirstSolutionSoonAndEndNoDearerThanTheOptimum)
{
    const flatlattice::LatticePlannerSettings defaults;
    EXPECT_TRUE(defaults.anytime);
    EXPECT_EQ(defaults.epsilon, 5.0);
    const auto reference = jerkPillarPlanner();  // epsilon 1, anytime off
    reference->setup();
    ASSERT_EQ(reference->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    const double optimum = reference->getTrajectory()->cost(reference->getRho());

    const auto planner = jerkPillarPlanner();
    planner->setEpsilon(defaults.epsilon);
    planner->setAnytime(defaults.anytime);
    std::vector<std::pair<double, unsigned long long>> solutions;  // cost, expansions
    planner->getProblemDefinition()->setIntermediateSolutionCallback(
        [&](const ob::Planner *, const std::vector<const ob::State *> &, const ob::Cost c)
        { solutions.emplace_back(c.value(), planner->expansions()); });
    planner->setup();
    ASSERT_EQ(planner->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    ASSERT_FALSE(solutions.empty());
    std::printf("first solution after %llu expansions (cost %g); the optimum %g after %llu; epsilon 1: %llu\n",
                solutions.front().second, solutions.front().first, solutions.back().first, planner->expansions(),
                reference->expansions());
    EXPECT_LT(solutions.front().second, reference->expansions() / 2);
    // (analytic expansion, on by default, finds a plan cheaper than the lattice's optimum here)
    EXPECT_LE(planner->getTrajectory()->cost(planner->getRho()), optimum * (1 + 1e-9));
    EXPECT_EQ(solutions.back().first, planner->getTrajectory()->cost(planner->getRho()));
    // without it, the lattice's optimum
    const auto lattice = jerkPillarPlanner();
    lattice->setEpsilon(defaults.epsilon);
    lattice->setAnytime(defaults.anytime);
    lattice->setAnalyticExpansion(false);
    lattice->setup();
    ASSERT_EQ(lattice->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_NEAR(lattice->getTrajectory()->cost(lattice->getRho()), optimum, 1e-9 * optimum);
}

// Stopped between improvements, the anytime search returns its best solution as exact, and a
// second solve() goes on to the optimum.
TEST(LatticePlanner, AnytimeStopsWithItsBestAndResumes)
{
    const auto reference = jerkPillarPlanner();  // epsilon 1: the lattice optimum (Dijkstra's cost)
    reference->setup();
    ASSERT_EQ(reference->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    const double optimum = reference->getTrajectory()->cost(reference->getRho());

    const auto planner = jerkPillarPlanner();
    planner->setEpsilon(8.0);
    planner->setAnytime(true);
    planner->setup();
    std::vector<double> costs;
    planner->getProblemDefinition()->setIntermediateSolutionCallback(
        [&](const ob::Planner *, const std::vector<const ob::State *> &, const ob::Cost c)
        { costs.push_back(c.value()); });
    unsigned int solves = 0;
    do
    {
        int polls = 0;
        const auto status = planner->solve(ob::PlannerTerminationCondition([&] { return ++polls > 3000; }));
        if (!costs.empty())
        {
            EXPECT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION);
        }
        ++solves;
    } while ((costs.empty() || costs.back() > optimum * (1 + 1e-9)) && solves < 10000);
    EXPECT_GT(solves, 3u);
    EXPECT_GE(costs.size(), 2u);
    EXPECT_NEAR(costs.back(), optimum, 1e-9 * optimum);
    EXPECT_THROW(planner->setAnytimeFactor(1.0), ompl::Exception);
    EXPECT_THROW(planner->setAnytimeFactor(0.0), ompl::Exception);
    EXPECT_FALSE(planner->params().setParam("anytime_factor", "-0.5"));
}

namespace
{
    /// An app's own propagator for a 2-D RealVectorStateSpace: x += scale u dt per step.
    class EulerPropagator : public oc::StatePropagator
    {
    public:
        EulerPropagator(const oc::SpaceInformationPtr &si, double scale) : oc::StatePropagator(si), scale_(scale) {}
        void propagate(const ob::State *state, const oc::Control *control, double duration,
                       ob::State *result) const override
        {
            const double *u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
            const auto *from = state->as<ob::RealVectorStateSpace::StateType>();
            auto *to = result->as<ob::RealVectorStateSpace::StateType>();
            for (int a = 0; a < 2; ++a)
                to->values[a] = from->values[a] + scale_ * u[a] * duration;
        }

    private:
        double scale_;
    };

    /// The app: a 2-D RealVectorStateSpace, its propagator, step 0.1 s, controls in [-1, 1]^2, 1 to
    /// 20 steps, and a wall at x in [1.95, 2.05] with an opening whose edges lie on lattice rows.
    using SeenStates = std::set<std::pair<double, double>>;
    std::shared_ptr<oc::SimpleSetup> controlApp(double propagatorScale, std::shared_ptr<SeenStates> seen = nullptr)
    {
        auto space = std::make_shared<ob::RealVectorStateSpace>(2);
        space->setBounds(0.0, 4.0);
        auto controls = std::make_shared<oc::RealVectorControlSpace>(space, 2);
        ob::RealVectorBounds controlBounds(2);
        controlBounds.setLow(-1.0);
        controlBounds.setHigh(1.0);
        controls->setBounds(controlBounds);
        auto ss = std::make_shared<oc::SimpleSetup>(controls);
        auto si = ss->getSpaceInformation();
        si->setPropagationStepSize(0.1);
        si->setMinMaxControlDuration(1, 20);
        ss->setStatePropagator(std::make_shared<EulerPropagator>(si, propagatorScale));
        // the opening's edges at 0.3 + 0.5 k as the lattice computes them, the app's states drift
        // from those by rounding
        const double low = 0.3 + 0.5 + 0.5 + 0.5, high = low + 0.5 + 0.5;
        ss->setStateValidityChecker(
            [low, high, seen](const ob::State *s)
            {
                const double *x = s->as<ob::RealVectorStateSpace::StateType>()->values;
                if (seen)
                    seen->insert({x[0], x[1]});
                return !(x[0] >= 1.95 && x[0] <= 2.05 && (x[1] < low || x[1] > high));
            });
        ob::ScopedState<> start(space), goal(space);
        start[0] = 0.3;
        start[1] = 0.3;
        goal[0] = 3.8;
        goal[1] = 0.3;
        ss->setStartAndGoalStates(start, goal, 0.2);
        auto planner = std::make_shared<LatticePlanner>(si);
        planner->params().setParam("tau", "0.5");
        planner->params().setParam("u_max", "1");
        ss->setPlanner(planner);
        return ss;
    }
}  // namespace

TEST(LatticePlanner, AControlAppsPropagatorChecksTheReturnedControls)
{
    // the lattice's integrator chain, rounded differently: the returned controls pass check()
    // with the app's propagator (each primitive is checked by it)
    auto ss = controlApp(1.0);
    ss->setup();
    ASSERT_EQ(ss->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_TRUE(ss->getSolutionPath().check());
    EXPECT_GE(ss->getSolutionPath().getControlCount(), 7u);

    // every state check() asks about was validated while planning, bit for bit; with sampled
    // lattice states (collision_samples) some that check() sees were never asked about
    auto missedByCheck = [](const std::string &samples)
    {
        auto seen = std::make_shared<SeenStates>();
        auto app = controlApp(1.0, seen);
        if (!samples.empty())
            app->getPlanner()->params().setParam("collision_samples", samples);
        app->setup();
        EXPECT_EQ(app->solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
        const SeenStates planned = *seen;
        seen->clear();
        EXPECT_TRUE(app->getSolutionPath().check());
        std::size_t missed = 0;
        for (const auto &state : *seen)
            missed += planned.count(state) == 0 ? 1 : 0;
        return missed;
    };
    EXPECT_EQ(missedByCheck(""), 0u);
    EXPECT_GT(missedByCheck("5"), 0u);

    // a propagator that is not the lattice's (twice the speed) is refused at setup, named
    auto wrong = controlApp(2.0);
    try
    {
        wrong->setup();
        ADD_FAILURE() << "setup() accepted a propagator that doubles the inputs";
    }
    catch (const ompl::Exception &e)
    {
        EXPECT_NE(std::string(e.what()).find("state propagator"), std::string::npos) << e.what();
    }
}

// OMPL's convention for an optimizing planner, on control paths: the anytime search stops at the
// first solution that satisfies the problem's objective (a ControlEffortObjective, which either
// OMPL measures on a control path), and goes on while none does.
TEST(LatticePlanner, AnytimeStopsOnceAControlPathSatisfiesTheObjective)
{
    auto space = std::make_shared<FlatStateSpace>(2, 3, FlatLimits{3.0, 4.0, 30.0});
    space->setPositionBounds(Vec3(-1, -3, 0), Vec3(7, 3, 0));
    const auto csi = flatlattice::makeFlatControlSpaceInformation(space, 10.0, 10.0, 0.1, 1, 3);
    csi->setStateValidityChecker([space](const ob::State *st) { return kPillar.free(space->getPosition(st)); });
    csi->setup();
    auto run = [&](double threshold)
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(csi);
        setStartGoal(csi, pdef, Vec3::Zero(), Vec3(6, 0, 0), 0.5);
        if (threshold > 0.0)
        {
            auto objective = std::make_shared<flatlattice::ControlEffortObjective>(csi, 20.0);
            objective->setCostThreshold(ob::Cost(threshold));
            pdef->setOptimizationObjective(objective);
        }
        std::vector<double> costs;
        pdef->setIntermediateSolutionCallback([&](const ob::Planner *, const std::vector<const ob::State *> &,
                                                  const ob::Cost c) { costs.push_back(c.value()); });
        LatticePlanner planner(csi);
        planner.setTau(0.3);
        planner.setUMax(10.0);
        planner.setUSamples(2);
        planner.setRho(20.0);
        planner.setEpsilon(8.0);
        planner.setAnytime(true);
        planner.setProblemDefinition(pdef);
        planner.setup();
        EXPECT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
        // OMPL 2.0 costs a solution with the objective: the lattice's cost of it
        if (flatlattice::detail::solutionCostIsComputed && threshold > 0.0)
        {
            EXPECT_NEAR(pdef->getSolutions().front().cost_.value(), planner.getTrajectory()->cost(20.0),
                        1e-9 * planner.getTrajectory()->cost(20.0));
        }
        return costs;
    };
    const std::vector<double> all = run(0.0);
    ASSERT_GE(all.size(), 2u);
    const std::vector<double> first = run(all.front() * (1 + 1e-9));
    ASSERT_EQ(first.size(), 1u);
    EXPECT_EQ(first.front(), all.front());
    EXPECT_EQ(run(all.back() * (1 - 1e-6)), all);  // below the optimum: never satisfied
}

// reuse_solution: a new start on the last solution is answered by its rest, at the cost a fresh
// search finds at epsilon 1; a validity checker that now refuses part of the rest makes it search
TEST(LatticePlanner, ReuseSolutionAnswersAStartOnTheLastSolutionWithItsRest)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const auto shared = jerkPillarPlanner();  // epsilon 1, anytime off
    LatticePlanner &planner = *shared;
    const ob::SpaceInformationPtr si = planner.getSpaceInformation();
    const ob::ProblemDefinitionPtr pdef = planner.getProblemDefinition();
    const auto space = std::dynamic_pointer_cast<FlatStateSpace>(si->getStateSpace());
    auto configure = [&](LatticePlanner &p) { p.setSettings(planner.settings()); };
    planner.setReuseSolution(true);
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_FALSE(planner.lastSolutionReused());
    const flatlattice::Trajectory first = *planner.getTrajectory();
    ASSERT_GT(first.size(), 4u);

    // a fresh planner from a state of the solution: the optimum from there
    auto freshCost = [&](const FlatState &from)
    {
        auto p2 = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> s(space), g(space);
        flatlattice::writeFlatState(space.get(), from, s.get());
        FlatState goal;
        goal.p() = Vec3(6, 0, 0);
        flatlattice::writeFlatState(space.get(), goal, g.get());
        p2->addStartState(s);
        p2->setGoalState(g, 0.5);
        LatticePlanner fresh(si);
        configure(fresh);
        fresh.setReuseSolution(false);
        fresh.setProblemDefinition(p2);
        EXPECT_EQ(fresh.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
        return fresh.getTrajectory()->cost(fresh.getRho());
    };
    auto restart = [&](const FlatState &from)
    {
        ob::ScopedState<> s(space);
        flatlattice::writeFlatState(space.get(), from, s.get());
        pdef->clearStartStates();
        pdef->addStartState(s);
    };
    const std::size_t k = first.size() / 2;
    const FlatState node = first.primitives()[k].start();
    restart(node);
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_TRUE(planner.lastSolutionReused());
    EXPECT_EQ(planner.expansions(), 0u);
    const flatlattice::Trajectory rest = *planner.getTrajectory();
    ASSERT_EQ(rest.size(), first.size() - k);
    for (std::size_t i = 0; i < rest.size(); ++i)
        EXPECT_EQ(rest.primitives()[i].input(), first.primitives()[k + i].input());
    EXPECT_TRUE(rest.start().equalTo(node, 3));
    EXPECT_NEAR(rest.cost(planner.getRho()), freshCost(node), 1e-9 * rest.cost(planner.getRho()));
    expectSound(rest, kPillar, planner, Vec3(6, 0, 0), 0.5);
    ASSERT_EQ(pdef->getSolutionCount(), 1u);
    EXPECT_TRUE(pdef->getSolutionPath()->check());

    // the checker now refuses a disc on the rest of the solution: a search, around it
    const FlatState later = rest.primitives()[1].start();
    const Vec3 blocked = rest.evaluate(0.5 * (rest.startTime(1) + rest.duration())).p();
    const Obstacles more{{kPillar.balls[0], {blocked, 0.3}}};
    si->setStateValidityChecker([space, more](const ob::State *st) { return more.free(space->getPosition(st)); });
    si->setup();
    restart(later);
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_FALSE(planner.lastSolutionReused());
    EXPECT_GT(planner.expansions(), 0u);
    expectSound(*planner.getTrajectory(), more, planner, Vec3(6, 0, 0), 0.5);

    // a start that is no state of the solution: a search
    FlatState off = planner.getTrajectory()->primitives()[1].start();
    off.p().y() += 0.05;
    restart(off);
    ASSERT_EQ(planner.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_FALSE(planner.lastSolutionReused());
    EXPECT_GT(planner.expansions(), 0u);

    // off (the default): always a search
    LatticePlanner plain(si);
    EXPECT_FALSE(plain.isReuseSolution());
    configure(plain);
    plain.setReuseSolution(false);
    plain.setProblemDefinition(pdef);
    ASSERT_EQ(plain.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    const FlatState again = plain.getTrajectory()->primitives()[2].start();
    restart(again);
    ASSERT_EQ(plain.solve(neverTerminate()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_FALSE(plain.lastSolutionReused());
    EXPECT_GT(plain.expansions(), 0u);
}
