// OmplCompat.h on the OMPL at hand, and that OMPL is the one configured: the headers compiled
// against and the libompl this process runs with (from /proc/self/maps) are CMake's.
#include "ompl/OmplCompat.h"

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

namespace ob = ompl::base;
namespace oc = ompl::control;

TEST(OmplCompat, CompiledAgainstTheConfiguredOmpl)
{
    EXPECT_STREQ(flatlattice::detail::kOmplVersion, FLATLATTICE_EXPECTED_OMPL_VERSION);
    std::printf("compiled against OMPL %s (configured: %s)\n", flatlattice::detail::kOmplVersion,
                FLATLATTICE_EXPECTED_OMPL_VERSION);
}

TEST(OmplCompat, RunsWithTheConfiguredLibompl)
{
    // a use of the library, so that it is loaded whatever the linker's --as-needed
    const auto space = std::make_shared<ob::RealVectorStateSpace>(1);
    EXPECT_EQ(space->getDimension(), 1u);
    std::ifstream maps("/proc/self/maps");
    std::string line, loaded;
    while (std::getline(maps, line))
    {
        const auto slash = line.find('/');
        if (slash != std::string::npos && line.find("/libompl.so", slash) != std::string::npos)
        {
            loaded = line.substr(slash);
            break;
        }
    }
    ASSERT_FALSE(loaded.empty()) << "no libompl in /proc/self/maps";
    EXPECT_EQ(std::filesystem::canonical(loaded).string(),
              std::filesystem::canonical(FLATLATTICE_EXPECTED_OMPL_LIBRARY).string());
    std::printf("running with %s (configured: %s)\n", loaded.c_str(), FLATLATTICE_EXPECTED_OMPL_LIBRARY);
}

TEST(OmplCompat, ExhaustedStatusFollowsTheVersion)
{
    const ob::PlannerStatus status = flatlattice::detail::exhaustedStatus();
#if OMPL_VERSION_VALUE >= 1006000
    EXPECT_EQ(status, ob::PlannerStatus::INFEASIBLE);
#else
    EXPECT_EQ(status, ob::PlannerStatus::ABORT);
#endif
    EXPECT_TRUE(flatlattice::detail::isExhausted(status));
    EXPECT_FALSE(flatlattice::detail::isExhausted(ob::PlannerStatus::TIMEOUT));
    EXPECT_FALSE(flatlattice::detail::isExhausted(ob::PlannerStatus::EXACT_SOLUTION));
    EXPECT_EQ(flatlattice::detail::solutionCostIsComputed, OMPL_MAJOR_VERSION >= 2);
}

namespace
{
    // x' = u on the line, |u| <= 1: steering from a to b is u = sign(b - a) for |b - a| seconds.
    class LineSteering : public flatlattice::detail::SteeringStatePropagator
    {
    public:
        using flatlattice::detail::SteeringStatePropagator::SteeringStatePropagator;
        void propagate(const ob::State *state, const oc::Control *control, double duration,
                       ob::State *result) const override
        {
            const double u = control->as<oc::RealVectorControlSpace::ControlType>()->values[0];
            result->as<ob::RealVectorStateSpace::StateType>()->values[0] =
                state->as<ob::RealVectorStateSpace::StateType>()->values[0] + u * duration;
        }
        bool steerTo(const ob::State *from, const ob::State *to, oc::Control *result, double &duration) const override
        {
            const double d = to->as<ob::RealVectorStateSpace::StateType>()->values[0] -
                             from->as<ob::RealVectorStateSpace::StateType>()->values[0];
            if (std::abs(d) > 5.0)
                return false;  // out of reach, for the test
            result->as<oc::RealVectorControlSpace::ControlType>()->values[0] = d < 0.0 ? -1.0 : 1.0;
            duration = std::abs(d);
            return true;
        }
    };
}  // namespace

TEST(OmplCompat, SteeringPropagatorOverridesTheVersionsSteer)
{
    auto space = std::make_shared<ob::RealVectorStateSpace>(1);
    space->setBounds(-10.0, 10.0);
    auto cspace = std::make_shared<oc::RealVectorControlSpace>(space, 1);
    cspace->setBounds(ob::RealVectorBounds(1));
    auto si = std::make_shared<oc::SpaceInformation>(space, cspace);
    auto propagator = std::make_shared<LineSteering>(si);
    si->setStatePropagator(propagator);
    si->setup();
    // through the base class, as a planner calls it
    const oc::StatePropagator &base = *propagator;
    EXPECT_TRUE(base.canSteer());
    ob::ScopedState<ob::RealVectorStateSpace> a(space), b(space), far(space);
    a[0] = 1.0;
    b[0] = -1.5;
    far[0] = 9.0;
    oc::Control *u = si->allocControl();
    EXPECT_DOUBLE_EQ(flatlattice::detail::steerDuration(base, a.get(), b.get(), u), 2.5);
    EXPECT_DOUBLE_EQ(u->as<oc::RealVectorControlSpace::ControlType>()->values[0], -1.0);
    EXPECT_LT(flatlattice::detail::steerDuration(base, b.get(), far.get(), u), 0.0);
    si->freeControl(u);
}
