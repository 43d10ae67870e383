#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/ompl/OmplPaths.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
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
