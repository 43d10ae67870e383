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
