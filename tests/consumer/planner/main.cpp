// Uses the installed planner room alone: LatticePlanner on a 2-D jerk-control setup with its own
// validity predicate (a wall with an opening), through OMPL's control::SimpleSetup. Exits 0 with
// an exact solution whose control path passes PathControl::check().
#include <flatlattice/ompl/FlatGoal.h>
#include <flatlattice/ompl/FlatStatePropagator.h>
#include <flatlattice/ompl/FlatStateSpace.h>
#include <flatlattice/planner/LatticePlanner.h>
#include <ompl/base/ScopedState.h>
#include <ompl/control/SimpleSetup.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <iostream>
#include <memory>

int main()
{
    using namespace flatlattice;
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    auto space = std::make_shared<FlatStateSpace>(2, 3, FlatLimits{4.0, 8.0, 40.0});
    space->setPositionBounds(Vec3(0, -3, 0), Vec3(8, 3, 0));
    auto si = makeFlatControlSpaceInformation(space, 20.0, 20.0, 0.05);
    ompl::control::SimpleSetup ss(si);
    ss.setStateValidityChecker(
        [&](const ompl::base::State *s)
        {
            const Vec3 p = space->getPosition(s);
            return si->satisfiesBounds(s) && (std::abs(p.x() - 4.0) > 0.2 || std::abs(p.y()) < 0.8);
        });
    FlatState start, goal;
    start.p() = Vec3(1, 1.5, 0);
    goal.p() = Vec3(7, -1.5, 0);
    ompl::base::ScopedState<> s(space);
    space->setFlatState(s.get(), start);
    ss.setStartState(s);
    ss.setGoal(std::make_shared<FlatGoalRegion>(si, goal, 0.3, 1.0));
    auto planner = std::make_shared<LatticePlanner>(si);
    planner->setTau(0.2);
    planner->setUMax(20.0);
    planner->setMaxExpansions(100000);
    ss.setPlanner(planner);
    ss.setup();
    const ompl::base::PlannerStatus status = ss.solve(30.0);
    const bool checked = ss.haveExactSolutionPath() && ss.getSolutionPath().check();
    std::cout << "planner consumer: " << status.asString() << ", " << planner->expansions() << " expansions, "
              << (checked ? "checked" : "not checked") << "\n";
    return status == ompl::base::PlannerStatus::EXACT_SOLUTION && checked ? 0 : 1;
}
