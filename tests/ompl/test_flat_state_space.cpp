#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/FlatStateSpace.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace ob = ompl::base;
using flatlattice::FlatLimits;
using flatlattice::FlatState;
using flatlattice::FlatStateSpace;
using flatlattice::Vec3;

namespace
{
    std::shared_ptr<FlatStateSpace> makeSpace(unsigned int dim, unsigned int order)
    {
        auto space = std::make_shared<FlatStateSpace>(dim, order, FlatLimits{2.0, 3.0, 4.0});
        space->setPositionBounds(Vec3(-1.0, -2.0, 0.0), Vec3(4.0, 2.0, 3.0));
        return space;
    }
}  // namespace

class FlatStateSpaceAll : public ::testing::TestWithParam<std::tuple<unsigned int, unsigned int>>
{
};

TEST_P(FlatStateSpaceAll, PassesOmplSanityChecks)
{
    const auto [dim, order] = GetParam();
    auto space = makeSpace(dim, order);
    space->setup();
    EXPECT_NO_THROW(space->sanityChecks());
    EXPECT_EQ(space->getDimension(), dim * order);
    // getValueAddressAtIndex addresses every value, in [p, v, a, j] order
    ob::ScopedState<FlatStateSpace> s(space);
    for (unsigned int i = 0; i < dim * order; ++i)
    {
        ASSERT_NE(space->getValueAddressAtIndex(s.get(), i), nullptr);
        *space->getValueAddressAtIndex(s.get(), i) = i + 1.0;
    }
    EXPECT_EQ(space->getValueAddressAtIndex(s.get(), dim * order), nullptr);
    for (unsigned int m = 0; m < order; ++m)
        for (unsigned int i = 0; i < dim; ++i)
            EXPECT_EQ(space->getDerivative(s.get(), m)[i], m * dim + i + 1.0);
}

TEST_P(FlatStateSpaceAll, TypedAccessorsRoundTripAndBoundsFollowLimits)
{
    const auto [dim, order] = GetParam();
    auto space = makeSpace(dim, order);
    space->setup();
    flatlattice::test::Random rng;
    ob::ScopedState<FlatStateSpace> s(space);
    FlatState in = rng.state(order, dim, 1.0);
    space->setFlatState(s.get(), in);
    const FlatState out = space->getFlatState(s.get());
    EXPECT_TRUE(out.equalTo(in, order));
    EXPECT_TRUE(space->satisfiesBounds(s.get()) || in.p().minCoeff() < 0.0);
    if (order >= 2)
    {
        space->setDerivative(s.get(), 0, Vec3(1.0, 0.0, 1.0));
        space->setDerivative(s.get(), 1, Vec3(0.0, 2.5, 0.0));  // above the velocity limit 2
        EXPECT_FALSE(space->satisfiesBounds(s.get()));
        space->setDerivative(s.get(), 1, Vec3(0.0, 1.5, 0.0));
        EXPECT_TRUE(space->satisfiesBounds(s.get()));
    }
    // samples respect all bounds
    auto sampler = space->allocDefaultStateSampler();
    for (int i = 0; i < 1000; ++i)
    {
        sampler->sampleUniform(s.get());
        ASSERT_TRUE(space->satisfiesBounds(s.get()));
    }
    // the default projection is the position
    auto proj = space->getDefaultProjection();
    ASSERT_EQ(proj->getDimension(), dim);
    Eigen::VectorXd x(dim);
    proj->project(s.get(), x);
    for (unsigned int i = 0; i < dim; ++i)
        EXPECT_EQ(x[i], space->getPosition(s.get())[i]);
    EXPECT_TRUE(space->hasProjection("position"));
}

INSTANTIATE_TEST_SUITE_P(DimsAndOrders, FlatStateSpaceAll,
                         ::testing::Combine(::testing::Values(2u, 3u), ::testing::Values(1u, 2u, 3u, 4u)));

TEST(FlatStateSpace, ReadsAndWritesPlainRealVectorStates)
{
    auto rv = std::make_shared<ob::RealVectorStateSpace>(3);
    EXPECT_EQ(flatlattice::flatDimensionOf(rv.get()), 3u);
    EXPECT_EQ(flatlattice::flatDimensionOf(std::make_shared<ob::RealVectorStateSpace>(4).get()), 0u);
    ob::ScopedState<> s(rv);
    FlatState f;
    f.p() = Vec3(1.0, 2.0, 3.0);
    f.v() = Vec3(9.0, 9.0, 9.0);
    flatlattice::writeFlatState(rv.get(), f, s.get());
    const FlatState back = flatlattice::readFlatState(rv.get(), s.get());
    EXPECT_EQ(back.p(), f.p());
    EXPECT_EQ(back.v(), Vec3::Zero());
    auto so2 = std::make_shared<ob::RealVectorStateSpace>(1);
    ob::ScopedState<> t(so2);
    EXPECT_THROW(flatlattice::readFlatState(so2.get(), t.get()), std::invalid_argument);
}

TEST(FlatStateSpace, StatesMadeTogetherAreIndependentAndFreedOneByOne)
{
    // Oracle: the same values written to states made one by one. Each state of a block holds its
    // own values (no overlap), copies and distances work as on single states, and freeing them in a
    // random order, interleaved with single states, releases the block once (the sanitizer build
    // reports a leak, a double free or a use after free).
    auto space = makeSpace(3, 3);
    flatlattice::test::Random rng(77);
    for (std::size_t n : {std::size_t{1}, std::size_t{2}, std::size_t{37}, std::size_t{1000}})
    {
        std::vector<ob::State *> pooled, single;
        space->allocStates(n, pooled);
        ASSERT_EQ(pooled.size(), n);
        std::vector<FlatState> values(n);
        for (std::size_t i = 0; i < n; ++i)
        {
            values[i] = rng.state(3, 3, 2.0);
            space->setFlatState(pooled[i], values[i]);
            single.push_back(space->allocState());
            space->setFlatState(single.back(), values[i]);
        }
        for (std::size_t i = 0; i < n; ++i)
        {
            EXPECT_TRUE(space->equalStates(pooled[i], single[i])) << "state " << i << " of " << n;
            EXPECT_EQ(space->distance(pooled[i], pooled[(i + 1) % n]), space->distance(single[i], single[(i + 1) % n]));
        }
        ob::State *copy = space->cloneState(pooled[n / 2]);
        EXPECT_TRUE(space->equalStates(copy, single[n / 2]));
        space->freeState(copy);
        std::vector<ob::State *> all = pooled;
        all.insert(all.end(), single.begin(), single.end());
        for (std::size_t i = all.size(); i > 1; --i)
            std::swap(all[i - 1], all[static_cast<std::size_t>(rng.integer(0, static_cast<int>(i) - 1))]);
        for (ob::State *st : all)
            space->freeState(st);
    }
    std::vector<ob::State *> none;
    space->allocStates(0, none);
    EXPECT_TRUE(none.empty());
}

TEST(FlatStateSpace, RejectsBadArguments)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_THROW(FlatStateSpace(1, 2), std::invalid_argument);
    EXPECT_THROW(FlatStateSpace(4, 2), std::invalid_argument);
    EXPECT_THROW(FlatStateSpace(3, 0), std::invalid_argument);
    EXPECT_THROW(FlatStateSpace(3, 5), std::invalid_argument);
    EXPECT_THROW(FlatStateSpace(3, 2, FlatLimits{0.0, 1.0, 1.0}), std::invalid_argument);
    EXPECT_THROW(FlatStateSpace(3, 2, FlatLimits{1.0, -1.0, 1.0}), std::invalid_argument);
    EXPECT_THROW(FlatStateSpace(3, 2, FlatLimits{1.0, 1.0, nan}), std::invalid_argument);
    EXPECT_THROW(FlatStateSpace(3, 2, FlatLimits{inf, 1.0, 1.0}), std::invalid_argument);
    FlatStateSpace space(3, 3);
    EXPECT_THROW(space.setPositionBounds(Vec3(0, 0, 0), Vec3(1, nan, 1)), std::invalid_argument);
    EXPECT_THROW(space.setPositionBounds(Vec3(0, 0, 0), Vec3(1, 0, 1)), std::invalid_argument);
    EXPECT_THROW(space.setPositionBounds(Vec3(0, 0, -inf), Vec3(1, 1, 1)), std::invalid_argument);
    EXPECT_THROW(space.setPositionBounds(ob::RealVectorBounds(2)), std::invalid_argument);
    EXPECT_THROW(space.setLimits(FlatLimits{1.0, 1.0, 0.0}), std::invalid_argument);
    EXPECT_THROW(space.getLimit(4), std::invalid_argument);
    ob::ScopedState<FlatStateSpace> s(std::make_shared<FlatStateSpace>(3, 2));
    EXPECT_THROW(space.getDerivative(s.get(), 3), std::invalid_argument);
    try
    {
        FlatStateSpace(3, 2, FlatLimits{1.0, -7.0, 1.0});
        FAIL();
    }
    catch (const std::invalid_argument &e)
    {
        EXPECT_NE(std::string(e.what()).find("acceleration limit"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("-7"), std::string::npos);
    }
}

TEST(FlatStateSpace, ProblemDefinitionFromFlatStates)
{
    for (unsigned int order : {1u, 3u})
    {
        auto space = std::make_shared<FlatStateSpace>(3, order);
        auto si = std::make_shared<ompl::base::SpaceInformation>(space);
        FlatState s, g;
        s.p() = Vec3(1, 2, 3);
        s.v() = Vec3(0.5, 0, 0);
        g.p() = Vec3(-1, 0, 2);
        const auto pdef = flatlattice::makeProblemDefinition(si, s, g, 0.25);
        ASSERT_EQ(pdef->getStartStateCount(), 1u);
        EXPECT_TRUE(space->getFlatState(pdef->getStartState(0)).equalTo(s, order));
        const auto *goal = pdef->getGoal()->as<ompl::base::GoalState>();
        EXPECT_TRUE(space->getFlatState(goal->getState()).equalTo(g, order));
        EXPECT_DOUBLE_EQ(goal->getThreshold(), 0.25);
    }
    auto plain = std::make_shared<ompl::base::SpaceInformation>(std::make_shared<ompl::base::RealVectorStateSpace>(5));
    EXPECT_THROW(flatlattice::makeProblemDefinition(plain, FlatState{}, FlatState{}, 0.1), std::invalid_argument);
}

TEST(FlatStateSpace, AYawFollowsTheDerivativesWrappedWithinPi)
{
    constexpr double kPi = 3.14159265358979323846;
    for (unsigned int dim = 2; dim <= 3; ++dim)
        for (unsigned int order = 1; order <= 4; ++order)
        {
            auto space = std::make_shared<FlatStateSpace>(dim, order, FlatLimits{2.0, 3.0, 4.0}, true);
            space->setPositionBounds(Vec3(-1.0, -2.0, 0.0), Vec3(4.0, 2.0, 3.0));
            space->setup();
            EXPECT_NO_THROW(space->sanityChecks()) << dim << " " << order;
            ASSERT_TRUE(space->hasYaw());
            ASSERT_EQ(space->getDimension(), dim * order + 1);
            EXPECT_EQ(space->getDimensionName(dim * order), "yaw");
            EXPECT_EQ(space->getBounds().low[dim * order], -kPi);
            EXPECT_EQ(space->getBounds().high[dim * order], kPi);
            // the projection is still the position's
            EXPECT_EQ(space->getDefaultProjection()->getDimension(), dim);
            ob::ScopedState<FlatStateSpace> s(space);
            FlatState f;
            f.p() = Vec3(1.0, 0.5, dim == 3 ? 2.0 : 0.0);
            for (const double yaw : {0.0, 1.0, -3.0, 3.5, -7.0, 40.0})
            {
                f.yaw = yaw;
                space->setFlatState(s.get(), f);
                const double held = space->getFlatState(s.get()).yaw;
                EXPECT_LE(std::abs(held), kPi) << yaw;
                EXPECT_NEAR(std::remainder(held - yaw, 2.0 * kPi), 0.0, 1e-12) << yaw;
                EXPECT_TRUE(space->satisfiesBounds(s.get())) << yaw;
                EXPECT_EQ(flatlattice::readFlatState(space.get(), s.get()).yaw, held);
            }
        }
    // the propagator holds the yaw (its controls are the position's input)
    auto yawSpace = std::make_shared<FlatStateSpace>(3, 2, FlatLimits{2.0, 3.0, 4.0}, true);
    yawSpace->setPositionBounds(Vec3(-5, -5, -5), Vec3(5, 5, 5));
    auto csi = flatlattice::makeFlatControlSpaceInformation(yawSpace, 1.0, 1.0, 0.1, 1, 10);
    ob::ScopedState<FlatStateSpace> from(yawSpace), to(yawSpace);
    FlatState f0;
    f0.v() = Vec3(1, 0, 0);
    f0.yaw = 0.8;
    yawSpace->setFlatState(from.get(), f0);
    ompl::control::Control *u = csi->allocControl();
    double *values = u->as<ompl::control::RealVectorControlSpace::ControlType>()->values;
    values[0] = 0.5;
    values[1] = values[2] = 0.0;
    csi->getStatePropagator()->propagate(from.get(), u, 0.4, to.get());
    csi->freeControl(u);
    EXPECT_EQ(yawSpace->getFlatState(to.get()).yaw, 0.8);
    EXPECT_DOUBLE_EQ(yawSpace->getFlatState(to.get()).p().x(), 0.4 + 0.5 * 0.5 * 0.16);
    // with a yaw-rate bound the controls gain the yaw rate, last, and the propagator turns the
    // yaw at it (wrapped: 0.8 + 7 x 0.4 passes pi)
    auto turning = flatlattice::makeFlatControlSpaceInformation(yawSpace, 1.0, 1.0, 0.1, 1, 10, 8.0);
    EXPECT_EQ(turning->getControlSpace()->getDimension(), 4u);
    EXPECT_TRUE(flatlattice::controlsYawRate(*turning));
    EXPECT_FALSE(flatlattice::controlsYawRate(*csi));
    const auto &bounds = turning->getControlSpace()->as<ompl::control::RealVectorControlSpace>()->getBounds();
    EXPECT_EQ(bounds.low[3], -8.0);
    EXPECT_EQ(bounds.high[3], 8.0);
    u = turning->allocControl();
    values = u->as<ompl::control::RealVectorControlSpace::ControlType>()->values;
    values[0] = 0.5;
    values[1] = values[2] = 0.0;
    values[3] = 7.0;
    turning->getStatePropagator()->propagate(from.get(), u, 0.4, to.get());
    turning->freeControl(u);
    EXPECT_NEAR(yawSpace->getFlatState(to.get()).yaw, flatlattice::wrapAngle(0.8 + 7.0 * 0.4), 1e-12);
    EXPECT_DOUBLE_EQ(yawSpace->getFlatState(to.get()).p().x(), 0.4 + 0.5 * 0.5 * 0.16);
    for (const double bad : {-1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()})
        EXPECT_THROW(flatlattice::makeFlatControlSpaceInformation(yawSpace, 1.0, 1.0, 0.1, 1, 10, bad),
                     std::invalid_argument);
    // without yaw the states hold none and read 0
    auto plain = makeSpace(3, 2);
    EXPECT_FALSE(plain->hasYaw());
    ob::ScopedState<FlatStateSpace> s(plain);
    FlatState f;
    f.yaw = 1.0;
    plain->setFlatState(s.get(), f);
    EXPECT_EQ(plain->getFlatState(s.get()).yaw, 0.0);
}
