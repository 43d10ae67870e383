// The reliability guarantees of doc/reliability.md, each as a test: no unsafe trajectory in
// certified mode (against the brute-force oracle), bounded states, no heap growth over solve/clear
// cycles, bitwise determinism, and two planners sharing one checker on two threads.
#include "MotionMetrics.h"
#include "flatlattice/collision/EllipsoidValidityChecker.h"
#include "flatlattice/collision/PointCloudObstacles.h"
#include "flatlattice/io/TrajectoryIO.h"
#include "flatlattice/planner/LatticePlanner.h"

#include "RandomQueries.h"
#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <malloc.h>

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

TEST(Reliability, MaxStatesBoundsTheSearch)
{
    Quiet quiet;
    const Problem problem;
    for (const unsigned int limit : {1u, 50u, 400u})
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
