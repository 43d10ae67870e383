// The authors' 3-D "skir" demo with their settings, run by LatticePlanner with the ellipsoid body.
//
// Acceleration control, U = {-1, 0, 1}^3, tau = 1, v_max = 2, a_max = 1, rho = 10, body r = 0.3,
// h = 0.1, bounds (0, 0, 0)-(10, 10, 6), start (5.5, 5.5, 0.5) at velocity (1, 0, 0), goal
// (1.5, 1.5, 5.5) within 0.5 (mpl_ros test.launch.skir; the numbers for their library).
// Prints the one-off cost of the obstacle structures, then expansions, cost and solve time for each
// collision-checking variant (the goal as a Euclidean ball; the last two per axis, as the authors'
// library tests it).
//   flatlattice-skir CLOUD.ply [runs [variant [resolution]]]
// variant 1-8 runs only that one (0: all), e.g. to profile; resolution: the distance field's, m (0.1).
// Variant 9 (also run with 0) is the reference for the cost: the lattice optimum under a replica of the
// authors' acceptance rule for primitives (AuthorsRuleChecker), which their A* cannot undercut.
#include <flatlattice/collision/EllipsoidValidityChecker.h>
#include <flatlattice/collision/PointCloudObstacles.h>
#include <flatlattice/io/PointCloudIO.h>
#include <flatlattice/ompl/FlatStateSpace.h>
#include <flatlattice/planner/LatticePlanner.h>

#include "AuthorsRule.h"
#include "Queries.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace ob = ompl::base;
using Clock = std::chrono::steady_clock;

namespace
{
    double seconds(Clock::time_point since)
    {
        return std::chrono::duration<double>(Clock::now() - since).count();
    }

    struct Variant
    {
        const char *name;
        flatlattice::PrimitiveCheck mode;
        flatlattice::ObstaclesPtr obstacles;
        int goalNorm = 2;  ///< 2: the goal as a Euclidean ball; 0: per axis, as the authors' library tests it
    };
}  // namespace

int main(int argc, char **argv)
{
    try
    {
        if (argc < 2 || argc > 5)
            throw std::invalid_argument("usage: flatlattice-skir CLOUD.ply [runs [variant [resolution]]]");
        const int runs = argc >= 3 ? std::stoi(argv[2]) : 10;
        const int only = argc >= 4 ? std::stoi(argv[3]) : 0;
        const double resolution =
            argc == 5 ? std::stod(argv[4]) : flatlattice::PointCloudSettings{}.distanceFieldResolution;
        if (runs < 1)
            throw std::invalid_argument("runs must be >= 1");
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        auto t0 = Clock::now();
        const auto points = flatlattice::readPointCloud(argv[1]);
        const double readTime = seconds(t0);
        t0 = Clock::now();
        flatlattice::PointCloudSettings kdOnly;
        kdOnly.distanceFieldResolution = 0.0;
        auto treeCloud = std::make_shared<flatlattice::PointCloudObstacles>(points, kdOnly);
        const double treeTime = seconds(t0);
        t0 = Clock::now();
        flatlattice::PointCloudSettings fieldKd;
        fieldKd.voxelBuckets = false;
        fieldKd.distanceFieldResolution = resolution;
        auto fieldTreeCloud = std::make_shared<flatlattice::PointCloudObstacles>(points, fieldKd);
        const double fieldTreeTime = seconds(t0);
        t0 = Clock::now();
        flatlattice::PointCloudSettings buckets;
        buckets.distanceFieldResolution = resolution;
        auto fieldCloud = std::make_shared<flatlattice::PointCloudObstacles>(points, buckets);
        const double fieldTime = seconds(t0);
        std::printf(
            "skir: %zu points read in %.3f s; built: KD-tree %.3f s; KD-tree + distance field (%zu voxels at "
            "%.2f m) %.3f s; KD-tree + field + voxel buckets %.3f s\n",
            points.size(), readTime, treeTime, fieldCloud->distanceFieldVoxels(), fieldCloud->distanceFieldResolution(),
            fieldTreeTime, fieldTime);

        auto space = std::make_shared<flatlattice::FlatStateSpace>(
            3, 2, flatlattice::FlatLimits{2.0, 1.0, 1.0, flatlattice::LimitNorm::Infinity});
        space->setPositionBounds(flatlattice::Vec3(0, 0, 0), flatlattice::Vec3(10, 10, 6));
        const flatlattice::EllipsoidBody body(0.3, 0.1);
        using flatlattice::PrimitiveCheck;
        const std::vector<Variant> variants{
            {"sampled, KD-tree (the paper's method)", PrimitiveCheck::Sampled, treeCloud},
            {"sampled, distance field + KD-tree", PrimitiveCheck::Sampled, fieldTreeCloud},
            {"sampled, distance field + voxel buckets", PrimitiveCheck::Sampled, fieldCloud},
            {"certified, KD-tree", PrimitiveCheck::Certified, treeCloud},
            {"certified, distance field + KD-tree", PrimitiveCheck::Certified, fieldTreeCloud},
            {"certified, distance field + voxel buckets", PrimitiveCheck::Certified, fieldCloud},
            {"sampled, field + buckets, per-axis goal", PrimitiveCheck::Sampled, fieldCloud, 0},
            {"certified, field + buckets, per-axis goal", PrimitiveCheck::Certified, fieldCloud, 0}};
        for (std::size_t vi = 0; vi < variants.size(); ++vi)
        {
            const Variant &v = variants[vi];
            if (only != 0 && static_cast<std::size_t>(only) != vi + 1)
                continue;
            auto si = std::make_shared<ob::SpaceInformation>(space);
            flatlattice::EllipsoidCheckSettings settings;
            settings.mode = v.mode;
            si->setStateValidityChecker(
                std::make_shared<flatlattice::EllipsoidValidityChecker>(si, body, v.obstacles, settings));
            si->setup();
            std::vector<double> times;
            unsigned long long expansions = 0;
            double cost = 0.0;
            std::optional<flatlattice::Trajectory> trajectory;
            for (int r = 0; r < runs; ++r)
            {
                flatlattice::LatticePlanner planner(si);
                const auto pdef = flatlattice::bench::skirQuery(si, planner);
                planner.setGoalPositionNorm(v.goalNorm);
                planner.setup();
                const auto a = Clock::now();
                const auto status = planner.solve(ob::plannerNonTerminatingCondition());
                times.push_back(seconds(a));
                if (status != ob::PlannerStatus::EXACT_SOLUTION)
                    throw std::runtime_error(std::string(v.name) + ": no solution: " + status.asString());
                expansions = planner.expansions();
                cost = planner.getTrajectory()->cost(10.0);
                trajectory = planner.getTrajectory();
            }
            // independent dense check of the last trajectory: the exact KD-tree test at 1 ms steps
            int touching = 0, instants = 0;
            for (double t = 0.0; t <= trajectory->duration(); t += 1e-3, ++instants)
            {
                const auto st = trajectory->evaluate(t);
                touching += treeCloud->collides(body, flatlattice::EllipsoidBody::pose(st.p(), st.a()));
            }
            std::sort(times.begin(), times.end());
            std::printf(
                "%-42s expansions %llu, cost %.4f, solve time median %.2f ms (min %.2f, max %.2f) over %d "
                "runs; dense 1 ms check: %d of %d instants touch\n",
                v.name, expansions, cost, 1e3 * times[times.size() / 2], 1e3 * times.front(), 1e3 * times.back(), runs,
                touching, instants);
        }
        if (only == 0 || only == 9)
        {
            // The least cost the authors' search can return here: the lattice optimum under their
            // acceptance rule, per-axis goal (A* with our admissible heuristic, and Dijkstra to
            // confirm it). The planner's bounds are 2 m wider than the scene's, so that the rule's own
            // bounds test is the one that applies.
            auto wide = std::make_shared<flatlattice::FlatStateSpace>(
                3, 2, flatlattice::FlatLimits{2.0, 1.0, 1.0, flatlattice::LimitNorm::Infinity});
            wide->setPositionBounds(flatlattice::Vec3(-2, -2, -2), flatlattice::Vec3(12, 12, 8));
            auto si = std::make_shared<ob::SpaceInformation>(wide);
            si->setStateValidityChecker(std::make_shared<flatlattice::bench::AuthorsRuleChecker>(
                si, body, fieldCloud, flatlattice::Vec3(0, 0, 0), flatlattice::Vec3(10, 10, 6)));
            si->setup();
            for (double epsilon : {1.0, 0.0})
            {
                flatlattice::LatticePlanner planner(si);
                const auto pdef = flatlattice::bench::skirQuery(si, planner);
                planner.setGoalPositionNorm(0);
                planner.setEpsilon(epsilon);
                planner.setAnytime(false);
                planner.setup();
                if (planner.solve(ob::plannerNonTerminatingCondition()) != ob::PlannerStatus::EXACT_SOLUTION)
                    throw std::runtime_error("the authors' acceptance rule: no solution");
                const auto &trajectory = *planner.getTrajectory();
                int touching = 0, instants = 0;
                for (double t = 0.0; t <= trajectory.duration(); t += 1e-3, ++instants)
                {
                    const auto st = trajectory.evaluate(t);
                    touching += treeCloud->collides(body, flatlattice::EllipsoidBody::pose(st.p(), st.a()));
                }
                std::printf("%-42s expansions %llu, cost %.4f; dense 1 ms check: %d of %d instants touch\n",
                            epsilon == 1.0 ? "the authors' acceptance rule, per-axis, A*"
                                           : "the authors' acceptance rule, Dijkstra",
                            planner.expansions(), trajectory.cost(10.0), touching, instants);
            }
        }
        return 0;
    }
    catch (const std::exception &e)
    {
        std::cerr << "flatlattice-skir: " << e.what() << "\n";
        return 2;
    }
}
