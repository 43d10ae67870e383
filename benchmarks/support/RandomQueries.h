/// @file RandomQueries.h
/// @brief Random planning queries in random forests and slot scenes, from a seed: the reliability
/// test runs a fixed-seed subset, flatlattice-reliability the full set (doc/reliability.md).
#pragma once

#include <flatlattice/collision/Body.h>
#include <flatlattice/collision/EllipsoidValidityChecker.h>
#include <flatlattice/collision/FclObstacles.h>
#include <flatlattice/collision/PointCloudObstacles.h>
#include <flatlattice/io/Scene.h>
#include <flatlattice/ompl/FlatStateSpace.h>
#include <flatlattice/planner/LatticePlanner.h>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/SpaceInformation.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace flatlattice::bench
{
    /// One query: obstacles as a point cloud (surfaces sampled densely), the body, the limits, the
    /// start at rest, the goal ball, and the lattice's settings.
    struct RandomQuery
    {
        std::string kind;  ///< "forest" or "slot"
        std::vector<Vec3> points;
        EllipsoidBody body{0.3, 0.1};
        Vec3 low = Vec3::Zero(), high = Vec3::Zero();
        FlatLimits limits;
        unsigned int order = 2;
        double tau = 0.3, uMax = 6.0, rho = 50.0, epsilon = 1.0;
        FlatState start;
        Vec3 goal = Vec3::Zero();
        double tolerance = 0.5;
        /// Flight limits (none by default; withFlightLimits sets those of a real quadrotor).
        double thrustMin = 0.0, thrustMax = std::numeric_limits<double>::infinity();
        double tiltMaxDeg = std::numeric_limits<double>::infinity();
        double bodyRateMax = std::numeric_limits<double>::infinity();
    };

    namespace detail
    {
        /// Points on the side of a vertical cylinder, at most `spacing` apart.
        inline void sampleCylinder(std::vector<Vec3> &out, const Vec3 &centre, double radius, double z0, double z1,
                                   double spacing)
        {
            const int around = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * radius / spacing)));
            const int up = std::max(1, static_cast<int>(std::ceil((z1 - z0) / spacing)));
            for (int i = 0; i < around; ++i)
                for (int k = 0; k <= up; ++k)
                {
                    const double a = 2.0 * M_PI * i / around;
                    out.emplace_back(centre.x() + radius * std::cos(a), centre.y() + radius * std::sin(a),
                                     z0 + (z1 - z0) * k / up);
                }
        }

        /// Points on the plane x = x0 over [y0, y1] x [z0, z1], `spacing` apart.
        inline void samplePlaneX(std::vector<Vec3> &out, double x0, double y0, double y1, double z0, double z1,
                                 double spacing)
        {
            const int ny = std::max(1, static_cast<int>(std::ceil((y1 - y0) / spacing)));
            const int nz = std::max(1, static_cast<int>(std::ceil((z1 - z0) / spacing)));
            for (int i = 0; i <= ny; ++i)
                for (int k = 0; k <= nz; ++k)
                    out.emplace_back(x0, y0 + (y1 - y0) * i / ny, z0 + (z1 - z0) * k / nz);
        }
    }  // namespace detail

    /// A forest of 10 to 16 trees in [0, 8] x [-2.5, 2.5], flown through at acceleration (order 2)
    /// or jerk (order 3, epsilon 2) control; the start and goal are kept clear of the trees.
    inline RandomQuery randomForestQuery(unsigned int seed)
    {
        std::mt19937 rng(seed);
        auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
        RandomQuery q;
        q.kind = "forest";
        q.low = Vec3(0, -2.5, 0.5);
        q.high = Vec3(8, 2.5, 2.5);
        q.limits = FlatLimits{4.0, 6.0, 40.0, flatlattice::LimitNorm::Infinity};
        q.order = seed % 3 == 0 ? 3 : 2;
        q.uMax = q.order == 2 ? 6.0 : 20.0;
        q.epsilon = q.order == 2 ? 1.0 : 2.0;
        q.start.p() = Vec3(0.5, uniform(-1.5, 1.5), 1.5);
        q.goal = Vec3(7.5, uniform(-1.5, 1.5), 1.5);
        const int trees = 10 + static_cast<int>(rng() % 7);
        for (int i = 0; i < trees; ++i)
        {
            const Vec3 c(uniform(1.5, 6.5), uniform(-2.5, 2.5), 0.0);
            const double r = uniform(0.1, 0.25);
            const double keep = r + q.body.reach() + 0.2;
            if ((c - Vec3(q.start.p().x(), q.start.p().y(), 0)).norm() < keep ||
                (c - Vec3(q.goal.x(), q.goal.y(), 0)).norm() < keep + q.tolerance)
                continue;
            detail::sampleCylinder(q.points, c, r, 0.0, 3.0, 0.05);
        }
        return q;
    }

    /// A wall at x = 2 with a vertical slot of width 0.45 to 0.9 m (the window scene's body: r = 0.35,
    /// h = 0.1, so the narrower slots need a roll), acceleration control as the window scene.
    inline RandomQuery randomSlotQuery(unsigned int seed)
    {
        std::mt19937 rng(seed * 7919u + 1u);
        auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
        RandomQuery q;
        q.kind = "slot";
        q.body = EllipsoidBody(0.35, 0.1);
        q.low = Vec3(0, -1.5, 1);
        q.high = Vec3(4, 1.5, 2);
        q.limits = FlatLimits{5.0, 10.0, 100.0, flatlattice::LimitNorm::Infinity};
        q.order = 2;
        q.tau = 0.2;
        q.uMax = 10.0;
        q.rho = 100.0;
        const double width = uniform(0.45, 0.9), centre = uniform(-0.4, 0.4);
        q.start.p() = Vec3(0.5, uniform(-0.5, 0.5), 1.5);
        q.goal = Vec3(3.5, uniform(-0.5, 0.5), 1.5);
        q.tolerance = 0.3;
        detail::samplePlaneX(q.points, 2.0, -3.0, centre - width / 2, 0.0, 3.0, 0.02);
        detail::samplePlaneX(q.points, 2.0, centre + width / 2, 3.0, 0.0, 3.0, 0.02);
        return q;
    }

    /// The query with the flight limits of a real quadrotor: in a forest thrust 0.5 g to 1.6 g, tilt
    /// 35 degrees (an acceleration lattice's single-axis inputs tilt 31.5 degrees, its diagonal ones
    /// 41) and, at jerk control, a roll/pitch rate of 2.5 rad/s; in a slot thrust 0.3 g to 2.5 g
    /// and tilt 70 degrees (the narrowest slots need a roll of 53 degrees). Without them the set's
    /// plans tilt up to 58 degrees in the forests and turn over in the slots (doc/reliability.md).
    inline RandomQuery withFlightLimits(RandomQuery q)
    {
        const bool forest = q.kind == "forest";
        q.thrustMin = (forest ? 0.5 : 0.3) * kGravity;
        q.thrustMax = (forest ? 1.6 : 2.5) * kGravity;
        q.tiltMaxDeg = forest ? 35.0 : 70.0;
        if (forest && q.order >= 3)
            q.bodyRateMax = 2.5;
        return q;
    }

    /// What planning a query gave.
    struct QueryResult
    {
        ompl::base::PlannerStatus status;
        std::optional<Trajectory> trajectory;
        unsigned long long expansions = 0;
    };

    /// Plans a query with LatticePlanner through EllipsoidValidityChecker in the given mode, within
    /// `maxExpansions` (the budget is in expansions, so the outcome does not depend on the machine).
    inline QueryResult planQuery(const RandomQuery &q, const std::shared_ptr<const PointCloudObstacles> &cloud,
                                 PrimitiveCheck mode, unsigned int maxExpansions)
    {
        auto space = std::make_shared<FlatStateSpace>(3, q.order, q.limits);
        space->setPositionBounds(q.low, q.high);
        auto si = std::make_shared<ompl::base::SpaceInformation>(space);
        EllipsoidCheckSettings settings;
        settings.mode = mode;
        si->setStateValidityChecker(std::make_shared<EllipsoidValidityChecker>(si, q.body, cloud, settings));
        si->setup();
        LatticePlanner planner(si);
        planner.setTau(q.tau);
        planner.setUMax(q.uMax);
        planner.setRho(q.rho);
        planner.setEpsilon(q.epsilon);
        planner.setAnytime(false);
        planner.setHierarchical(q.order >= 3);
        planner.setMaxExpansions(maxExpansions);
        if (q.thrustMin > 0.0)
            planner.setThrustMin(q.thrustMin);
        if (std::isfinite(q.thrustMax))
            planner.setThrustMax(q.thrustMax);
        if (std::isfinite(q.tiltMaxDeg))
            planner.setTiltMax(q.tiltMaxDeg);
        if (std::isfinite(q.bodyRateMax))
            planner.setBodyRateMax(q.bodyRateMax);
        FlatState goal;
        goal.p() = q.goal;
        planner.setProblemDefinition(makeProblemDefinition(si, q.start, goal, q.tolerance));
        planner.setup();
        QueryResult r;
        r.status = planner.solve(ompl::base::plannerNonTerminatingCondition());
        r.trajectory = planner.getTrajectory();
        r.expansions = planner.expansions();
        return r;
    }

    /// The query as a Scene (as Scene::load would make it from a file): its cloud as one point-cloud
    /// obstacle, its body, limits (their norm the limits'), flight limits, start and goal, and the
    /// lattice's settings as planner parameters (hierarchical at jerk, as planQuery).
    inline Scene sceneOf(const RandomQuery &q, const std::string &name)
    {
        auto text = [](double v)
        {
            std::ostringstream out;
            out.precision(17);
            out << v;
            return out.str();
        };
        Scene s;
        s.path = name;
        s.dim = 3;
        s.boundsLow = q.low;
        s.boundsHigh = q.high;
        s.obstacles = std::make_shared<ObstacleGroup>();
        s.obstacles->add(std::make_shared<PointCloudObstacles>(q.points));
        s.cloudPoints = q.points;
        SceneObstacle entry;
        entry.kind = "point_cloud";
        entry.file = name;
        s.obstacleEntries.push_back(entry);
        s.hasBody = true;
        s.sphereBody = q.body.isSphere();
        s.bodyRadius = q.body.radius();
        s.bodyHalfHeight = q.body.halfHeight();
        s.limits = q.limits;
        s.limitNorm = q.limits.norm;
        s.thrustMin = q.thrustMin;
        s.thrustMax = q.thrustMax;
        s.tiltMax = q.tiltMaxDeg;
        s.bodyRateMax = q.bodyRateMax;
        s.start = q.start;
        s.goal = q.goal;
        s.goalTolerance = q.tolerance;
        s.goalState.p() = q.goal;
        s.order = q.order;
        s.plannerParams = {{"tau", text(q.tau)}, {"u_max", text(q.uMax)},
                           {"rho", text(q.rho)}, {"epsilon", text(q.epsilon)},
                           {"anytime", "0"},     {"hierarchical", q.order >= 3 ? "1" : "0"}};
        return s;
    }

    /// The query as a Scene whose obstacle is an OctoMap in place of its cloud: every cell of
    /// edge `resolution` (on OctoMap's grid) that holds a point of the cloud is occupied, so the
    /// map holds the cloud. Built as Scene::load builds an octomap entry (its cubes listed for the
    /// flight loop's sensor); no file is written.
    inline Scene octomapSceneOf(const RandomQuery &q, const std::string &name, double resolution = 0.1)
    {
        Scene s = sceneOf(q, name);
        std::set<std::array<long long, 3>> keys;
        for (const Vec3 &p : q.points)
            keys.insert({static_cast<long long>(std::floor(p.x() / resolution)),
                         static_cast<long long>(std::floor(p.y() / resolution)),
                         static_cast<long long>(std::floor(p.z() / resolution))});
        SceneObstacle entry;
        entry.kind = "octomap";
        entry.file = name;
        entry.cellResolution = resolution;
        for (const auto &k : keys)
            entry.cells.push_back(
                {(Vec3(static_cast<double>(k[0]), static_cast<double>(k[1]), static_cast<double>(k[2])).array() + 0.5)
                         .matrix() *
                     resolution,
                 resolution});
        auto map = std::make_shared<FclObstacles>();
        map->addOctomapCells(entry.cells, resolution);
        s.obstacles = std::make_shared<ObstacleGroup>();
        s.obstacles->add(map);
        s.cloudPoints.clear();
        s.obstacleEntries = {entry};
        return s;
    }

    /// Query i of the reliability set: even i a forest, odd i a slot.
    inline RandomQuery reliabilityQuery(unsigned int i)
    {
        return i % 2 == 0 ? randomForestQuery(1000u + i) : randomSlotQuery(1000u + i);
    }

    /// The quadrotor frame of examples/scenes/window-quadrotor.yaml: four rotor discs (radius 0.12 m,
    /// half height 0.04 m) at the ends of 0.25 m arms in X configuration and a central sphere of
    /// 0.1 m; it reaches 0.37 m, level 0.59 m across at yaw 0 and 0.74 m at 45 degrees.
    inline std::vector<BodyPart> quadrotorFrame()
    {
        const double arm = 0.25 / std::sqrt(2.0);
        std::vector<BodyPart> parts{{SphereBody(0.1), Vec3::Zero()}};
        for (const double sx : {1.0, -1.0})
            for (const double sy : {1.0, -1.0})
                parts.push_back({EllipsoidBody(0.12, 0.04), Vec3(sx * arm, sy * arm, 0.02)});
        return parts;
    }

    /// A query of the yaw set: its Scene, and the speed above which its heading is constrained
    /// (infinity when the heading is free).
    struct YawQuery
    {
        Scene scene;
        double headingMinSpeed = std::numeric_limits<double>::infinity();
    };

    /// Query i of the reliability set with its flight limits (withFlightLimits), flown by the
    /// quadrotor frame with the yaw planned (yaw_rate_max 1.5 rad/s) from a random start yaw; every
    /// other query asks for a random goal yaw within 0.3 rad, and every other forest keeps the
    /// heading within 30 degrees of the horizontal velocity above 0.5 m/s (fov_half_angle). The
    /// frame turns with the yaw, so the yaw is searched, not held.
    inline YawQuery yawQuery(unsigned int i)
    {
        const RandomQuery q = withFlightLimits(reliabilityQuery(i));
        std::mt19937 rng(i * 104729u + 7u);
        auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
        YawQuery y;
        Scene &s = y.scene;
        s = sceneOf(q, "yaw query " + std::to_string(i));
        s.bodyParts = quadrotorFrame();
        const CompoundBody frame(s.bodyParts);
        s.sphereBody = false;
        s.bodyRadius = s.bodyHalfHeight = frame.reach();
        s.planYaw = true;
        s.yawRateMax = 1.5;
        s.start.yaw = uniform(-M_PI, M_PI);
        const double goalYaw = uniform(-M_PI, M_PI);
        if ((i / 2) % 2 == 1)
        {
            s.goalState.yaw = goalYaw;
            s.goalYawTolerance = 0.3;
        }
        if (q.kind == "forest" && (i / 4) % 2 == 0)
        {
            s.fovHalfAngle = 30.0;
            s.fovMinSpeed = 0.5;
            y.headingMinSpeed = s.fovMinSpeed;
        }
        return y;
    }
}  // namespace flatlattice::bench
