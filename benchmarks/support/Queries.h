/// @file Queries.h
/// @brief The authors' demo queries, shared by the benchmark programs.
#pragma once

#include <flatlattice/collision/OccupancyGrid.h>
#include <flatlattice/ompl/FlatStateSpace.h>
#include <flatlattice/planner/LatticePlanner.h>

namespace flatlattice::bench
{
    /// The 2-D corridor (motion_primitive_library's test_planner_2d): start and goal from the map,
    /// position tolerance 0.5, start at rest; acceleration control, U = {-0.5, 0, 0.5}^2, tau = 1,
    /// rho = 10 (v_max = a_max = 1 come from the state space). Sets the planner's problem.
    inline ompl::base::ProblemDefinitionPtr corridorQuery(const ompl::base::SpaceInformationPtr &si,
                                                          const OccupancyGrid &grid, LatticePlanner &planner)
    {
        FlatState s, g;
        s.p() = grid.start();
        g.p() = grid.goal();
        auto pdef = makeProblemDefinition(si, s, g, 0.5);
        planner.setTau(1.0);
        planner.setUMax(0.5);
        planner.setUSamples(1);
        planner.setRho(10.0);
        planner.setProblemDefinition(pdef);
        return pdef;
    }

    /// The skir query (mpl_ros test.launch.skir): start (5.5, 5.5, 0.5) at velocity (1, 0, 0), goal
    /// (1.5, 1.5, 5.5) within 0.5; acceleration control, U = {-1, 0, 1}^3, tau = 1, rho = 10
    /// (v_max = 2 and a_max = 1 come from the state space). Sets the planner's problem.
    inline ompl::base::ProblemDefinitionPtr skirQuery(const ompl::base::SpaceInformationPtr &si,
                                                      LatticePlanner &planner)
    {
        FlatState s, g;
        s.p() = Vec3(5.5, 5.5, 0.5);
        s.v() = Vec3(1, 0, 0);
        g.p() = Vec3(1.5, 1.5, 5.5);
        auto pdef = makeProblemDefinition(si, s, g, 0.5);
        planner.setTau(1.0);
        planner.setUMax(1.0);
        planner.setUSamples(1);
        planner.setRho(10.0);
        planner.setProblemDefinition(pdef);
        return pdef;
    }
}  // namespace flatlattice::bench
