/// @file OmplTestUtil.h
/// @brief Test helpers that need OMPL's control layer: a FlatStateSpace's SpaceInformation.
#pragma once

#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/FlatStateSpace.h"

#include <ompl/control/SpaceInformation.h>

namespace flatlattice::test
{
    inline FlatStateSpace *flat(const ompl::base::SpaceInformationPtr &si)
    {
        return si->getStateSpace()->as<FlatStateSpace>();
    }

    /// A control SpaceInformation of the given order in 3-D (limits 10, 20, 100; bounds +-50 m),
    /// every state valid, input bound `bound` per axis, propagation step `step`.
    inline ompl::control::SpaceInformationPtr controlSi(unsigned int order, double bound, double step)
    {
        auto space = std::make_shared<FlatStateSpace>(3, order, FlatLimits{10.0, 20.0, 100.0});
        space->setPositionBounds(Vec3(-50, -50, -50), Vec3(50, 50, 50));
        auto si = makeFlatControlSpaceInformation(space, bound, bound, step);
        si->setStateValidityChecker([](const ompl::base::State *) { return true; });
        si->setup();
        return si;
    }
}  // namespace flatlattice::test
