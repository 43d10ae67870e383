// flatlattice-quadrotor: a complete jerk-control quadrotor plan through a point cloud, in an
// ordinary ompl::control::SimpleSetup, and the trajectory sampled with its attitude, thrust and
// body rates. The README's C++ quick start is taken from this file.
//
//   flatlattice-quadrotor [CLOUD.ply|.pcd|.xyz]
//
// Without a file it builds its own cloud: a wall at x = 4 m with a window 1.2 m wide and 1 m
// high, points every 5 cm. Exit status: 0 with a plan, 1 without one, 2 for bad input.
#include <flatlattice/collision/EllipsoidValidityChecker.h>
#include <flatlattice/collision/PointCloudObstacles.h>
#include <flatlattice/core/Flatness.h>
#include <flatlattice/io/PointCloudIO.h>
#include <flatlattice/ompl/FlatGoal.h>
#include <flatlattice/ompl/FlatStatePropagator.h>
#include <flatlattice/ompl/FlatStateSpace.h>
#include <flatlattice/ompl/OmplPaths.h>
#include <flatlattice/planner/LatticePlanner.h>

#include <ompl/control/SimpleSetup.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <vector>

using namespace flatlattice;

namespace
{
    constexpr double kDegrees = 180.0 / 3.14159265358979323846;

    /// A wall in the plane x = 4 across the space, with a window around (4, 0, 1.5).
    std::vector<Vec3> wallWithWindow()
    {
        std::vector<Vec3> points;
        for (double y = -3.0; y <= 3.0 + 1e-9; y += 0.05)
            for (double z = 0.0; z <= 3.0 + 1e-9; z += 0.05)
                if (std::abs(y) > 0.6 || std::abs(z - 1.5) > 0.5)
                    points.emplace_back(4.0, y, z);
        return points;
    }
}  // namespace

int main(int argc, char **argv)
{
    if (argc > 2)
    {
        std::fprintf(stderr, "usage: flatlattice-quadrotor [CLOUD.ply|.pcd|.xyz]\n");
        return 2;
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    try
    {
        // [quick-start]
        // Jerk control (states hold p, v, a): speed 5 m/s, acceleration 10 m/s^2, jerk 60 m/s^3,
        // each bounded in the Euclidean norm.
        auto space = std::make_shared<FlatStateSpace>(3, 3, FlatLimits{5.0, 10.0, 60.0});
        space->setPositionBounds(Vec3(0, -3, 0), Vec3(8, 3, 3));

        // The controls are jerks held for whole propagation steps; FlatStatePropagator integrates
        // them exactly.
        auto si = makeFlatControlSpaceInformation(space, /*bound=*/50.0, /*boundZ=*/50.0, /*stepSize=*/0.05);
        ompl::control::SimpleSetup ss(si);

        // An ellipsoid body (radius 0.3 m, half height 0.1 m) tilting with the thrust, against a
        // point cloud; certified between samples (doc/collision.md).
        auto cloud = std::make_shared<PointCloudObstacles>(argc == 2 ? readPointCloud(argv[1]) : wallWithWindow());
        ss.setStateValidityChecker(std::make_shared<EllipsoidValidityChecker>(si, EllipsoidBody(0.3, 0.1), cloud));

        // From hover at (1, 0, 1.5) to within 0.3 m of (7, 0, 1.5), at most 1 m/s there.
        FlatState start, goal;
        start.p() = Vec3(1, 0, 1.5);
        goal.p() = Vec3(7, 0, 1.5);
        ompl::base::ScopedState<> s(space);
        space->setFlatState(s.get(), start);
        ss.setStartState(s);
        ss.setGoal(std::make_shared<FlatGoalRegion>(si, goal, /*position=*/0.3, /*velocity=*/1.0));

        // The settings that matter (doc/design.md, README "Tuning"): primitive duration, input
        // bound and samples, the weight of time, the heuristic's inflation.
        auto planner = std::make_shared<LatticePlanner>(si);
        planner->setTau(0.2);      // s; a whole number of propagation steps
        planner->setUMax(50.0);    // m/s^3 per axis: 0.2 s of it moves a by 10, the limit
        planner->setUSamples(1);   // {-50, 0, 50} per axis: 27 inputs
        planner->setRho(100.0);    // cost = effort + 100 x duration
        planner->setEpsilon(2.0);  // the first plan: at most twice the lattice optimum, found sooner;
                                   // anytime (the default) then improves it with the time left
        planner->setMaxExpansions(200000);
        ss.setPlanner(planner);
        ss.setup();
        const ompl::base::PlannerStatus status = ss.solve(10.0);
        // [quick-start]
        if (status != ompl::base::PlannerStatus::EXACT_SOLUTION)
        {
            std::printf("no plan: %s after %llu expansions\n", status.asString().c_str(), planner->expansions());
            return 1;
        }

        // [sample]
        // The exact trajectory of the returned controls (no planner needed), sampled every 0.1 s
        // with the attitude, the thrust and the body rates that flatness gives.
        const Trajectory trajectory = trajectoryOfControlPath(ss.getSolutionPath());
        std::printf("%zu primitives, %.2f s, effort %.1f\n", trajectory.size(), trajectory.duration(),
                    trajectory.controlEffort());
        std::printf("t,x,y,z,roll_deg,pitch_deg,thrust,wx,wy,wz\n");
        for (const auto &sample : trajectory.sample(0.1))
        {
            const FlatState &x = sample.state;
            const Attitude att = Flatness::attitude(x.a(), x.j());
            std::printf("%.2f,%.3f,%.3f,%.3f,%.1f,%.1f,%.2f,%.3f,%.3f,%.3f\n", sample.t, x.p().x(), x.p().y(),
                        x.p().z(), att.roll * kDegrees, att.pitch * kDegrees, att.thrust, att.bodyRates.x(),
                        att.bodyRates.y(), att.bodyRates.z());
        }
        // [sample]
        return 0;
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "flatlattice-quadrotor: %s\n", e.what());
        return 2;
    }
}
