#include "flatlattice/core/ControlSet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <tuple>

using flatlattice::ControlSet;

TEST(ControlSet, GridValuesAndSizes)
{
    const ControlSet u2(2, 1.5, 2);
    EXPECT_EQ(u2.size(), 25u);
    const ControlSet u3(3, 40.0, 2, 20.0);
    EXPECT_EQ(u3.size(), 125u);
    std::set<std::tuple<double, double, double>> values;
    for (std::size_t i = 0; i < u3.size(); ++i)
    {
        const auto &u = u3[i];
        const auto &g = u3.gridCoordinates(i);
        EXPECT_DOUBLE_EQ(u.x(), 40.0 * g.x() / 2.0);
        EXPECT_DOUBLE_EQ(u.y(), 40.0 * g.y() / 2.0);
        EXPECT_DOUBLE_EQ(u.z(), 20.0 * g.z() / 2.0);
        EXPECT_LE(std::abs(u.z()), 20.0);
        values.insert({u.x(), u.y(), u.z()});
    }
    EXPECT_EQ(values.size(), 125u);  // all distinct
    EXPECT_EQ(values.count({40.0, -40.0, 20.0}), 1u);
    for (std::size_t i = 0; i < u2.size(); ++i)
        EXPECT_EQ(u2[i].z(), 0.0);
    EXPECT_DOUBLE_EQ(u3.step().z(), 10.0);
}

TEST(ControlSet, RejectsBadArguments)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_THROW(ControlSet(1, 1.0, 1), std::invalid_argument);
    EXPECT_THROW(ControlSet(4, 1.0, 1), std::invalid_argument);
    EXPECT_THROW(ControlSet(3, 0.0, 1), std::invalid_argument);
    EXPECT_THROW(ControlSet(3, -1.0, 1), std::invalid_argument);
    EXPECT_THROW(ControlSet(3, nan, 1), std::invalid_argument);
    EXPECT_THROW(ControlSet(3, inf, 1), std::invalid_argument);
    EXPECT_THROW(ControlSet(3, 1.0, 0), std::invalid_argument);
    EXPECT_THROW(ControlSet(3, 1.0, 51), std::invalid_argument);  // more than 101^3 inputs
    EXPECT_THROW(ControlSet(3, 1.0, 1, 0.0), std::invalid_argument);
    EXPECT_THROW(ControlSet(3, 1.0, 1, nan), std::invalid_argument);
    try
    {
        ControlSet(3, -2.5, 1);
        FAIL();
    }
    catch (const std::invalid_argument &e)
    {
        EXPECT_NE(std::string(e.what()).find("u_max"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("-2.5"), std::string::npos);
    }
}

TEST(ControlSet, YawRatesTurnByWholeFractionsOfATurn)
{
    constexpr double kTwoPi = 6.283185307179586476925;
    const ControlSet u(3, 2.0, 1);
    EXPECT_FALSE(u.hasYaw());
    EXPECT_EQ(u.yawRate(5), 0.0);
    EXPECT_EQ(u.yawCoordinate(5), 0);
    // 1.5 rad/s for 0.2 s is 0.3 rad: 2 pi / 0.3 = 20.9 steps, so 21 of 2 pi / 21 each
    const ControlSet y = u.withYaw(1.5, 1, 0.2);
    ASSERT_TRUE(y.hasYaw());
    EXPECT_EQ(y.size(), 3 * u.size());
    EXPECT_EQ(y.yawStepsPerTurn(), 21);
    EXPECT_NEAR(y.yawStep() * 0.2 * 21, kTwoPi, 1e-12);
    EXPECT_LE(y.yawRateMax(), 1.5);
    EXPECT_GT(y.yawRateMax(), 1.49);
    for (std::size_t i = 0; i < y.size(); ++i)
    {
        // each input of position beside every yaw rate, the yaw rate varying fastest
        EXPECT_EQ(y[i], u[i / 3]) << i;
        EXPECT_EQ(y.gridCoordinates(i), u.gridCoordinates(i / 3)) << i;
        EXPECT_EQ(y.yawCoordinate(i), static_cast<int>(i % 3) - 1) << i;
        EXPECT_EQ(y.yawRate(i), y.yawStep() * y.yawCoordinate(i)) << i;
    }
    // whole: pi/2 rad/s for 0.2 s turns a twentieth of a turn, at exactly the limit
    const ControlSet whole = u.withYaw(kTwoPi / 4.0, 2, 0.2);
    EXPECT_EQ(whole.yawStepsPerTurn(), 40);
    EXPECT_EQ(whole.size(), 5 * u.size());
    EXPECT_NEAR(whole.yawRateMax(), kTwoPi / 4.0, 1e-15);
    // refused: twice, bad numbers, half a turn per primitive or more
    EXPECT_THROW((void)y.withYaw(1.5, 1, 0.2), std::invalid_argument);
    for (const double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()})
    {
        EXPECT_THROW((void)u.withYaw(bad, 1, 0.2), std::invalid_argument) << bad;
        EXPECT_THROW((void)u.withYaw(1.5, 1, bad), std::invalid_argument) << bad;
    }
    EXPECT_THROW((void)u.withYaw(1.5, 0, 0.2), std::invalid_argument);
    EXPECT_THROW((void)u.withYaw(1.5, 51, 0.2), std::invalid_argument);
    EXPECT_THROW((void)u.withYaw(16.0, 1, 0.2), std::invalid_argument);  // 3.2 rad per primitive
    EXPECT_NO_THROW((void)u.withYaw(15.0, 1, 0.2));                      // 3.0 rad
}
