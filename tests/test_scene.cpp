#include "flatlattice/LatticePlanner.h"
#include "flatlattice/PointCloudIO.h"
#include "flatlattice/Scene.h"

#include <gtest/gtest.h>
#include <ompl/util/Console.h>

#include <fstream>
#include <string>

using flatlattice::Scene;
using flatlattice::SceneError;

namespace
{
    const std::string kScenes = std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/";

    std::string write(const std::string &name, const std::string &text)
    {
        const std::string path = ::testing::TempDir() + "flatlattice_scene_" + name;
        std::ofstream(path) << text;
        return path;
    }

    /// The message of loading (and building) a scene, or "" when both succeed.
    std::string errorOf(const std::string &path)
    {
        try
        {
            const Scene s = Scene::load(path);
            flatlattice::makeScenePlanning(s);
        }
        catch (const SceneError &e)
        {
            return e.what();
        }
        return "";
    }

    const std::string kBase =
        "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\n"
        "body: {type: ellipsoid, radius: 0.3, half_height: 0.1}\n"
        "start: {position: [0.5, 0, 1.5]}\n"
        "goal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n";
}  // namespace

TEST(Scene, BundledScenesLoadAndBuild)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    for (const char *name : {"window", "forest", "corridor", "skir"})
    {
        const Scene s = Scene::load(kScenes + name + ".yaml");
        const auto planning = flatlattice::makeScenePlanning(s);
        EXPECT_TRUE(planning.planner) << name;
        EXPECT_EQ(planning.space->getOrder(), s.order) << name;
    }
    const Scene corridor = Scene::load(kScenes + "corridor.yaml");
    EXPECT_EQ(corridor.dim, 2u);
    EXPECT_TRUE(corridor.grid);
    EXPECT_FALSE(corridor.hasBody);
    const Scene window = Scene::load(kScenes + "window.yaml");
    EXPECT_EQ(window.obstacleEntries.size(), 2u);
    EXPECT_DOUBLE_EQ(window.bodyRadius, 0.35);
}

TEST(Scene, EveryKeyIsReadAndParametersReachThePlanner)
{
    // a point cloud and a mesh beside the scene, relative paths
    flatlattice::writePointCloudPly(::testing::TempDir() + "flatlattice_scene_cloud.ply",
                                    {flatlattice::Vec3(3, 1.8, 2.8), flatlattice::Vec3(3, -1.8, 0.2)});
    std::ofstream(::testing::TempDir() + "flatlattice_scene_tri.obj")
        << "v 3 1.9 0\nv 3.2 1.9 0\nv 3 1.9 0.2\nf 1 2 3\n";
    const std::string path =
        write("full.yaml", kBase +
                               "obstacles:\n"
                               "  - point_cloud: flatlattice_scene_cloud.ply\n"
                               "  - mesh: flatlattice_scene_tri.obj\n"
                               "    scale: 1\n    translation: [0, 0, 0]\n    rotation: [0, 0, 0]\n"
                               "  - box: {center: [2, 1.5, 1.5], size: [0.2, 0.5, 3]}\n"
                               "  - cylinder: {center: [4, -1.5, 1.5], radius: 0.2, height: 3}\n"
                               "  - sphere: {center: [3, 0, 2.8], radius: 0.1}\n"
                               "limits: {velocity: 3, acceleration: 5, jerk: 30, norm: 2}\n"
                               "planner: {name: LatticePlanner, order: 2, tau: 0.4, u_max: 3, "
                               "rho: 20, epsilon: 1.5, time_limit: 3}\n");
    const Scene s = Scene::load(path);
    EXPECT_EQ(s.obstacleEntries.size(), 5u);
    EXPECT_EQ(s.cloudPoints.size(), 2u);
    EXPECT_EQ(s.meshTriangles.size(), 3u);
    EXPECT_EQ(s.limitNorm, flatlattice::LimitNorm::Euclidean);
    EXPECT_DOUBLE_EQ(s.timeLimit, 3.0);
    const auto planning = flatlattice::makeScenePlanning(s, "", {{"u_samples", "2"}});
    auto *lattice = dynamic_cast<flatlattice::LatticePlanner *>(planning.planner.get());
    ASSERT_NE(lattice, nullptr);
    EXPECT_DOUBLE_EQ(lattice->getTau(), 0.4);
    EXPECT_DOUBLE_EQ(lattice->getEpsilon(), 1.5);
    EXPECT_EQ(lattice->getUSamples(), 2u);
    EXPECT_EQ(lattice->getLimitNorm(), 2);
    EXPECT_DOUBLE_EQ(planning.space->getLimits().velocity, 3.0);
    planning.planner->setup();
    EXPECT_EQ(planning.planner->solve(ompl::base::plannerNonTerminatingCondition()),
              ompl::base::PlannerStatus::EXACT_SOLUTION);
}

TEST(Scene, BadScenesNameTheCulprit)
{
    struct Case
    {
        std::string name, text, expect;
    };
    const std::vector<Case> cases{
        {"empty", "", "is empty"},
        {"yaml", "bounds: {min: [0, 0, 0\n", "malformed YAML at line"},
        {"unknown", kBase + "colour: red\n", "line 5, column 1: unknown key 'colour' in the scene"},
        {"unknownbody",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nbody: {type: ellipsoid, radius: 0.3, "
         "half_height: 0.1, mass: 1}\nstart: {position: [0.5, 0, 1.5]}\ngoal: {position: [5.5, 0, "
         "1.5], tolerance: 0.5}\n",
         "unknown key 'mass' in body"},
        {"type", kBase + "limits: {velocity: fast}\n", "limits velocity must be a number (got 'fast')"},
        {"nan", kBase + "limits: {velocity: .nan}\n", "limits velocity must be finite"},
        {"inf", kBase + "limits: {acceleration: .inf}\n", "limits acceleration must be finite"},
        {"negative", kBase + "limits: {jerk: -1}\n", "limits jerk must be > 0"},
        {"zero", kBase + "planner: {tau: 0}\n", "planner parameter tau = 0"},
        {"inverted", "bounds: {min: [0, 2, 0], max: [6, -2, 3]}\n", "bounds min must be below max"},
        {"norm", kBase + "limits: {norm: 1}\n", "limits norm must be inf or 2"},
        {"nobody",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nstart: {position: [0.5, 0, 1.5]}\n"
         "goal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n",
         "needs 'body'"},
        {"nogoal",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nbody: {radius: 0.3, half_height: 0.1}\n"
         "start: {position: [0.5, 0, 1.5]}\n",
         "the scene needs 'goal'"},
        {"dims", kBase + "obstacles:\n  - box: {center: [1, 1], size: [1, 1, 1]}\n",
         "obstacle 1 box center must be a list of 3 numbers"},
        {"kind", kBase + "obstacles:\n  - cone: {center: [1, 1, 1]}\n", "obstacle 1 must be one of"},
        {"missing", kBase + "obstacles:\n  - point_cloud: no_such_cloud.ply\n", "no_such_cloud.ply"},
        {"truncated", kBase + "obstacles:\n  - point_cloud: flatlattice_scene_trunc.ply\n", "truncated"},
        {"mesh", kBase + "obstacles:\n  - mesh: no_such_mesh.stl\n", "no_such_mesh.stl"},
        {"startout",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nbody: {radius: 0.3, half_height: 0.1}\n"
         "start: {position: [-1, 0, 1.5]}\ngoal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n",
         "the start is outside the bounds"},
        {"startfast", kBase + "limits: {velocity: 1}\nstart: {position: [0.5, 0, 1.5], velocity: [2, 0, 0]}\n",
         "key 'start' appears twice in the scene"},
        {"startcoll", kBase + "obstacles:\n  - sphere: {center: [0.5, 0, 1.5], radius: 0.2}\n",
         "the start is in collision"},
        {"goalcoll", kBase + "obstacles:\n  - box: {center: [5.5, 0, 1.5], size: [0.2, 0.2, 0.2]}\n",
         "the goal is in collision"},
        {"planner", kBase + "planner: {name: RRTstar}\n", "unknown planner 'RRTstar'"},
        {"param", kBase + "planner: {hierarchical: true}\n", "has no parameter 'hierarchical'"},
        {"order", kBase + "planner: {order: 7}\n", "planner order must be 1, 2, 3 or 4"},
        {"grid3d", kBase + "obstacles:\n  - occupancy_map: whatever.yaml\n", "2-D scenes only"},
    };
    std::ofstream(::testing::TempDir() + "flatlattice_scene_trunc.ply", std::ios::binary)
        << "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty "
           "float z\nend_header\n12345678";
    for (const Case &c : cases)
    {
        const std::string path = write(c.name + ".yaml", c.text);
        const std::string err = errorOf(path);
        EXPECT_NE(err.find(c.expect), std::string::npos) << c.name << ": " << err;
        EXPECT_NE(err.find(path), std::string::npos) << c.name << ": " << err;
    }
    // a start beyond the limits (no duplicate keys this time)
    const std::string fast = write("fast.yaml",
                                   "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\n"
                                   "body: {radius: 0.3, half_height: 0.1}\nlimits: {velocity: 1}\n"
                                   "start: {position: [0.5, 0, 1.5], velocity: [2, 0, 0]}\n"
                                   "goal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n");
    EXPECT_NE(errorOf(fast).find("beyond the limits"), std::string::npos) << errorOf(fast);
    EXPECT_NE(errorOf(::testing::TempDir() + "flatlattice_scene_none.yaml").find("cannot be read"), std::string::npos);
}
