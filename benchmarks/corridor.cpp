// The authors' 2-D corridor demo with their settings, run by LatticePlanner.
//
// Acceleration control, U = {-0.5, 0, 0.5}^2, tau = 1, v_max = a_max = 1, rho = 10, position
// tolerance 0.5, start at rest (motion_primitive_library's test_planner_2d). Prints expansions,
// cost and time per run for A* (epsilon = 1) and Dijkstra (epsilon = 0), with the grid checked per
// sampled state through a plain StateValidityChecker and with GridValidityChecker's certified
// whole-primitive check (its footprint cache filled by the first solve and reused by the others); the goal as a
// Euclidean ball and, as the authors' library tests it, per axis.
//   flatlattice-corridor MAP.yaml [runs [variant [spacing]]]
// variant 1-6 runs only that one (0: all), e.g. to profile; spacing: metres of path between checked
// positions (default half a cell).
#include <flatlattice/collision/GridValidityChecker.h>
#include <flatlattice/collision/OccupancyGrid.h>
#include <flatlattice/ompl/FlatStateSpace.h>
#include <flatlattice/planner/LatticePlanner.h>

#include "Queries.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace ob = ompl::base;

int main(int argc, char **argv)
{
    try
    {
        if (argc < 2 || argc > 5)
            throw std::invalid_argument("usage: flatlattice-corridor MAP.yaml [runs [variant [spacing]]]");
        const int runs = argc >= 3 ? std::stoi(argv[2]) : 20;
        const int only = argc >= 4 ? std::stoi(argv[3]) : 0;
        if (runs < 1)
            throw std::invalid_argument("runs must be >= 1");
        int variant = 0;
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        const auto t0 = std::chrono::steady_clock::now();
        const auto grid = std::make_shared<flatlattice::OccupancyGrid>(flatlattice::OccupancyGrid::load(argv[1]));
        const double loadTime = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

        auto space = std::make_shared<flatlattice::FlatStateSpace>(
            2, 2, flatlattice::FlatLimits{1.0, 1.0, 1.0, flatlattice::LimitNorm::Infinity});
        space->setPositionBounds(grid->origin(), grid->upper());
        // per state: check states at most half a cell apart along each primitive
        auto perState = std::make_shared<ob::SpaceInformation>(space);
        perState->setStateValidityChecker([&](const ob::State *s) { return !grid->blocked(space->getPosition(s)); });
        flatlattice::GridCheckSettings gridSettings;
        gridSettings.spacing = argc == 5 ? std::stod(argv[4]) : 0.5 * grid->resolution();
        perState->setStateValidityCheckingResolution(gridSettings.spacing / perState->getMaximumExtent());
        perState->setup();
        // whole primitive: the same spacing (GridCheckSettings' default, half a cell). Its space is
        // its own: OMPL keeps the checking resolution on the space, and the per-state variant's
        // would make this variant's returned path some ten times denser than OMPL's default
        auto wholeSpace = std::make_shared<flatlattice::FlatStateSpace>(
            2, 2, flatlattice::FlatLimits{1.0, 1.0, 1.0, flatlattice::LimitNorm::Infinity});
        wholeSpace->setPositionBounds(grid->origin(), grid->upper());
        auto whole = std::make_shared<ob::SpaceInformation>(wholeSpace);
        whole->setStateValidityChecker(std::make_shared<flatlattice::GridValidityChecker>(whole, grid, gridSettings));
        whole->setup();

        std::printf("corridor: %d x %d cells at %.2f m, %zu occupied, loaded in %.3f s\n", grid->cells().x(),
                    grid->cells().y(), grid->resolution(), grid->occupiedCount(), loadTime);
        struct Variant
        {
            const char *check;
            ob::SpaceInformationPtr si;
            int goalNorm;  // 2: Euclidean goal ball; 0: per axis, as the authors' library tests its goal
        };
        const std::vector<Variant> variants{{"per-state checker, goal ball", perState, 2},
                                            {"GridValidityChecker, goal ball", whole, 2},
                                            {"GridValidityChecker, per-axis goal", whole, 0}};
        for (const Variant &variant_ : variants)
            for (double epsilon : {1.0, 0.0})
            {
                const char *checkName = variant_.check;
                const auto &si = variant_.si;
                if (++variant != only && only != 0)
                    continue;
                std::vector<double> times;
                unsigned long long expansions = 0;
                double cost = 0.0;
                for (int r = 0; r < runs; ++r)
                {
                    flatlattice::LatticePlanner planner(si);
                    const auto pdef = flatlattice::bench::corridorQuery(si, *grid, planner);
                    planner.setEpsilon(epsilon);
                    planner.setAnytime(false);
                    planner.setGoalPositionNorm(variant_.goalNorm);
                    planner.setup();
                    const auto a = std::chrono::steady_clock::now();
                    const auto status = planner.solve(ob::plannerNonTerminatingCondition());
                    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
                    if (status != ob::PlannerStatus::EXACT_SOLUTION)
                        throw std::runtime_error("no solution: " + status.asString());
                    expansions = planner.expansions();
                    cost = planner.getTrajectory()->cost(10.0);
                }
                // the first solve fills the checker's footprint cache, which later ones (the same
                // checker) reuse: it is reported apart
                const double first = times.front();
                std::sort(times.begin(), times.end());
                std::printf(
                    "%s, epsilon %.0f: expansions %llu, cost %.4f, solve time median %.3f ms (min %.3f, max %.3f) over "
                    "%d runs; first %.3f ms\n",
                    checkName, epsilon, expansions, cost, 1e3 * times[times.size() / 2], 1e3 * times.front(),
                    1e3 * times.back(), runs, 1e3 * first);
            }
        return 0;
    }
    catch (const std::exception &e)
    {
        std::cerr << "flatlattice-corridor: " << e.what() << "\n";
        return 2;
    }
}
