#include "flatlattice/core/Trajectory.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using flatlattice::FlatState;
using flatlattice::Primitive;
using flatlattice::Trajectory;
using flatlattice::Vec3;
using flatlattice::test::randomTrajectory;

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

TEST(Trajectory, TheYawIsContinuousAndItsRatesAreKept)
{
    FlatState s;
    s.yaw = -0.5;
    Trajectory t(3, 3, s);
    t.append(Vec3(1, 0, 0), 0.2, 1.0);
    t.append(Vec3(-1, 0, 0), 0.2, 0.0);
    t.append(Vec3(0, 1, 0), 0.3, -2.0);
    EXPECT_EQ(t.start().yaw, -0.5);
    EXPECT_DOUBLE_EQ(t.end().yaw, -0.5 + 0.2 - 0.6);
    EXPECT_DOUBLE_EQ(t.evaluate(0.1).yaw, -0.4);
    EXPECT_DOUBLE_EQ(t.evaluate(0.3).yaw, -0.3);
    EXPECT_EQ(t.yawRateAt(0.1), 1.0);
    EXPECT_EQ(t.yawRateAt(0.2), 0.0);  // the later primitive at a junction
    EXPECT_EQ(t.yawRateAt(0.5), -2.0);
    EXPECT_EQ(t.yawRateAt(9.0), -2.0);  // clamped
    EXPECT_EQ(t.maxYawRate(), 2.0);
    EXPECT_DOUBLE_EQ(t.yawEffort(), 0.2 + 4.0 * 0.3);
    EXPECT_DOUBLE_EQ(t.cost(2.0), (1 + 1 + 2.0) * 0.2 + (1 + 0 + 2.0) * 0.2 + (1 + 4 + 2.0) * 0.3);
    for (const auto &sample : t.sample(0.05))
    {
        EXPECT_DOUBLE_EQ(sample.state.yaw, t.evaluate(sample.t).yaw) << sample.t;
        EXPECT_EQ(sample.yawRate, t.yawRateAt(sample.t)) << sample.t;
    }
    // a primitive that starts at another yaw is not continuous
    FlatState off = t.end();
    off.yaw += 0.01;
    EXPECT_THROW(t.append(Primitive(off, Vec3::Zero(), 0.2, 3, 3)), std::invalid_argument);
    EXPECT_NO_THROW(t.append(Primitive(t.end(), Vec3::Zero(), 0.2, 3, 3, 0.5)));
    FlatState nan;
    nan.yaw = std::nan("");
    EXPECT_THROW(Trajectory(3, 3, nan), std::invalid_argument);
}
