/// @file Scene.h
/// @brief A planning query in one YAML file: bounds, obstacles, body, limits, start, goal and
/// planner settings (doc/scenes.md), and the OMPL objects that plan it.
#pragma once

#include "flatlattice/collision/Body.h"
#include "flatlattice/collision/FclObstacles.h"
#include "flatlattice/collision/Obstacles.h"
#include "flatlattice/collision/OccupancyGrid.h"
#include "flatlattice/ompl/FlatStateSpace.h"

#include <ompl/base/Planner.h>
#include <ompl/base/StateValidityChecker.h>

#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace flatlattice
{
    /// A scene file that cannot be used; the message names the file, the line and column where
    /// known, and what is wrong.
    class SceneError : public std::runtime_error
    {
    public:
        using std::runtime_error::runtime_error;
    };

    /// One obstacle entry as the file gives it (for plots and logs), paths resolved.
    struct SceneObstacle
    {
        std::string kind;  ///< point_cloud, mesh, octomap, occupancy_map, box, cylinder, sphere
        std::string file;  ///< absolute or scene-relative path resolved (file kinds)
        Vec3 center = Vec3::Zero();
        Vec3 size = Vec3::Zero();  ///< box edges; cylinder (2 radius, 2 radius, height); sphere 2 radius
        /// An octomap's occupied leaves, a 3-D occupancy map's occupied cells, as cubes (for the
        /// flight loop's sensor); empty for the other kinds
        std::vector<OccupiedCell> cells;
        /// The OctoMap grid the cubes lie on (FclObstacles::addOctomapCells): the octomap's or the
        /// occupancy map's resolution, metres; 0 for the other kinds
        double cellResolution = 0.0;
    };

    /// @brief A parsed scene. Load with Scene::load; every field is validated there.
    struct Scene
    {
        std::string path;  ///< the file it came from
        unsigned int dim = 3;
        Vec3 boundsLow = Vec3::Zero(), boundsHigh = Vec3::Zero();

        std::vector<SceneObstacle> obstacleEntries;
        /// Everything but occupancy maps, as one group (empty group when there are none).
        std::shared_ptr<ObstacleGroup> obstacles;
        /// 2-D scenes only: the occupancy map (a point robot plans in it, as in the authors' demo).
        std::shared_ptr<const OccupancyGrid> grid;
        /// Points of the point clouds (for plots).
        std::vector<Vec3> cloudPoints;
        /// Triangles of the meshes (for plots), three vertices each.
        std::vector<Vec3> meshTriangles;

        bool hasBody = false;  ///< false: a point robot (2-D occupancy-map scenes)
        bool sphereBody = false;
        /// The ellipsoid's semi-axes; for a compound body both its reach (the radius of the
        /// smallest sphere about its centre that holds it)
        double bodyRadius = 0.0, bodyHalfHeight = 0.0;
        /// The parts of a compound body (`body: {type: compound, parts: [...]}`); empty otherwise.
        std::vector<BodyPart> bodyParts;

        FlatLimits limits;
        LimitNorm limitNorm = LimitNorm::Euclidean;
        /// `limits` thrust_min, thrust_max (m/s^2), tilt_max (degrees), body_rate_max (rad/s),
        /// LatticePlanner's parameters of those names; the defaults leave each unset (0 and infinity)
        double thrustMin = 0.0;
        double thrustMax = std::numeric_limits<double>::infinity();
        double tiltMax = std::numeric_limits<double>::infinity();
        double bodyRateMax = std::numeric_limits<double>::infinity();
        /// `limits` yaw_rate_max (rad/s): when given, the yaw is planned (planYaw; a FlatStateSpace
        /// with yaw) with yaw-rate inputs within it, from `start` yaw to `goal` yaw (both 0 unless
        /// given, in FlatState::yaw) within goalYawTolerance (rad; infinity: free)
        bool planYaw = false;
        double yawRateMax = std::numeric_limits<double>::infinity();
        double goalYawTolerance = std::numeric_limits<double>::infinity();
        /// `limits` fov_half_angle (degrees; infinity: unset) and fov_min_speed (m/s, default 0.5),
        /// LatticePlanner's parameters of those names: the heading along the horizontal velocity
        /// (the yaw planned)
        double fovHalfAngle = std::numeric_limits<double>::infinity();
        double fovMinSpeed = 0.5;

        FlatState start;
        Vec3 goal = Vec3::Zero();
        double goalTolerance = 0.0;
        FlatState goalState;  ///< goal position and the velocity/acceleration it asks for
        double goalVelocityTolerance = std::numeric_limits<double>::infinity();
        double goalAccelerationTolerance = std::numeric_limits<double>::infinity();

        std::string plannerName = "LatticePlanner";
        double timeLimit = 10.0;  ///< seconds
        unsigned int order = 3;   ///< the planner's `order` (default 3, jerk)
        /// Every other key under `planner:`, in file order, as text for ompl::base::ParamSet.
        std::vector<std::pair<std::string, std::string>> plannerParams;

        /// The body, when there is one and it is one ellipsoid (std::logic_error otherwise).
        EllipsoidBody body() const;
        /// The body, compound or one ellipsoid (std::logic_error for a point robot).
        CompoundBody compoundBody() const;

        /// @brief Reads and validates a scene; builds its obstacle structures.
        /// @throws SceneError for every problem (unknown or missing keys, wrong types, NaN or
        /// infinite numbers, zero or negative sizes and limits, inverted bounds, unreadable or
        /// malformed obstacle files), naming the file, line and column
        static Scene load(const std::string &path);
    };

    /// The OMPL objects that plan a scene.
    struct ScenePlanning
    {
        FlatStateSpacePtr space;
        ompl::base::SpaceInformationPtr si;
        ompl::base::ProblemDefinitionPtr pdef;
        ompl::base::PlannerPtr planner;
    };

    class LatticePlanner;

    /// The scene's validity checker on `si`: EllipsoidValidityChecker with the scene's body and
    /// obstacles and its thrust and tilt limits on states (EllipsoidCheckSettings), or
    /// GridValidityChecker for a 2-D occupancy map. With `headingOnStates`, also the scene's
    /// heading constraint (fov_half_angle, fov_min_speed) on states, for planners that meet it
    /// only at their states (OMPL's, in the benchmark); off by default, since a goal or start
    /// state whose yaw is free would be refused for its placeholder yaw.
    ompl::base::StateValidityCheckerPtr makeSceneValidityChecker(const Scene &scene,
                                                                 const ompl::base::SpaceInformationPtr &si,
                                                                 bool headingOnStates = false);

    /// @brief Sets a LatticePlanner as the scene asks: its limit norm, flight limits (those the scene
    /// sets) and goal tolerances, every key
    /// under `planner:` by name, then `overrides` (which may not change the order).
    /// @throws SceneError for a parameter the planner does not declare or rejects
    void configureLatticePlanner(const Scene &scene, LatticePlanner &planner,
                                 const std::vector<std::pair<std::string, std::string>> &overrides = {});

    /// @brief Builds the state space (the scene's order and limits), the validity checker
    /// (EllipsoidValidityChecker, or GridValidityChecker for a 2-D occupancy map), the problem
    /// (start, GoalState with the tolerance) and the planner with every scene parameter set by
    /// name, then `overrides` (e.g. the command's --set).
    /// @throws SceneError for an unknown planner name, a parameter the planner does not declare
    /// or rejects, a start or goal out of bounds or in collision, a start beyond the limits
    ScenePlanning makeScenePlanning(const Scene &scene, const std::string &plannerName = "",
                                    const std::vector<std::pair<std::string, std::string>> &overrides = {});
}  // namespace flatlattice
