#include "MotionMetrics.h"
#include "flatlattice/collision/EllipsoidValidityChecker.h"
#include "flatlattice/collision/FclObstacles.h"
#include "flatlattice/collision/PointCloudObstacles.h"
#include "flatlattice/core/Flatness.h"
#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/planner/LatticePlanner.h"

#include "OmplTestUtil.h"
#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cmath>
#include <fstream>

namespace ob = ompl::base;
namespace oc = ompl::control;
namespace og = ompl::geometric;
using flatlattice::DenseMotionOracle;
using flatlattice::EllipsoidBody;
using flatlattice::FlatLimits;
using flatlattice::FlatState;
using flatlattice::FlatStateSpace;
using flatlattice::LimitNorm;
using flatlattice::Trajectory;
using flatlattice::Vec3;
using flatlattice::test::controlSi;
using flatlattice::test::flat;

namespace
{
    // OMPL's seed must be set before its first generator exists: before main()
    const bool kSeeded = (ompl::RNG::setSeed(flatlattice::test::kSeed), true);

    /// Oracle of the oracle: every point at every instant, no sorting or windows.
    double firstContactNaive(const Trajectory &trajectory, const EllipsoidBody &body, const std::vector<Vec3> &points,
                             double dt)
    {
        const double T = trajectory.duration();
        const auto steps = static_cast<std::size_t>(std::floor(T / dt));
        for (std::size_t i = 0; i <= steps + 1; ++i)
        {
            const double t = i <= steps ? std::min(T, static_cast<double>(i) * dt) : T;
            const FlatState s = trajectory.evaluate(t);
            const auto pose = EllipsoidBody::pose(s.p(), s.a(), trajectory.order() >= 2);
            for (const Vec3 &q : points)
                if (body.contains(pose, q))
                    return t;
        }
        return -1.0;
    }
}  // namespace

TEST(MotionMetrics, ControlPathGivesTheExactTrajectory)
{
    flatlattice::test::Random rng;
    for (unsigned int order = 1; order <= 4; ++order)
    {
        const double step = 0.05;
        auto si = controlSi(order, 5.0, step);
        oc::PathControl path(si);
        ob::State *s = si->allocState();
        FlatState start = rng.state(order, 3, 1.0);
        flat(si)->setFlatState(s, start);
        path.append(s);
        Trajectory expected(3, order, start);
        oc::Control *c = si->allocControl();
        for (int k = 0; k < 6; ++k)
        {
            const Vec3 u = rng.vector(5.0, 3);
            for (int i = 0; i < 3; ++i)
                c->as<oc::RealVectorControlSpace::ControlType>()->values[i] = u[i];
            const unsigned int steps = static_cast<unsigned int>(rng.integer(1, 8));
            ob::State *next = si->allocState();
            si->propagate(s, c, static_cast<int>(steps), next);
            path.append(next, c, steps * step);
            expected.append(u, steps * step);
            si->copyState(s, next);
            si->freeState(next);
        }
        const Trajectory got = flatlattice::trajectoryOfControlPath(path);
        ASSERT_EQ(got.size(), expected.size());
        EXPECT_NEAR(got.duration(), expected.duration(), 1e-12);
        for (double t = 0.0; t <= got.duration(); t += 0.01)
            for (unsigned int m = 0; m < order; ++m)
                EXPECT_LT((got.evaluate(t).d[m] - expected.evaluate(t).d[m]).norm(), 1e-9) << "order " << order;
        EXPECT_NEAR(got.controlEffort(), expected.controlEffort(), 1e-9 * expected.controlEffort());

        // a state that the control does not lead to: not a FlatStatePropagator path
        oc::PathControl broken(path);
        flat(si)->setDerivative(broken.getState(3), 0, Vec3(40, 40, 40));
        EXPECT_THROW((void)flatlattice::trajectoryOfControlPath(broken), std::invalid_argument);
        si->freeControl(c);
        si->freeState(s);
    }
    EXPECT_THROW((void)flatlattice::trajectoryOfControlPath(oc::PathControl(controlSi(3, 1.0, 0.1))),
                 std::invalid_argument);
}

TEST(MotionMetrics, GeometricPathAtConstantSpeed)
{
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(-10, 10);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State *) { return true; });
    si->setup();
    og::PathGeometric path(si);
    const std::vector<Vec3> corners = {Vec3(0, 0, 0), Vec3(3, 4, 0), Vec3(3, 4, 0), Vec3(3, 4, 2), Vec3(-1, 1, 2)};
    double length = 0.0;
    for (std::size_t i = 0; i < corners.size(); ++i)
    {
        ob::ScopedState<> s(space);
        for (int k = 0; k < 3; ++k)
            s[k] = corners[i][k];
        path.append(s.get());
        if (i > 0)
            length += (corners[i] - corners[i - 1]).norm();
    }
    const double speed = 2.5;
    const Trajectory t = flatlattice::trajectoryOfGeometricPath(path, speed);
    EXPECT_EQ(t.order(), 1u);
    EXPECT_EQ(t.size(), 3u);  // the repeated corner adds nothing
    EXPECT_NEAR(t.duration(), length / speed, 1e-12);
    EXPECT_NEAR(t.controlEffort(), speed * speed * length / speed, 1e-9);
    EXPECT_NEAR(t.maxMagnitude(1, LimitNorm::Euclidean), speed, 1e-12);
    EXPECT_LT((t.end().p() - corners.back()).norm(), 1e-12);
    EXPECT_LT((t.evaluate(5.0 / speed).p() - corners[1]).norm(), 1e-12);
    EXPECT_THROW((void)flatlattice::trajectoryOfGeometricPath(path, 0.0), std::invalid_argument);
    EXPECT_THROW((void)flatlattice::trajectoryOfGeometricPath(og::PathGeometric(si), 1.0), std::invalid_argument);
}

TEST(MotionMetrics, OracleEqualsEveryPointAtEveryInstantOnRandomClouds)
{
    flatlattice::test::Random rng;
    const EllipsoidBody body(0.4, 0.12);
    int contacts = 0, free = 0;
    for (int trial = 0; trial < 40; ++trial)
    {
        std::vector<Vec3> points;
        for (int i = 0; i < 300; ++i)
            points.emplace_back(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1, 1));
        auto cloud = std::make_shared<flatlattice::PointCloudObstacles>(points);
        auto group = std::make_shared<flatlattice::ObstacleGroup>();
        group->add(cloud);  // the oracle finds clouds inside groups
        const DenseMotionOracle oracle(body, group, nullptr, 2e-3);
        EXPECT_EQ(oracle.pointCount(), points.size());
        const unsigned int order = 2 + static_cast<unsigned int>(trial % 2);
        FlatState start;
        start.p() = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), 0.0);
        Trajectory t(3, order, start);
        for (int k = 0; k < 3; ++k)
            t.append(rng.vector(order == 2 ? 4.0 : 15.0, 3), 0.3);
        const double expected = firstContactNaive(t, body, points, 2e-3);
        EXPECT_EQ(oracle.firstContact(t), expected) << "trial " << trial;
        (expected >= 0.0 ? contacts : free)++;
    }
    EXPECT_GT(contacts, 5);  // both outcomes are exercised
    EXPECT_GT(free, 5);
}

TEST(MotionMetrics, OracleChecksShapesGridsAndThePlaneOfA2DTrajectory)
{
    auto fcl = std::make_shared<flatlattice::FclObstacles>();
    fcl->addBox(Vec3(2, 0, 0), Vec3(0.2, 4, 4));
    const EllipsoidBody body(0.3, 0.1);
    const DenseMotionOracle oracle(body, fcl, nullptr);
    FlatState start;
    Trajectory through(3, 1, start);
    through.append(Vec3(1, 0, 0), 3.0);  // crosses the wall
    // the body first touches the face x = 1.9 when its centre reaches 1.9 - r
    EXPECT_NEAR(oracle.firstContact(through), 1.6, 1.5e-3);
    Trajectory before(3, 1, start);
    before.append(Vec3(1, 0, 0), 1.55);
    EXPECT_TRUE(oracle.collisionFree(before));

    // at x = 1.65 the upright body (reach 0.3 in x) touches the face at 1.9; pitched 45 degrees about
    // y by a_x = g its reach in x is sqrt((r^2 + h^2) / 2) = 0.224 and it passes; rolled about x by
    // a_y = g its reach in x stays r
    auto at = [](double x, const Vec3 &a)
    {
        FlatState s;
        s.p() = Vec3(x, 0, 0);
        Trajectory t(3, 2, s);
        t.append(a, 0.01);
        return t;
    };
    const double g = flatlattice::kGravity;
    EXPECT_FALSE(oracle.collisionFree(at(1.65, Vec3::Zero())));
    EXPECT_FALSE(oracle.collisionFree(at(1.65, Vec3(0, g, 0))));
    EXPECT_TRUE(oracle.collisionFree(at(1.65, Vec3(g, 0, 0))));
    EXPECT_FALSE(oracle.collisionFree(at(1.69, Vec3(g, 0, 0))));
    EXPECT_TRUE(oracle.collisionFree(at(1.59, Vec3::Zero())));

    // a point robot in an occupancy grid (10 x 5 cells of 0.1 m, the cell (6, 2) occupied)
    const std::string file = flatlattice::test::tempDir() + "motion_grid.yaml";
    {
        std::ofstream out(file);
        out << "- start: [0, 0]\n- goal: [1, 0.4]\n- origin: [0, 0]\n- dim: [10, 5]\n- resolution: 0.1\n- data: [";
        for (int i = 0; i < 50; ++i)
            out << (i == 2 * 10 + 6 ? 100 : 0) << (i + 1 < 50 ? ", " : "]\n");
    }
    auto grid = std::make_shared<const flatlattice::OccupancyGrid>(flatlattice::OccupancyGrid::load(file));
    const DenseMotionOracle robot(std::nullopt, nullptr, grid);
    FlatState left;
    left.p() = Vec3(0.05, 0.25, 0);
    Trajectory row(2, 1, left), below(2, 1, left);
    row.append(Vec3(1, 0, 0), 0.8);  // through the cell from x = 0.6
    EXPECT_NEAR(robot.firstContact(row), 0.55, 1e-9);
    below.append(Vec3(0.5, -0.2, 0), 1.0);  // ends at (0.55, 0.05): passes below it
    EXPECT_TRUE(robot.collisionFree(below));
    Trajectory out(2, 1, left);
    out.append(Vec3(-1, 0, 0), 0.1);  // leaves the grid: blocked
    EXPECT_FALSE(robot.collisionFree(out));
    EXPECT_THROW(DenseMotionOracle(std::nullopt, nullptr, nullptr), std::invalid_argument);
    EXPECT_THROW(DenseMotionOracle(body, nullptr, nullptr, 0.0), std::invalid_argument);
    EXPECT_THROW(DenseMotionOracle(body, nullptr, nullptr, std::nan("")), std::invalid_argument);

    auto boxes2d = std::make_shared<flatlattice::FclObstacles>();
    boxes2d->addBox(Vec3(1, 0, 5), Vec3(0.2, 0.2, 0.2));  // only at height 5
    Trajectory planar(2, 1, FlatState{});
    planar.append(Vec3(1, 0, 0), 2.0);
    EXPECT_TRUE(DenseMotionOracle(body, boxes2d, nullptr, 1e-3, 0.0).collisionFree(planar));
    EXPECT_FALSE(DenseMotionOracle(body, boxes2d, nullptr, 1e-3, 5.0).collisionFree(planar));
}

TEST(MotionMetrics, CertifiedCheckerPassesOnlyWhatTheOracleCallsFree)
{
    // the two are independent: the planner's certified primitive check (distance field, skip
    // ahead, grown bodies) must never pass a primitive the brute-force oracle finds in contact
    flatlattice::test::Random rng(7);
    std::vector<Vec3> points;
    for (int i = 0; i < 400; ++i)
        points.emplace_back(rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-1, 1));
    auto cloud = std::make_shared<flatlattice::PointCloudObstacles>(points);
    auto space = std::make_shared<FlatStateSpace>(3, 3, FlatLimits{10.0, 20.0, 100.0});
    space->setPositionBounds(Vec3(-6, -6, -6), Vec3(6, 6, 6));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    const EllipsoidBody body(0.3, 0.1);
    flatlattice::EllipsoidValidityChecker checker(si, body, cloud);
    const DenseMotionOracle oracle(body, cloud, nullptr);
    int passed = 0;
    for (int trial = 0; trial < 300; ++trial)
    {
        FlatState s;
        s.p() = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-0.5, 0.5));
        s.v() = rng.vector(2.0, 3);
        s.a() = rng.vector(3.0, 3);
        const flatlattice::Primitive p(s, rng.vector(20.0, 3), 0.3, 3, 3);
        if (!checker.isPrimitiveValid(p))
            continue;
        ++passed;
        Trajectory t(3, 3, s);
        t.append(p);
        EXPECT_TRUE(oracle.collisionFree(t)) << "trial " << trial;
    }
    EXPECT_GT(passed, 50);
}

TEST(MotionMetrics, MeasureReportsEffortTiltSpeedBoundsAndLimits)
{
    const EllipsoidBody body(0.3, 0.1);
    const DenseMotionOracle oracle(body, nullptr, std::shared_ptr<const flatlattice::OccupancyGrid>{});
    const FlatLimits limits{4.0, 5.0, 30.0};
    const Vec3 low(-10, -10, -10), high(10, 10, 10);

    FlatState start;
    Trajectory t(3, 2, start);
    t.append(Vec3(3, 0, 0), 1.0);   // v reaches 3
    t.append(Vec3(-3, 4, 0), 0.5);  // |a| = 5, tilt atan(5 / g)
    const auto m = flatlattice::measureMotion(t, oracle, limits, LimitNorm::Euclidean, low, high);
    EXPECT_NEAR(m.duration, 1.5, 1e-12);
    EXPECT_NEAR(m.controlEffort, 9.0 * 1.0 + 25.0 * 0.5, 1e-9);
    EXPECT_NEAR(m.maxTilt, std::atan(5.0 / flatlattice::kGravity), 1e-12);
    EXPECT_NEAR(m.maxSpeed, t.maxMagnitude(1, LimitNorm::Euclidean), 1e-12);
    EXPECT_TRUE(m.collisionFree);
    EXPECT_TRUE(m.limitsRespected);

    // each limit and each bound broken on its own
    EXPECT_FALSE(
        flatlattice::measureMotion(t, oracle, {2.9, 5.0, 30.0}, LimitNorm::Euclidean, low, high).limitsRespected);
    EXPECT_FALSE(
        flatlattice::measureMotion(t, oracle, {4.0, 4.9, 30.0}, LimitNorm::Euclidean, low, high).limitsRespected);
    EXPECT_TRUE(flatlattice::measureMotion(t, oracle, {4.0, 4.1, 30.0}, LimitNorm::Infinity, low, high)
                    .limitsRespected);  // per axis |a| is at most 4
    // the position overshoots x = 2.25 between the junctions' samples: found exactly
    const double peak = t.evaluate(1.5).p().x();
    EXPECT_FALSE(flatlattice::measureMotion(t, oracle, limits, LimitNorm::Euclidean, low, Vec3(peak - 1e-6, 10, 10))
                     .limitsRespected);
    EXPECT_FALSE(flatlattice::measureMotion(t, oracle, limits, LimitNorm::Euclidean, Vec3(-10, 0.01, -10), high)
                     .limitsRespected);

    Trajectory jerk(3, 3, start);
    jerk.append(Vec3(0, 0, 40), 0.1);
    EXPECT_FALSE(flatlattice::measureMotion(jerk, oracle, limits, LimitNorm::Infinity, low, high).limitsRespected);
    EXPECT_TRUE(
        flatlattice::measureMotion(jerk, oracle, {4.0, 5.0, 40.0}, LimitNorm::Infinity, low, high).limitsRespected);
}
