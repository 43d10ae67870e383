#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/ompl/OmplPaths.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <memory>
#include <stdexcept>

using flatlattice::Trajectory;
using flatlattice::Vec3;
using flatlattice::test::randomTrajectory;

TEST(OmplPaths, TrajectoriesConvertToPathsThatOmplChecks)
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
        const auto geometric = flatlattice::toPathGeometric(traj, si, 0.05);
        EXPECT_TRUE(geometric.check());
        EXPECT_EQ(geometric.getStateCount(), 1u + 6u * 8u);
        EXPECT_LT((space->getPosition(geometric.getState(geometric.getStateCount() - 1)) - traj.end().p()).norm(),
                  1e-12);

        auto csi = flatlattice::makeFlatControlSpaceInformation(space, 3.0, 3.0, 0.1);
        csi->setStateValidityChecker([&](const ompl::base::State *s) { return csi->satisfiesBounds(s); });
        csi->setup();
        const auto control = flatlattice::toPathControl(traj, csi);
        EXPECT_EQ(control.getControlCount(), 6u);
        EXPECT_TRUE(control.check());
        auto coarse = flatlattice::makeFlatControlSpaceInformation(space, 3.0, 3.0, 0.3);
        coarse->setup();
        EXPECT_THROW(flatlattice::toPathControl(traj, coarse), std::invalid_argument);
    }
    // position-only paths into a plain RealVectorStateSpace
    auto rv = std::make_shared<ompl::base::RealVectorStateSpace>(2);
    rv->setBounds(-50, 50);
    auto si = std::make_shared<ompl::base::SpaceInformation>(rv);
    si->setStateValidityChecker([](const ompl::base::State *) { return true; });
    si->setup();
    const Trajectory planar = randomTrajectory(rng, 2, 2, 3, 0.5);
    const auto path = flatlattice::toPathGeometric(planar, si, 0.1);
    EXPECT_TRUE(path.check());
    const Trajectory spatial = randomTrajectory(rng, 3, 2, 3, 0.5);
    EXPECT_THROW(flatlattice::toPathGeometric(spatial, si, 0.1), std::invalid_argument);
}

TEST(OmplPaths, AYawIsCarriedWhereThePathsCanHoldIt)
{
    auto space = std::make_shared<flatlattice::FlatStateSpace>(3, 1, flatlattice::FlatLimits{}, true);
    space->setPositionBounds(Vec3(-10, -10, -10), Vec3(10, 10, 10));
    auto si = std::make_shared<ompl::base::SpaceInformation>(space);
    si->setStateValidityChecker([](const ompl::base::State *) { return true; });
    si->setup();
    // a turning trajectory: its dense geometric path holds the yaw, wrapped; flown back at a
    // speed it turns along each segment to the next state's yaw by the shorter arc
    flatlattice::FlatState start;
    start.yaw = 2.8;
    Trajectory t(3, 1, start);
    t.append(Vec3(1, 0, 0), 0.5, 0.8);
    t.append(Vec3(0, 1, 0), 0.5, 0.4);
    const ompl::geometric::PathGeometric path = flatlattice::toPathGeometric(t, si, 0.05);
    EXPECT_NEAR(flatlattice::wrapAngle(space->getFlatState(path.getState(path.getStateCount() - 1)).yaw - t.end().yaw),
                0.0, 1e-12);
    const Trajectory back = flatlattice::trajectoryOfGeometricPath(path, 1.0);
    EXPECT_NEAR(flatlattice::wrapAngle(back.end().yaw - t.end().yaw), 0.0, 1e-9);
    EXPECT_NEAR(back.duration(), 1.0, 1e-9);
    EXPECT_NEAR(back.maxYawRate(), 0.8, 1e-9);  // the first segment's turn over its time at 1 m/s
    // two states at one position with different yaws have no timing at a speed
    ompl::geometric::PathGeometric spin(si);
    ompl::base::ScopedState<flatlattice::FlatStateSpace> s(space);
    space->setFlatState(s.get(), start);
    spin.append(s.get());
    start.yaw = 1.0;
    space->setFlatState(s.get(), start);
    spin.append(s.get());
    EXPECT_THROW((void)flatlattice::trajectoryOfGeometricPath(spin, 1.0), std::invalid_argument);
    // controls of the position's input only: a turning trajectory has no control path, and a
    // control path whose states turn the yaw is not one of FlatStatePropagator
    auto csi = flatlattice::makeFlatControlSpaceInformation(space, 2.0, 2.0, 0.1, 1, 10);
    EXPECT_THROW((void)flatlattice::toPathControl(t, csi), std::invalid_argument);
    Trajectory held(3, 1, t.start());
    held.append(Vec3(1, 0, 0), 0.5);
    ompl::control::PathControl controls = flatlattice::toPathControl(held, csi);
    EXPECT_EQ(flatlattice::trajectoryOfControlPath(controls).end().yaw, 2.8);
    flatlattice::FlatState turned = space->getFlatState(controls.getState(1));
    turned.yaw += 0.5;
    space->setFlatState(controls.getState(1), turned);
    EXPECT_THROW((void)flatlattice::trajectoryOfControlPath(controls), std::invalid_argument);
    // with the yaw rate among the controls a turning trajectory has its control path, which
    // PathControl::check() propagates, and which gives it back bit for bit
    auto turning = flatlattice::makeFlatControlSpaceInformation(space, 2.0, 2.0, 0.1, 1, 10, 1.0);
    turning->setStateValidityChecker([](const ompl::base::State *) { return true; });
    turning->setup();
    ompl::control::PathControl turningControls = flatlattice::toPathControl(t, turning);
    EXPECT_TRUE(turningControls.check());
    const Trajectory again = flatlattice::trajectoryOfControlPath(turningControls);
    ASSERT_EQ(again.size(), t.size());
    for (std::size_t i = 0; i < t.size(); ++i)
    {
        EXPECT_EQ(again.primitives()[i].yawRate(), t.primitives()[i].yawRate());
        EXPECT_EQ(again.primitives()[i].input(), t.primitives()[i].input());
    }
    EXPECT_NEAR(flatlattice::wrapAngle(again.end().yaw - t.end().yaw), 0.0, 1e-12);
    // a yaw-rate bound on a space without yaw
    auto plain = std::make_shared<flatlattice::FlatStateSpace>(3, 1);
    EXPECT_THROW(flatlattice::makeFlatControlSpaceInformation(plain, 2.0, 2.0, 0.1, 1, 10, 1.0), std::invalid_argument);
}
