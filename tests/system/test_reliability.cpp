// The reliability guarantees of doc/reliability.md, each as a test: no unsafe trajectory in
// certified mode (against the brute-force oracle), bounded states, no heap growth over solve/clear
// cycles, bitwise determinism, two planners sharing one checker on two threads, and a search whose
// checks run ahead on other threads returning what one thread returns.
#include "FlightAudit.h"
#include "MotionMetrics.h"
#include "flatlattice/collision/EllipsoidValidityChecker.h"
#include "flatlattice/collision/PointCloudObstacles.h"
#include "flatlattice/io/Scene.h"
#include "flatlattice/io/TrajectoryIO.h"
#include "flatlattice/planner/LatticePlanner.h"

#include "RandomQueries.h"
#include "TestUtil.h"
#include "YawAudit.h"

#include <gtest/gtest.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <malloc.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace ob = ompl::base;
using flatlattice::DenseMotionOracle;
using flatlattice::LatticePlanner;
using flatlattice::PointCloudObstacles;
using flatlattice::PrimitiveCheck;
using flatlattice::bench::RandomQuery;

#if defined(__SANITIZE_ADDRESS__)
#define FLATLATTICE_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FLATLATTICE_ASAN 1
#endif
#endif

namespace
{
    /// Bytes malloc has handed out: the arena's and the large blocks it maps on its own (unused
    /// under AddressSanitizer, whose allocator replaces malloc's).
    [[maybe_unused]] std::size_t heapInUse()
    {
        const struct mallinfo2 m = mallinfo2();
        return m.uordblks + m.hblkhd;
    }

    struct Quiet
    {
        Quiet() { ompl::msg::setLogLevel(ompl::msg::LOG_ERROR); }
    };

    /// A small problem for the cycle, determinism and thread tests: a forest query at jerk control.
    struct Problem
    {
        RandomQuery query = flatlattice::bench::randomForestQuery(3);  // seed 3: jerk (order 3)
        std::shared_ptr<const PointCloudObstacles> cloud = std::make_shared<PointCloudObstacles>(query.points);
        ob::SpaceInformationPtr si;
        Problem()
        {
            auto space = std::make_shared<flatlattice::FlatStateSpace>(3, query.order, query.limits);
            space->setPositionBounds(query.low, query.high);
            si = std::make_shared<ob::SpaceInformation>(space);
            si->setStateValidityChecker(std::make_shared<flatlattice::EllipsoidValidityChecker>(si, query.body, cloud));
            si->setup();
        }
        std::shared_ptr<LatticePlanner> planner(bool hierarchical) const
        {
            auto p = std::make_shared<LatticePlanner>(si);
            p->setTau(query.tau);
            p->setUMax(query.uMax);
            p->setRho(query.rho);
            p->setEpsilon(query.epsilon);
            p->setHierarchical(hierarchical);
            p->setMaxExpansions(50000);
            flatlattice::FlatState goal;
            goal.p() = query.goal;
            p->setProblemDefinition(flatlattice::makeProblemDefinition(si, query.start, goal, query.tolerance));
            p->setup();
            return p;
        }
        std::string solve(LatticePlanner &p) const
        {
            const auto status = p.solve(ob::plannerNonTerminatingCondition());
            EXPECT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION);
            return p.getTrajectory() ? flatlattice::trajectoryToJson(*p.getTrajectory()) : std::string();
        }
    };
}  // namespace

TEST(Reliability, CertifiedTrajectoriesAreCollisionFreeAndWithinLimitsUnderTheDenseOracle)
{
    Quiet quiet;
    // a fixed-seed subset of the 1,000 queries flatlattice-reliability runs (doc/reliability.md)
    int solved = 0, queries = 0;
    for (unsigned int i = 0; i < 24; ++i)
    {
        const RandomQuery q = flatlattice::bench::reliabilityQuery(i);
        auto cloud = std::make_shared<PointCloudObstacles>(q.points);
        const auto result = flatlattice::bench::planQuery(q, cloud, PrimitiveCheck::Certified, 30000);
        ++queries;
        if (result.status != ob::PlannerStatus::EXACT_SOLUTION)
            continue;
        ++solved;
        ASSERT_TRUE(result.trajectory);
        const DenseMotionOracle oracle(q.body, cloud, nullptr);
        const auto m = flatlattice::measureMotion(*result.trajectory, oracle, q.limits,
                                                  flatlattice::LimitNorm::Infinity, q.low, q.high);
        EXPECT_TRUE(m.collisionFree) << q.kind << " query " << i << ": contact at "
                                     << oracle.firstContact(*result.trajectory) << " s";
        EXPECT_TRUE(m.limitsRespected) << q.kind << " query " << i;
        EXPECT_LE((result.trajectory->end().p() - q.goal).norm(), q.tolerance + 1e-9);
    }
    RecordProperty("queries", queries);
    RecordProperty("solved", solved);
    EXPECT_GE(solved, queries / 2) << "too few solutions to test anything";
}

// Issue 22's dense oracle of the flight limits on a fixed-seed subset of flatlattice-reliability's
// flight set: with a real quadrotor's thrust, tilt and body-rate limits (withFlightLimits), every
// plan's thrust, tilt and roll/pitch rate recomputed every millisecond from its derivatives stay
// within them, its body touches nothing, and the limits bind (some plans change).
TEST(Reliability, FlightLimitsHoldUnderTheDenseOracle)
{
    Quiet quiet;
    int solved = 0, changed = 0;
    for (unsigned int i = 0; i < 24; ++i)
    {
        const RandomQuery plain = flatlattice::bench::reliabilityQuery(i);
        const RandomQuery q = flatlattice::bench::withFlightLimits(plain);
        auto cloud = std::make_shared<PointCloudObstacles>(q.points);
        const auto without = flatlattice::bench::planQuery(plain, cloud, PrimitiveCheck::Certified, 30000);
        const auto result = flatlattice::bench::planQuery(q, cloud, PrimitiveCheck::Certified, 30000);
        if (result.status != ob::PlannerStatus::EXACT_SOLUTION)
        {
            changed += without.status == ob::PlannerStatus::EXACT_SOLUTION;
            continue;
        }
        ++solved;
        ASSERT_TRUE(result.trajectory);
        const flatlattice::SampledFlight f = flatlattice::sampleFlight(*result.trajectory);
        EXPECT_GE(f.minThrust, q.thrustMin * (1 - 1e-9)) << q.kind << " query " << i;
        EXPECT_LE(f.maxThrust, q.thrustMax * (1 + 1e-9)) << q.kind << " query " << i;
        EXPECT_LE(f.maxTiltDeg, q.tiltMaxDeg * (1 + 1e-9)) << q.kind << " query " << i;
        EXPECT_LE(f.maxBodyRate, q.bodyRateMax * (1 + 1e-9)) << q.kind << " query " << i;
        const DenseMotionOracle oracle(q.body, cloud, nullptr);
        EXPECT_TRUE(oracle.collisionFree(*result.trajectory)) << q.kind << " query " << i;
        if (without.trajectory && result.trajectory->cost(q.rho) > without.trajectory->cost(q.rho) * (1 + 1e-9))
            ++changed;
    }
    RecordProperty("solved", solved);
    RecordProperty("changed", changed);
    EXPECT_GE(solved, 12) << "too few solutions to test anything";
    EXPECT_GE(changed, 4) << "the limits hardly bind";
}

// Issue 24's flights on a fixed-seed subset of flatlattice-reliability's fly set: the reliability
// queries flown by the flight loop with sensor ranges of 2 to 5 m, each flight audited against the
// whole scene and a replay of its scans (FlightAudit.h); most reach the goal.
TEST(Reliability, FlightsThroughRevealedMapsKeepEveryPromise)
{
    Quiet quiet;
    unsigned int reached = 0;
    for (unsigned int i = 0; i < 6; ++i)
    {
        const RandomQuery q = flatlattice::bench::reliabilityQuery(i);
        const flatlattice::Scene scene = flatlattice::bench::sceneOf(q, q.kind + " query " + std::to_string(i));
        const flatlattice::FlightLoopSettings settings = flatlattice::bench::reliabilityFlightSettings(i);
        const flatlattice::FlightResult r = flatlattice::flyScene(scene, settings);
        reached += r.status == flatlattice::FlightStatus::Reached ? 1 : 0;
        const auto audit = flatlattice::bench::auditFlight(scene, settings, r);
        EXPECT_TRUE(audit.ok()) << scene.path << ": " << audit.problem;
    }
    EXPECT_GE(reached, 5u);
}

// The yaw set's first flights (flatlattice-reliability fly-yaw): the quadrotor frame with the yaw
// planned, goal yaws, the heading constraint and the flight limits, flown through the revealed
// clouds; every flight keeps every promise (the yaw's included), and some turn through +-pi, where
// an OMPL start state's yaw is wrapped and the flown one is not.
TEST(Reliability, FlightsWithTheYawKeepEveryPromise)
{
    Quiet quiet;
    unsigned int reached = 0, throughHalfTurn = 0;
#ifdef FLATLATTICE_ASAN
    // under AddressSanitizer (a clang build, whose rounding differs) one flight, audited for its
    // promises and memory; the counts below are the gcc build's to check (the eight take more than
    // 900 s here, and this one, through +-pi in the gcc build, does not reach the goal in the
    // clang one)
    const std::vector<unsigned int> flights{2};
#else
    const std::vector<unsigned int> flights{0, 1, 2, 3, 4, 5, 6, 7};  // 2 and 7 turn through +-pi
#endif
    for (const unsigned int i : flights)
    {
        const flatlattice::Scene scene = flatlattice::bench::yawQuery(i).scene;
        const flatlattice::FlightLoopSettings settings = flatlattice::bench::reliabilityFlightSettings(i);
        const flatlattice::FlightResult r = flatlattice::flyScene(scene, settings);
        reached += r.status == flatlattice::FlightStatus::Reached ? 1 : 0;
        const auto audit = flatlattice::bench::auditFlight(scene, settings, r);
        EXPECT_TRUE(audit.ok()) << scene.path << ": " << audit.problem;
        // each plan starts at the flown yaw itself, not only modulo a turn
        for (const auto &[start, plan] : r.plans)
            EXPECT_NEAR(plan.start().yaw, r.executed.evaluate(start).yaw, 1e-9) << scene.path;
        bool through = false;
        for (const auto &sample : r.executed.sample(1e-2))
            through = through || std::abs(sample.state.yaw) > M_PI;
        throughHalfTurn += through ? 1 : 0;
    }
#ifndef FLATLATTICE_ASAN
    EXPECT_GE(reached, 7u);
    EXPECT_GE(throughHalfTurn, 1u);
#else
    (void)reached;
    (void)throughHalfTurn;
#endif
}

// The same queries with their clouds as OctoMaps of 0.1 m cells, revealed cube by cube (queries 2
// and 7 are left out for their time: 56 s, and 83 s without reaching the goal in 60 s of flight,
// in a Release build beside a CI run; the cells thicken the cloud's obstacles by up to a cell).
TEST(Reliability, FlightsThroughRevealedOctomapsKeepEveryPromise)
{
    Quiet quiet;
    unsigned int reached = 0;
    for (unsigned int i : {0u, 1u, 3u, 4u, 5u, 6u})
    {
        const RandomQuery q = flatlattice::bench::reliabilityQuery(i);
        const flatlattice::Scene scene =
            flatlattice::bench::octomapSceneOf(q, q.kind + " query " + std::to_string(i) + " as an OctoMap");
        ASSERT_GT(scene.obstacleEntries.at(0).cells.size(), 100u);
        const flatlattice::FlightLoopSettings settings = flatlattice::bench::reliabilityFlightSettings(i);
        const flatlattice::FlightResult r = flatlattice::flyScene(scene, settings);
        reached += r.status == flatlattice::FlightStatus::Reached ? 1 : 0;
        EXPECT_FALSE(r.revealedCells.empty()) << scene.path;
        const auto audit = flatlattice::bench::auditFlight(scene, settings, r);
        EXPECT_TRUE(audit.ok()) << scene.path << ": " << audit.problem;
    }
    EXPECT_GE(reached, 5u);
}

// The oracle itself: a hover has the hover thrust and no tilt; a constant horizontal acceleration a
// tilts atan(a / g) at thrust sqrt(a^2 + g^2); a jerk from hover turns at |j_xy| / g.
TEST(Reliability, TheFlightOracleMeasuresWhatItShould)
{
    const double g = flatlattice::kGravity;
    flatlattice::Trajectory hover(3, 3, flatlattice::FlatState{});
    hover.append(flatlattice::Vec3::Zero(), 1.0);
    const auto h = flatlattice::sampleFlight(hover);
    EXPECT_DOUBLE_EQ(h.minThrust, g);
    EXPECT_DOUBLE_EQ(h.maxThrust, g);
    EXPECT_EQ(h.maxTiltDeg, 0.0);
    EXPECT_EQ(h.maxBodyRate, 0.0);
    flatlattice::Trajectory accelerate(3, 2, flatlattice::FlatState{});
    accelerate.append(flatlattice::Vec3(3, 4, 0), 1.0);  // |a_xy| = 5
    const auto a = flatlattice::sampleFlight(accelerate);
    EXPECT_NEAR(a.maxTiltDeg, std::atan(5.0 / g) * 180.0 / M_PI, 1e-9);
    EXPECT_NEAR(a.maxThrust, std::hypot(5.0, g), 1e-12);
    EXPECT_EQ(a.maxBodyRate, 0.0);  // not defined below jerk
    flatlattice::Trajectory turn(3, 3, flatlattice::FlatState{});
    turn.append(flatlattice::Vec3(2, 0, 0), 1e-3);
    EXPECT_NEAR(flatlattice::sampleFlight(turn, 1e-4).maxBodyRate, 2.0 / g, 1e-5);
    // the yaw: a turn at 1.2 rad/s through +-pi, then a faster one; the heading against a flight
    // along +x at yaw 0.5 rad, only above the speed asked
    flatlattice::FlatState facing;
    facing.yaw = 3.0;
    flatlattice::Trajectory spin(3, 2, facing);
    spin.append(flatlattice::Vec3::Zero(), 1.0, 1.2);
    EXPECT_NEAR(flatlattice::sampleFlight(spin).maxYawRate, 1.2, 1e-9);
    spin.append(flatlattice::Vec3::Zero(), 0.5, -2.0);
    EXPECT_NEAR(flatlattice::sampleFlight(spin).maxYawRate, 2.0, 1e-9);
    // three primitives of 0.2 s end at 0.6000000000000001 s, one rounding after the last step:
    // no rate from that sliver (over it, one ulp of this yaw would read 2 rad/s)
    flatlattice::FlatState sliver;
    sliver.yaw = 1.375015589973172;
    flatlattice::Trajectory thirds(3, 2, sliver);
    for (const double rate : {-1.5, 1.5, 1.5})
        thirds.append(flatlattice::Vec3::Zero(), 0.2, rate);
    ASSERT_EQ(thirds.duration(), 0.6000000000000001);
    EXPECT_NEAR(flatlattice::sampleFlight(thirds).maxYawRate, 1.5, 1e-9);
    EXPECT_EQ(flatlattice::sampleFlight(spin).maxHeadingErrorDeg, 0.0);  // no speed asked
    flatlattice::FlatState moving;
    moving.v() = flatlattice::Vec3(1, 0, 0);
    moving.yaw = 0.5;
    flatlattice::Trajectory along(3, 2, moving);
    along.append(flatlattice::Vec3(1, 0, 0), 1.0);  // 1 -> 2 m/s
    EXPECT_NEAR(flatlattice::sampleFlight(along, 1e-3, 0.5).maxHeadingErrorDeg, 0.5 * 180.0 / M_PI, 1e-9);
    EXPECT_EQ(flatlattice::sampleFlight(along, 1e-3, 2.5).maxHeadingErrorDeg, 0.0);
}

// Issue 22's dense oracle of the yaw on a fixed-seed subset of flatlattice-reliability's yaw set
// (yawQuery): the quadrotor frame, whose arms turn with the yaw, planned with the yaw from a random
// start yaw, some queries with a goal yaw and some forests with the heading constraint, and the
// flight limits; every plan passes the audit (YawAudit.h: the turned frame touches nothing every
// millisecond, every limit, the yaw rate, the heading and both yaws), and plans do turn.
TEST(Reliability, PlansWithTheYawKeepEveryLimitUnderTheDenseOracle)
{
    Quiet quiet;
    int solved = 0, turned = 0, headed = 0, goalYaws = 0;
#ifdef FLATLATTICE_ASAN
    // three queries under AddressSanitizer, where the brute-force oracle of the five-part frame
    // takes about 30 s a query (two with the heading constraint, two with a goal yaw, all turn)
    const std::vector<unsigned int> queries{0, 2, 3};
    const int minSolved = 3, minHeaded = 2, minGoalYaws = 2;
#else
    std::vector<unsigned int> queries(24);
    std::iota(queries.begin(), queries.end(), 0u);
    const int minSolved = 20, minHeaded = 3, minGoalYaws = 8;
#endif
    for (const unsigned int i : queries)
    {
        const auto y = flatlattice::bench::yawQuery(i);
        const auto a = flatlattice::bench::auditYawQuery(y, 30000);
        if (!a.trajectory)
            continue;
        ++solved;
        EXPECT_TRUE(a.ok()) << "yaw query " << i << ": " << a.problem;
        turned += a.trajectory->maxYawRate() > 0.0;
        headed += std::isfinite(y.headingMinSpeed) && a.flight.maxHeadingErrorDeg > 0.0;
        goalYaws += std::isfinite(y.scene.goalYawTolerance);
    }
    RecordProperty("solved", solved);
    EXPECT_GE(solved, minSolved) << "too few solutions to test anything";
    EXPECT_GE(turned, solved / 2) << "the yaw hardly turns";
    EXPECT_GE(headed, minHeaded) << "the heading constraint is hardly exercised";
    EXPECT_GE(goalYaws, minGoalYaws) << "too few goal yaws";
}

TEST(Reliability, MaxStatesBoundsTheSearch)
{
    Quiet quiet;
    const Problem problem;
    for (const unsigned int limit : {1u, 50u, 200u})  // (the plan needs 317 states)
    {
        auto p = problem.planner(false);
        p->setMaxStates(limit);
        const auto status = p->solve(ob::plannerNonTerminatingCondition());
        EXPECT_TRUE(status == ob::PlannerStatus::APPROXIMATE_SOLUTION || status == ob::PlannerStatus::TIMEOUT)
            << "limit " << limit << ": " << status.asString();
        const unsigned long long states = std::stoull(p->getPlannerProgressProperties().at("states INTEGER")());
        EXPECT_LE(states, limit);
        EXPECT_GE(states, limit == 1 ? 1u : limit - 1);  // it did fill up to the bound
        ob::PlannerData data(problem.si);
        p->getPlannerData(data);
        EXPECT_LE(data.numVertices(), limit);
    }
    EXPECT_THROW(problem.planner(false)->setMaxStates(0), ompl::Exception);
    auto p = problem.planner(false);
    EXPECT_TRUE(p->params().setParam("max_states", "123"));
    EXPECT_EQ(p->getMaxStates(), 123u);
    // the default is large enough for this problem
    EXPECT_FALSE(problem.solve(*problem.planner(false)).empty());
}

TEST(Reliability, SolveClearCyclesDoNotGrowTheHeap)
{
    Quiet quiet;
    const Problem problem;
    auto p = problem.planner(false);
    p->setTau(0.6);  // a cheap problem: 1,000 cycles in a few seconds
    p->setUMax(10.0);
    auto cycle = [&]
    {
        p->clear();
        (void)p->solve(ob::plannerNonTerminatingCondition());
    };
    for (int i = 0; i < 20; ++i)
        cycle();
#ifndef FLATLATTICE_ASAN
    const std::size_t before = heapInUse();
#endif
    for (int i = 0; i < 1000; ++i)
        cycle();
#ifndef FLATLATTICE_ASAN
    const std::size_t after = heapInUse();
    // the last search is kept until the next clear(); allow for allocator noise, not for growth
    RecordProperty("heap_before", std::to_string(before));
    RecordProperty("heap_after", std::to_string(after));
    EXPECT_LT(static_cast<double>(after), static_cast<double>(before) + 256.0 * 1024.0)
        << before << " bytes in use after 20 cycles, " << after << " after 1,020";
#else
    GTEST_SKIP() << "AddressSanitizer's allocator: LeakSanitizer checks this build for leaks at exit";
#endif
}

TEST(Reliability, SameInputsGiveTheBitwiseSameTrajectory)
{
    Quiet quiet;
    const Problem problem;
    for (const bool hierarchical : {false, true})
    {
        const std::string first = problem.solve(*problem.planner(hierarchical));
        ASSERT_FALSE(first.empty());
        EXPECT_EQ(problem.solve(*problem.planner(hierarchical)), first);
        auto again = problem.planner(hierarchical);
        (void)problem.solve(*again);
        again->clear();
        EXPECT_EQ(problem.solve(*again), first) << "after clear()";
    }
}

TEST(Reliability, TwoPlannersSharingOneCheckerOnTwoThreadsGiveTheResultsOfEachAlone)
{
    Quiet quiet;
    const Problem problem;
    const std::string plain = problem.solve(*problem.planner(false));
    const std::string hier = problem.solve(*problem.planner(true));
    ASSERT_NE(plain, hier);  // two different searches, so the threads do different work
    for (int round = 0; round < 3; ++round)
    {
        std::string a, b;
        auto pa = problem.planner(false), pb = problem.planner(true);  // one SpaceInformation, one checker
        std::thread ta([&] { a = problem.solve(*pa); });
        std::thread tb([&] { b = problem.solve(*pb); });
        ta.join();
        tb.join();
        EXPECT_EQ(a, plain) << "round " << round;
        EXPECT_EQ(b, hier) << "round " << round;
    }
}

namespace
{
    /// What a solve returns that must not depend on the threads: status, trajectory (JSON, exact
    /// doubles), expansions, pruned counts and the cost of every anytime solution in turn.
    std::string outcomeOf(LatticePlanner &planner, const ob::ProblemDefinitionPtr &pdef)
    {
        std::string costs;
        pdef->setIntermediateSolutionCallback(
            [&](const ob::Planner *, const std::vector<const ob::State *> &, const ob::Cost cost)
            {
                std::ostringstream text;
                text.precision(17);
                text << cost.value() << " ";
                costs += text.str();
            });
        const ob::PlannerStatus status = planner.solve(ob::plannerNonTerminatingCondition());
        const auto trajectory = planner.getTrajectory();
        return status.asString() + " | " + (trajectory ? flatlattice::trajectoryToJson(*trajectory) : "none") + " | " +
               std::to_string(planner.expansions()) + " " + std::to_string(planner.prunedBeyondLimits()) + " " +
               std::to_string(planner.prunedOutOfBounds()) + " " + std::to_string(planner.prunedInCollision()) + " | " +
               costs;
    }

    /// A planner set up for a scene with its own settings plus `overrides`, on `threads` threads.
    std::unique_ptr<LatticePlanner> scenePlanner(const flatlattice::Scene &scene,
                                                 const std::vector<std::pair<std::string, std::string>> &overrides,
                                                 unsigned int threads)
    {
        auto space = std::make_shared<flatlattice::FlatStateSpace>(scene.dim, scene.order, scene.limits);
        space->setPositionBounds(scene.boundsLow, scene.boundsHigh);
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker(flatlattice::makeSceneValidityChecker(scene, si));
        si->setup();
        auto planner = std::make_unique<LatticePlanner>(si);
        flatlattice::configureLatticePlanner(scene, *planner, overrides);
        planner->setThreads(threads);
        planner->setProblemDefinition(
            flatlattice::makeProblemDefinition(si, scene.start, scene.goalState, scene.goalTolerance));
        planner->setup();
        return planner;
    }

    /// A scene planned with its own settings plus `overrides`, on `threads` threads.
    std::string sceneOutcome(const flatlattice::Scene &scene,
                             const std::vector<std::pair<std::string, std::string>> &overrides, unsigned int threads)
    {
        const auto planner = scenePlanner(scene, overrides, threads);
        return outcomeOf(*planner, planner->getProblemDefinition());
    }
}  // namespace

TEST(Reliability, ChecksRunAheadOnOtherThreadsWithoutChangingAnyResult)
{
    // `threads` 2 and 3 against 1, bit for bit: the hard scenes (boxes), plain, anytime from
    // epsilon 5 and hierarchical, within 4,000 expansions (checks run ahead from the 2,000th on, or
    // from the 1,000th candidate in collision, within the first few dozen expansions at the slots;
    // a worker checking the previous input instead fails 20 of the 24 comparisons)
    Quiet quiet;
    int compared = 0;
    for (const char *file : {"benchmarks/scenes/hard-slalom-jerk.yaml", "benchmarks/scenes/window-jerk.yaml",
                             "benchmarks/scenes/hard-letterbox-acc.yaml", "examples/scenes/window-quadrotor.yaml"})
        for (const std::vector<std::pair<std::string, std::string>> &mode :
             {std::vector<std::pair<std::string, std::string>>{},
              {{"anytime", "1"}, {"epsilon", "5"}},
              {{"hierarchical", "1"}}})
        {
            auto overrides = mode;
            overrides.emplace_back("max_expansions", "4000");
            const flatlattice::Scene scene = flatlattice::Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/" + file);
            const std::string one = sceneOutcome(scene, overrides, 1);
            for (const unsigned int threads : {2u, 3u})
            {
                EXPECT_EQ(sceneOutcome(scene, overrides, threads), one)
                    << file << ", " << overrides.size() - 1 << " overrides, " << threads << " threads";
                ++compared;
            }
        }
    EXPECT_EQ(compared, 24);
}

TEST(Reliability, ASearchThatAnExceptionInterruptedWhileShotsRanAheadSolvesAgain)
{
    // The termination condition throws in the middle of expansions whose analytic expansion a
    // worker runs (threads 2, from the 2,000th expansion on at the latest; the search drops the
    // trial left posted on its way out); the same planner, solving again, must not hang and must
    // return a plan that ends in the goal and touches no wall under the dense oracle.
    Quiet quiet;
    const flatlattice::Scene scene =
        flatlattice::Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/benchmarks/scenes/hard-slalom-jerk.yaml");
    const std::vector<std::pair<std::string, std::string>> overrides{
        {"epsilon", "5"}, {"rho", "2500"}, {"anytime", "0"}, {"max_expansions", "40000"}};
    int interrupted = 0;
    for (const unsigned long long throwAt : {250001ull, 250002ull, 250003ull})
    {
        const auto plannerPtr = scenePlanner(scene, overrides, 2);
        LatticePlanner &planner = *plannerPtr;
        unsigned long long polls = 0;
        const ob::PlannerTerminationCondition throwing(
            [&]
            {
                if (++polls == throwAt)
                    throw std::runtime_error("interrupted");
                return false;
            });
        try
        {
            (void)planner.solve(throwing);
        }
        catch (const std::runtime_error &)
        {
            ++interrupted;
        }
        ASSERT_GE(planner.expansions(), 2000u) << "interrupted before shots run ahead";
        const ob::PlannerStatus status = planner.solve(ob::plannerNonTerminatingCondition());
        ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << "throw at poll " << throwAt;
        const auto trajectory = planner.getTrajectory();
        ASSERT_TRUE(trajectory);
        EXPECT_LE((trajectory->end().p() - scene.goal).norm(), scene.goalTolerance * (1 + 1e-9)) << throwAt;
        const DenseMotionOracle oracle(scene.compoundBody(), scene.obstacles, nullptr);
        EXPECT_TRUE(flatlattice::measureMotion(*trajectory, oracle, scene.limits, scene.limitNorm, scene.boundsLow,
                                               scene.boundsHigh)
                        .collisionFree)
            << throwAt;
    }
    EXPECT_EQ(interrupted, 3);
}

TEST(Reliability, TheAnytimeSearchsFirstRoundTakesAboutTheExpansionsOfOneWithoutAnytime)
{
    // ARA*'s inflated rounds expand a state once (a cheaper path to an expanded state updates it
    // and waits on the inconsistent list for the next round), so the first solution of the anytime
    // search comes after about the expansions, and at the cost, of the search without anytime at
    // the same epsilon: 50 and 50 on the forest, 9,812 against 9,798 on the quadrotor slot (the
    // states the list updates make the two differ slightly). Re-opening states within the round took 54 and
    // 10,456.
    Quiet quiet;
    for (const char *file : {"examples/scenes/forest.yaml", "benchmarks/scenes/hard-quadrotor-slot-jerk.yaml"})
    {
        const flatlattice::Scene scene = flatlattice::Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/" + file);
        const std::vector<std::pair<std::string, std::string>> plain{{"epsilon", "5"}, {"anytime", "0"}};
        const auto once = scenePlanner(scene, plain, 1);
        ASSERT_EQ(once->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION) << file;
        const double cost = std::stod(once->getPlannerProgressProperties().at("best cost REAL")());

        const auto anytime = scenePlanner(scene, {{"epsilon", "5"}, {"anytime", "1"}}, 1);
        long long firstExpansions = -1;
        double firstCost = 0.0;
        bool stop = false;
        anytime->getProblemDefinition()->setIntermediateSolutionCallback(
            [&](const ob::Planner *, const std::vector<const ob::State *> &, const ob::Cost c)
            {
                if (firstExpansions >= 0)
                    return;
                firstExpansions = static_cast<long long>(anytime->expansions());
                firstCost = c.value();
                stop = true;
            });
        (void)anytime->solve(ob::PlannerTerminationCondition([&] { return stop; }));
        ASSERT_GE(firstExpansions, 0) << file;
        EXPECT_LE(static_cast<double>(firstExpansions), 1.01 * static_cast<double>(once->expansions())) << file;
        EXPECT_NEAR(firstCost, cost, 1e-9 * cost) << file;
    }
}

TEST(Reliability, EveryAnytimeSolutionsCostIsItsTrajectorysCost)
{
    // The anytime search updates the cost and parent of a state it reaches more cheaply after
    // expanding it (ARA*'s inconsistent list), while the states below it keep the costs summed
    // before: a goal state's cost is summed again along its path when it is reached, so that each
    // reported cost (the intermediate-solution callback, "best cost") is the cost of the
    // trajectory returned with it. (On these scenes no goal is reached below such a state before
    // it is expanded again: the test holds the property, it does not provoke the case.)
    Quiet quiet;
    int compared = 0;
    for (const char *file : {"benchmarks/scenes/hard-quadrotor-slot-jerk.yaml", "benchmarks/scenes/corridor-jerk.yaml",
                             "examples/scenes/forest.yaml"})
    {
        const flatlattice::Scene scene = flatlattice::Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/" + file);
        const auto planner = scenePlanner(scene, {{"epsilon", "5"}, {"anytime", "1"}, {"max_expansions", "60000"}}, 1);
        std::vector<std::pair<double, double>> reported;  // (reported cost, its trajectory's)
        planner->getProblemDefinition()->setIntermediateSolutionCallback(
            [&](const ob::Planner *, const std::vector<const ob::State *> &, const ob::Cost c)
            { reported.emplace_back(c.value(), planner->getTrajectory()->cost(planner->getRho())); });
        (void)planner->solve(ob::plannerNonTerminatingCondition());
        ASSERT_FALSE(reported.empty()) << file;
        for (const auto &[cost, trajectory] : reported)
        {
            EXPECT_NEAR(cost, trajectory, 1e-9 * trajectory) << file;
            ++compared;
        }
    }
    RecordProperty("compared", compared);
}
