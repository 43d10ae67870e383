#include "flatlattice/FlatStatePropagator.h"
#include "flatlattice/FlatStateSpace.h"
#include "flatlattice/Trajectory.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

using flatlattice::FlatState;
using flatlattice::Primitive;
using flatlattice::Trajectory;
using flatlattice::Vec3;

namespace
{
    Trajectory randomTrajectory(flatlattice::test::Random &rng, unsigned int dim, unsigned int order, int pieces,
                                double tau = -1.0)
    {
        Trajectory traj(dim, order, rng.state(order, dim, 1.0));
        for (int i = 0; i < pieces; ++i)
            traj.append(rng.vector(3.0, dim), tau > 0.0 ? tau : rng.uniform(0.1, 0.8));
        return traj;
    }
}  // namespace

TEST(Trajectory, IsContinuousUpToOrderMinusOne)
{
    flatlattice::test::Random rng;
    for (unsigned int order = 1; order <= 4; ++order)
        for (unsigned int dim = 2; dim <= 3; ++dim)
        {
            const Trajectory traj = randomTrajectory(rng, dim, order, 12);
            for (std::size_t i = 1; i < traj.size(); ++i)
            {
                // exact: the next primitive starts at the bits of the previous end
                EXPECT_TRUE(traj.primitives()[i].start().equalTo(traj.primitives()[i - 1].end(), order));
                const double t = traj.startTime(i), h = 1e-9;
                const FlatState before = traj.evaluate(t - h), after = traj.evaluate(t + h);
                for (unsigned int m = 0; m < order; ++m)
                    EXPECT_LT((before.d[m] - after.d[m]).norm(), 1e-6) << "order " << order << " m " << m;
            }
            EXPECT_NEAR(traj.duration(), traj.startTime(traj.size()), 1e-15);
            // clamping at both ends
            EXPECT_TRUE(traj.evaluate(-1.0).equalTo(traj.start(), order));
            EXPECT_LT((traj.evaluate(1e9).p() - traj.end().p()).norm(), 1e-12);
        }
}

TEST(Trajectory, AppendRejectsASplice)
{
    Trajectory traj(3, 2, FlatState{});
    traj.append(Vec3(1.0, 0.0, 0.0), 1.0);
    FlatState other = traj.end();
    other.v().x() += 1e-3;
    EXPECT_THROW(traj.append(Primitive(other, Vec3::Zero(), 1.0, 2, 3)), std::invalid_argument);
    EXPECT_THROW(traj.append(Primitive(traj.end(), Vec3::Zero(), 1.0, 3, 3)), std::invalid_argument);
    EXPECT_NO_THROW(traj.append(Primitive(traj.end(), Vec3::Zero(), 1.0, 2, 3)));
    EXPECT_THROW(traj.append(Vec3::Zero(), 0.0), std::invalid_argument);
    EXPECT_THROW(traj.append(Vec3(std::nan(""), 0.0, 0.0), 1.0), std::invalid_argument);
    FlatState bad;
    bad.v() = Vec3(0.0, std::numeric_limits<double>::infinity(), 0.0);
    EXPECT_THROW(Trajectory(3, 2, bad), std::invalid_argument);
    EXPECT_NO_THROW(Trajectory(3, 1, bad));  // velocity is not part of an order-1 state
    EXPECT_THROW(Trajectory(1, 2, FlatState{}), std::invalid_argument);
    EXPECT_THROW(Trajectory(3, 5, FlatState{}), std::invalid_argument);
}

// Oracle: composite Simpson quadrature of |d^m p|^2.
TEST(Trajectory, SquaredDerivativeIntegralsMatchQuadrature)
{
    flatlattice::test::Random rng;
    for (unsigned int order = 1; order <= 4; ++order)
        for (int trial = 0; trial < 20; ++trial)
        {
            const Trajectory traj = randomTrajectory(rng, 3, order, 5);
            for (unsigned int m = 1; m <= 4; ++m)
            {
                double numeric = 0.0;
                for (const Primitive &p : traj.primitives())
                {
                    constexpr int kIntervals = 2000;  // even
                    const double h = p.duration() / kIntervals;
                    for (int i = 0; i <= kIntervals; ++i)
                    {
                        const double w = (i == 0 || i == kIntervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
                        numeric += w * h / 3.0 * p.derivative(m, i * h).squaredNorm();
                    }
                }
                const double closed = traj.integralSquaredDerivative(m);
                EXPECT_NEAR(closed, numeric, 1e-9 * (1.0 + numeric)) << "order " << order << " m " << m;
                if (m == order)
                {
                    EXPECT_NEAR(closed, traj.controlEffort(), 1e-12 * (1.0 + closed));
                }
            }
            double cost = 0.0;
            for (const Primitive &p : traj.primitives())
                cost += (p.input().squaredNorm() + 7.0) * p.duration();
            EXPECT_NEAR(traj.cost(7.0), cost, 1e-12 * cost);
        }
}

TEST(Trajectory, JsonRoundTripIsExact)
{
    flatlattice::test::Random rng;
    for (unsigned int order = 1; order <= 4; ++order)
        for (unsigned int dim = 2; dim <= 3; ++dim)
        {
            const Trajectory traj = randomTrajectory(rng, dim, order, 7);
            std::stringstream ss;
            traj.writeJson(ss);
            const Trajectory back = Trajectory::readJson(ss);
            ASSERT_EQ(back.size(), traj.size());
            EXPECT_EQ(back.dim(), dim);
            EXPECT_EQ(back.order(), order);
            EXPECT_TRUE(back.start().equalTo(traj.start(), order));
            for (std::size_t i = 0; i < traj.size(); ++i)
            {
                EXPECT_TRUE(back.primitives()[i].start().equalTo(traj.primitives()[i].start(), order));
                EXPECT_EQ(back.primitives()[i].input(), traj.primitives()[i].input());
                EXPECT_EQ(back.primitives()[i].duration(), traj.primitives()[i].duration());
            }
            EXPECT_EQ(back.toJson(), traj.toJson());
        }
    // an empty trajectory round-trips too
    const Trajectory empty(3, 3, FlatState{});
    EXPECT_TRUE(Trajectory::fromJson(empty.toJson()).empty());
}

TEST(Trajectory, JsonReaderNamesWhatIsWrong)
{
    Trajectory traj(2, 2, FlatState{});
    traj.append(Vec3(1.0, 0.0, 0.0), 0.5);
    traj.append(Vec3(0.0, 1.0, 0.0), 0.5);
    const std::string good = traj.toJson();
    auto expectError = [](const std::string &text, const std::string &needle)
    {
        try
        {
            Trajectory::fromJson(text);
            ADD_FAILURE() << "accepted: " << text;
        }
        catch (const std::runtime_error &e)
        {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    auto replace = [&](const std::string &from, const std::string &to)
    {
        std::string s = good;
        const auto pos = s.find(from);
        EXPECT_NE(pos, std::string::npos) << from;
        return s.replace(pos, from.size(), to);
    };
    expectError("", "malformed");
    expectError(good.substr(0, good.size() / 2), "malformed");
    expectError("[1, 2]", "top level must be an object");
    expectError(replace("\"dim\": 2", "\"dim\": 4"), "\"dim\" must be 2 or 3");
    expectError(replace("\"order\": 2", "\"order\": \"two\""), "\"order\" must be an integer");
    expectError(replace("\"version\": 1", "\"version\": 1, \"colour\": 3"), "unknown key \"colour\"");
    expectError(replace("\"duration\": 0.5", "\"duration\": -0.5"), "duration must be > 0");
    expectError(replace("\"duration\": 0.5", "\"duration\": 1e999"), "malformed");
    expectError(replace("\"format\": \"flatlattice-trajectory\"", "\"format\": \"other\""), "\"format\"");
    expectError(replace("\"input\": [\n    0.0,", "\"input\": [\n    0.0, 1.0,"), "input must be an array of 2");
    expectError(replace("\"input\": [\n    1.0,", "\"inputs\": [\n    1.0,"), "unknown key \"inputs\"");
    // the second primitive (which starts at x = 0.125) no longer starts where the first ends
    expectError(replace("0.125", "0.25"), "does not start where");
}

TEST(Trajectory, CsvHasTheDocumentedColumns)
{
    flatlattice::test::Random rng;
    const Trajectory traj = randomTrajectory(rng, 3, 3, 4, 0.25);
    std::stringstream ss;
    traj.writeCsv(ss, 0.01);
    std::string header;
    std::getline(ss, header);
    EXPECT_EQ(header, "t,px,py,pz,vx,vy,vz,ax,ay,az,jx,jy,jz,roll,pitch,yaw,thrust");
    int rows = 0;
    std::string line;
    while (std::getline(ss, line))
        ++rows;
    EXPECT_EQ(rows, 101);  // t = 0, 0.01, ..., 1.0
    EXPECT_THROW(traj.writeCsv(ss, 0.0), std::invalid_argument);
}

TEST(Trajectory, ConvertsToPathsThatOmplChecks)
{
    flatlattice::test::Random rng;
    for (unsigned int order = 1; order <= 4; ++order)
    {
        auto space = std::make_shared<flatlattice::FlatStateSpace>(3, order, flatlattice::FlatLimits{50, 50, 50});
        space->setPositionBounds(Vec3(-20, -20, -20), Vec3(20, 20, 20));
        const Trajectory traj = randomTrajectory(rng, 3, order, 6, 0.4);

        auto si = std::make_shared<ompl::base::SpaceInformation>(space);
        si->setStateValidityChecker([&](const ompl::base::State *s) { return si->satisfiesBounds(s); });
        si->setup();
        const auto geometric = traj.toPathGeometric(si, 0.05);
        EXPECT_TRUE(geometric.check());
        EXPECT_EQ(geometric.getStateCount(), 1u + 6u * 8u);
        EXPECT_LT((space->getPosition(geometric.getState(geometric.getStateCount() - 1)) - traj.end().p()).norm(),
                  1e-12);

        auto csi = flatlattice::makeFlatControlSpaceInformation(space, 3.0, 3.0, 0.1);
        csi->setStateValidityChecker([&](const ompl::base::State *s) { return csi->satisfiesBounds(s); });
        csi->setup();
        const auto control = traj.toPathControl(csi);
        EXPECT_EQ(control.getControlCount(), 6u);
        EXPECT_TRUE(control.check());
        auto coarse = flatlattice::makeFlatControlSpaceInformation(space, 3.0, 3.0, 0.3);
        coarse->setup();
        EXPECT_THROW(traj.toPathControl(coarse), std::invalid_argument);
    }
    // position-only paths into a plain RealVectorStateSpace
    auto rv = std::make_shared<ompl::base::RealVectorStateSpace>(2);
    rv->setBounds(-50, 50);
    auto si = std::make_shared<ompl::base::SpaceInformation>(rv);
    si->setStateValidityChecker([](const ompl::base::State *) { return true; });
    si->setup();
    const Trajectory planar = randomTrajectory(rng, 2, 2, 3, 0.5);
    const auto path = planar.toPathGeometric(si, 0.1);
    EXPECT_TRUE(path.check());
    const Trajectory spatial = randomTrajectory(rng, 3, 2, 3, 0.5);
    EXPECT_THROW(spatial.toPathGeometric(si, 0.1), std::invalid_argument);
}
