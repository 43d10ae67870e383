#include "flatlattice/collision/EllipsoidValidityChecker.h"
#include "flatlattice/collision/FclObstacles.h"
#include "flatlattice/core/Trajectory.h"
#include "flatlattice/io/PointCloudIO.h"
#include "flatlattice/io/Scene.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/planner/LatticePlanner.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using flatlattice::Scene;
using flatlattice::SceneError;

namespace
{
    const std::string kScenes = std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/";

    std::string write(const std::string &name, const std::string &text)
    {
        const std::string path = flatlattice::test::tempDir() + "scene_" + name;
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

// Every benchmark scene loads and builds its planner; the hard set's gaps are as their comments
// say, for a body swept across the wall at a fixed attitude (every 5 mm within 0.5 m of it): the
// slalom's slots pass it rolled by 45 degrees (a_y = +-10, or 5 with a_z = -5), not level nor
// rolled by 27 (a_y = 5);
// the letterbox passes it level and pitched by 17 degrees (a_x = 3), not by 25 (a_x = 4.6), and
// not at the start's height.
TEST(Scene, BenchmarkScenesLoadAndTheHardGapsAreAsDescribed)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const std::string dir = std::string(FLATLATTICE_SOURCE_DIR) + "/benchmarks/scenes/";
    int scenes = 0;
    for (const auto &entry : std::filesystem::directory_iterator(dir))
    {
        const Scene scene = Scene::load(entry.path().string());
        const auto planning = flatlattice::makeScenePlanning(scene);
        EXPECT_TRUE(planning.planner) << entry.path();
        EXPECT_EQ(planning.space->getOrder(), scene.order) << entry.path();
        ++scenes;
    }
    EXPECT_GE(scenes, 10);
    using flatlattice::Vec3;
    auto passes = [&](const std::string &name, double wall, double y, double z, const Vec3 &a)
    {
        const Scene scene = Scene::load(dir + name);
        const auto planning = flatlattice::makeScenePlanning(scene);
        ompl::base::ScopedState<> state(planning.space);
        for (int i = -100; i <= 100; ++i)
        {
            flatlattice::FlatState s;
            s.p() = Vec3(wall + 0.005 * i, y, z);
            s.d[2] = a;
            planning.space->setFlatState(state.get(), s);
            if (!planning.si->isValid(state.get()))
                return false;
        }
        return true;
    };
    for (const double wall : {1.7, 3.3})
    {
        const double y = wall < 2.0 ? 0.35 : -0.35;
        EXPECT_FALSE(passes("hard-slalom-jerk.yaml", wall, y, 1.5, Vec3::Zero())) << wall;
        EXPECT_TRUE(passes("hard-slalom-jerk.yaml", wall, y, 1.5, Vec3(0, 10, 0))) << wall;
        EXPECT_TRUE(passes("hard-slalom-jerk.yaml", wall, y, 1.5, Vec3(0, -10, 0))) << wall;
        EXPECT_FALSE(passes("hard-slalom-jerk.yaml", wall, y, 1.5, Vec3(0, 5, 0))) << wall;
        EXPECT_TRUE(passes("hard-slalom-jerk.yaml", wall, y, 1.5, Vec3(0, 5, -5))) << wall;    // 46 degrees
        EXPECT_FALSE(passes("hard-slalom-jerk.yaml", wall, -y, 1.5, Vec3(0, 10, 0))) << wall;  // no slot there
    }
    EXPECT_TRUE(passes("hard-letterbox-jerk.yaml", 2.02, 0, 1.0, Vec3::Zero()));
    EXPECT_TRUE(passes("hard-letterbox-jerk.yaml", 2.02, 0, 1.0, Vec3(3.0, 0, 0)));
    EXPECT_FALSE(passes("hard-letterbox-jerk.yaml", 2.02, 0, 1.0, Vec3(4.6, 0, 0)));
    EXPECT_FALSE(passes("hard-letterbox-jerk.yaml", 2.02, 0, 1.5, Vec3::Zero()));
}

TEST(Scene, EveryKeyIsReadAndParametersReachThePlanner)
{
    // a point cloud and a mesh beside the scene, relative paths
    flatlattice::writePointCloudPly(flatlattice::test::tempDir() + "scene_cloud.ply",
                                    {flatlattice::Vec3(3, 1.8, 2.8), flatlattice::Vec3(3, -1.8, 0.2)});
    std::ofstream(flatlattice::test::tempDir() + "scene_tri.obj") << "v 3 1.9 0\nv 3.2 1.9 0\nv 3 1.9 0.2\nf 1 2 3\n";
    const std::string path =
        write("full.yaml", kBase +
                               "obstacles:\n"
                               "  - point_cloud: scene_cloud.ply\n"
                               "  - mesh: scene_tri.obj\n"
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
        {"truncated", kBase + "obstacles:\n  - point_cloud: scene_trunc.ply\n", "truncated"},
        {"mesh", kBase + "obstacles:\n  - mesh: no_such_mesh.stl\n", "no_such_mesh.stl"},
        {"truncmesh", kBase + "obstacles:\n  - mesh: scene_trunc.stl\n", "scene_trunc.stl"},
        // the query is checked before the obstacles are read (the missing cloud is not reached)
        {"queryfirst",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nbody: {radius: 0.3, half_height: 0.1}\n"
         "start: {position: [0.5, 0, 1.5]}\ngoal: {position: [9, 0, 1.5], tolerance: 0.5}\n"
         "obstacles:\n  - point_cloud: no_such_cloud.ply\n",
         "line 4, column 7: the goal is outside the bounds (axis 0)"},
        // what the order's states cannot hold is refused, never ignored
        {"goalv1",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nbody: {radius: 0.3, half_height: 0.1}\n"
         "start: {position: [0.5, 0, 1.5]}\ngoal: {position: [5.5, 0, 1.5], tolerance: 0.5, velocity: [1, 0, 0], "
         "velocity_tolerance: 0.1}\nplanner: {order: 1}\n",
         "line 4, column 59: goal velocity needs planner order >= 2: the states of order 1 hold position only"},
        {"goalvt1",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nbody: {radius: 0.3, half_height: 0.1}\n"
         "start: {position: [0.5, 0, 1.5]}\ngoal: {position: [5.5, 0, 1.5], tolerance: 0.5, velocity_tolerance: 0.1}\n"
         "planner: {order: 1}\n",
         "goal velocity_tolerance needs planner order >= 2"},
        {"goala2",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nbody: {radius: 0.3, half_height: 0.1}\n"
         "start: {position: [0.5, 0, 1.5]}\ngoal: {position: [5.5, 0, 1.5], tolerance: 0.5, acceleration: [0, 0, 1]}\n"
         "planner: {order: 2}\n",
         "goal acceleration needs planner order >= 3: the states of order 2 hold position and velocity only"},
        {"starta2",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nbody: {radius: 0.3, half_height: 0.1}\n"
         "start: {position: [0.5, 0, 1.5], acceleration: [0, 0, 0]}\ngoal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n"
         "planner: {order: 2}\n",
         "start acceleration needs planner order >= 3"},
        {"startv1",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nbody: {radius: 0.3, half_height: 0.1}\n"
         "start: {position: [0.5, 0, 1.5], velocity: [0, 0, 0]}\ngoal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n"
         "planner: {order: 1}\n",
         "start velocity needs planner order >= 2"},
        // nesting beyond the YAML reader's bound: named as such, with the file (yaml-cpp says "bad file")
        {"deepflow", "bounds: " + std::string(5000, '[') + std::string(5000, ']') + "\n",
         "nests collections deeper than the YAML reader allows"},
        {"deepblock",
         "bounds:\n" +
             []
             {
                 std::string t;
                 for (int i = 0; i < 5000; ++i)
                     t += "- ";
                 return t;
             }() +
             "x\n",
         "nests collections deeper than the YAML reader allows"},
        // a huge scalar is quoted as a short excerpt
        {"hugescalar", kBase + "limits: {velocity: " + std::string(1000000, '9') + "x}\n",
         "limits velocity must be a number (got '999999999999"},
        // counts that would wrap to 4294967295 in OMPL's unsigned parameters, and sizes beyond bounds
        {"maxstates", kBase + "planner: {max_states: -1}\n", "max_states must be in 0..4294967295 (got -1)"},
        {"maxexp", kBase + "planner: {max_expansions: -5}\n", "max_expansions must be in 0..4294967295 (got -5)"},
        {"samples", kBase + "planner: {collision_samples: 100000000}\n", "collision_samples must be in 0..10000"},
        {"threads", kBase + "planner: {threads: 0}\n", "threads must be in 1..64 (got 0)"},
        {"usamples", kBase + "planner: {u_samples: 3e30}\n", "u_samples must be a whole number (got '3e30')"},
        {"fraction", kBase + "planner: {max_states: 2.9}\n", "max_states must be a whole number (got '2.9')"},
        {"wrap", kBase + "planner: {max_states: 4294967296}\n", "max_states must be in 0..4294967295 (got 4294967296)"},
        {"pathres", kBase + "planner: {path_resolution: 1e-8}\n", "path_resolution must be 0 or >= 0.0001"},
        {"goalout",
         "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\nbody: {radius: 0.3, half_height: 0.1}\n"
         "start: {position: [0.5, 0, 1.5]}\ngoal: {position: [7, 0, 1.5], tolerance: 0.5}\n",
         "the goal is outside the bounds"},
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
        {"param", kBase + "planner: {heuristic_weight: 2}\n", "has no parameter 'heuristic_weight'"},
        {"order", kBase + "planner: {order: 7}\n", "planner order must be 1, 2, 3 or 4"},
        {"grid3d", kBase + "obstacles:\n  - occupancy_map: whatever.yaml\n", "whatever.yaml"},
        {"cfg", kBase + "ompl_app: {problem: no_such.cfg}\n", "no_such.cfg"},
        {"device", kBase + "obstacles:\n  - point_cloud: scene_zero.ply\n", "is not a regular file"},
        {"devicemap", kBase + "obstacles:\n  - mesh: scene_zero.stl\n", "is not a regular file"},
    };
    for (const char *link : {"scene_zero.ply", "scene_zero.stl"})
    {
        std::filesystem::remove(flatlattice::test::tempDir() + link);
        std::filesystem::create_symlink("/dev/zero", flatlattice::test::tempDir() + link);
    }
    std::ofstream(flatlattice::test::tempDir() + "scene_trunc.ply", std::ios::binary)
        << "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty "
           "float z\nend_header\n12345678";
    {
        // a binary STL that promises 10 triangles and holds one
        std::ofstream stl(flatlattice::test::tempDir() + "scene_trunc.stl", std::ios::binary);
        const std::string header(80, ' ');
        const std::uint32_t count = 10;
        stl.write(header.data(), 80);
        stl.write(reinterpret_cast<const char *>(&count), 4);
        const std::string one(50, '\0');
        stl.write(one.data(), 50);
    }
    for (const Case &c : cases)
    {
        const std::string path = write(c.name + ".yaml", c.text);
        const std::string err = errorOf(path);
        EXPECT_NE(err.find(c.expect), std::string::npos) << c.name << ": " << err;
        EXPECT_NE(err.find(path), std::string::npos) << c.name << ": " << err;
        EXPECT_LT(err.size(), 400u + path.size()) << c.name << ": " << err.substr(0, 400);
    }
    // a scene whose read fails midway: an error naming the file, never a partial scene
    const std::string mem = flatlattice::test::tempDir() + "scene_mem.yaml";
    std::filesystem::create_symlink("/proc/self/mem", mem);
    EXPECT_NE(errorOf(mem).find("'" + mem + "': read error"), std::string::npos) << errorOf(mem);
    // a start beyond the limits (no duplicate keys this time)
    const std::string fast = write("fast.yaml",
                                   "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\n"
                                   "body: {radius: 0.3, half_height: 0.1}\nlimits: {velocity: 1}\n"
                                   "start: {position: [0.5, 0, 1.5], velocity: [2, 0, 0]}\n"
                                   "goal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n");
    EXPECT_NE(errorOf(fast).find("beyond the limits"), std::string::npos) << errorOf(fast);
    EXPECT_NE(errorOf(flatlattice::test::tempDir() + "scene_none.yaml").find("does not exist"), std::string::npos);
    std::filesystem::create_directories(flatlattice::test::tempDir() + "scene_dir.yaml");
    EXPECT_NE(errorOf(flatlattice::test::tempDir() + "scene_dir.yaml").find("is a directory"), std::string::npos);
}

namespace
{
    /// A cube as triangles, in OBJ text, vertices offset by `first`.
    std::string cubeObj(const flatlattice::Vec3 &lo, const flatlattice::Vec3 &hi, int first)
    {
        std::ostringstream s;
        for (int i = 0; i < 8; ++i)
            s << "v " << (i & 1 ? hi.x() : lo.x()) << " " << (i & 2 ? hi.y() : lo.y()) << " "
              << (i & 4 ? hi.z() : lo.z()) << "\n";
        const int f[12][3] = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                              {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
        for (const auto &t : f)
            s << "f " << t[0] + first << " " << t[1] + first << " " << t[2] + first << "\n";
        return s.str();
    }
}  // namespace

TEST(Scene, ReadsAnOmplAppProblemInInches)
{
    // an environment of our own making in OMPL.app's style: a pillar in inches, a [problem] file
    write("app_world.obj", cubeObj(flatlattice::Vec3(-10, -10, -60), flatlattice::Vec3(10, 10, 60), 1));
    write("app.cfg",
          "# made for this test\n[problem]\nrobot = quadrotor.dae\nworld = scene_app_world.obj\n"
          "start.x = -60\nstart.y = 0\nstart.z = 0\nstart.theta = 0\n"
          "goal.x = 60\ngoal.y = 0\ngoal.z = 0\n"
          "volume.min.x = -80\nvolume.min.y = -40\nvolume.min.z = -20\n"
          "volume.max.x = 80\nvolume.max.y = 40\nvolume.max.z = 20\n[planner]\nplanner = RRT\n");
    const std::string path = write("app.yaml",
                                   "ompl_app: {problem: scene_app.cfg, scale: 0.0254}\n"
                                   "body: {radius: 0.1, half_height: 0.05}\n"
                                   "goal: {tolerance: 0.2}\n"
                                   "planner: {order: 2, tau: 0.3, u_max: 2, rho: 10}\n");
    const Scene s = Scene::load(path);
    EXPECT_EQ(s.dim, 3u);
    EXPECT_NEAR((s.boundsLow - flatlattice::Vec3(-2.032, -1.016, -0.508)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((s.start.p() - flatlattice::Vec3(-1.524, 0, 0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((s.goal - flatlattice::Vec3(1.524, 0, 0)).norm(), 0.0, 1e-12);
    ASSERT_EQ(s.meshTriangles.size(), 36u);
    EXPECT_NEAR(s.meshTriangles.front().cwiseAbs().maxCoeff(), 1.524, 1e-9);  // scaled
    const auto planning = flatlattice::makeScenePlanning(s);
    planning.planner->setup();
    ASSERT_EQ(planning.planner->solve(ompl::base::plannerNonTerminatingCondition()),
              ompl::base::PlannerStatus::EXACT_SOLUTION);
    // around the pillar, not through it
    const auto &traj = *dynamic_cast<flatlattice::LatticePlanner &>(*planning.planner).getTrajectory();
    for (const auto &sample : traj.sample(0.01))
        EXPECT_FALSE(sample.state.p().head<2>().cwiseAbs().maxCoeff() < 0.254 + 0.1 - 1e-9) << sample.t;

    write("app_bad.cfg",
          "[problem]\nworld = scene_app_world.obj\nstart.x = 1\nstart.y = 2\ngoal.x = 1\n"
          "goal.y = 2\ngoal.z = 0\n");
    EXPECT_NE(errorOf(write("app_bad.yaml",
                            "ompl_app: {problem: scene_app_bad.cfg}\n"
                            "body: {radius: 0.1, half_height: 0.05}\ngoal: {tolerance: 0.2}\n"))
                  .find("[problem] needs 'start.z'"),
              std::string::npos);
    write("app_num.cfg", "[problem]\nworld = w.obj\nstart.x = one\n");
    EXPECT_NE(errorOf(write("app_num.yaml",
                            "ompl_app: {problem: scene_app_num.cfg}\n"
                            "body: {radius: 0.1, half_height: 0.05}\ngoal: {tolerance: 0.2}\n"))
                  .find("'start.x' must be a finite number (got 'one')"),
              std::string::npos);
}

TEST(Scene, ThreeDimensionalOccupancyMapsAreExactBoxes)
{
    // a 3-D grid in the authors' format: a wall of occupied cells at x in [1.0, 1.1) with a hole
    std::ostringstream g;
    g << "- start: [0.5, 0.5, 0.5]\n- goal: [1.5, 0.5, 0.5]\n- origin: [0, 0, 0]\n- dim: [20, 10, 10]\n"
         "- resolution: 0.1\n- data: [";
    for (int z = 0; z < 10; ++z)
        for (int y = 0; y < 10; ++y)
            for (int x = 0; x < 20; ++x)
            {
                const bool hole = y >= 3 && y < 7 && z >= 3 && z < 7;
                g << (x + y + z ? ", " : "") << (x == 10 && !hole ? 100 : 0);
            }
    g << "]\n";
    write("grid3.yaml", g.str());
    const std::string path = write("grid3scene.yaml",
                                   "bounds: {min: [0.1, 0.1, 0.1], max: [1.9, 0.9, 0.9]}\n"
                                   "obstacles:\n  - occupancy_map: scene_grid3.yaml\n"
                                   "body: {radius: 0.1, half_height: 0.05}\n"
                                   "start: {position: [0.5, 0.5, 0.5]}\n"
                                   "goal: {position: [1.5, 0.5, 0.5], tolerance: 0.15}\n"
                                   "planner: {order: 1, tau: 0.1, u_max: 1, rho: 1}\n");
    const Scene s = Scene::load(path);
    // the OctoMap equals the cells as boxes
    const flatlattice::OccupancyGrid grid =
        flatlattice::OccupancyGrid::load(flatlattice::test::tempDir() + "scene_grid3.yaml");
    flatlattice::FclObstacles boxes;
    for (int z = 0; z < 10; ++z)
        for (int y = 0; y < 10; ++y)
        {
            const flatlattice::Vec3 c(1.05, 0.05 + 0.1 * y, 0.05 + 0.1 * z);
            if (grid.blocked(c))
                boxes.addBox(c, flatlattice::Vec3::Constant(0.1));
        }
    const flatlattice::EllipsoidBody body(0.1, 0.05);
    int hits = 0;
    for (int i = 0; i < 400; ++i)
    {
        flatlattice::BodyPose pose;
        pose.position = flatlattice::Vec3(0.8 + 0.0015 * i, 0.1 + 0.002 * i, 0.9 - 0.0017 * i);
        const bool expected = boxes.collides(body, pose);
        hits += expected;
        EXPECT_EQ(s.obstacles->collides(body, pose), expected) << i;
    }
    EXPECT_GT(hits, 20);
    const auto planning = flatlattice::makeScenePlanning(s);
    planning.planner->setup();
    EXPECT_EQ(planning.planner->solve(ompl::base::plannerNonTerminatingCondition()),
              ompl::base::PlannerStatus::EXACT_SOLUTION);  // through the hole
    // an origin off the resolution's multiples cannot become an OctoMap
    std::string shifted = g.str();
    shifted.replace(shifted.find("origin: [0, 0, 0]"), 17, "origin: [0.05, 0, 0]");
    write("grid3s.yaml", shifted);
    flatlattice::FclObstacles f;
    EXPECT_THROW(
        f.addOccupancyGrid(flatlattice::OccupancyGrid::load(flatlattice::test::tempDir() + "scene_grid3s.yaml")),
        std::invalid_argument);
}

// The hierarchical issue's target on its bundled query: 125 jerk inputs on the skir cloud, where the
// authors' planner finds nothing within 100,000 expansions. At the scene's settings (the authors'
// ellipsoid demo, epsilon 2 included) the hierarchy must solve within 5,000 expansions of the jerk
// search, and the plain search must not.
TEST(Scene, SkirJerk125SolvesHierarchicallyWithinFiveThousandJerkExpansions)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const Scene s = Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/benchmarks/scenes/skir-jerk-125.yaml");
    ASSERT_EQ(s.order, 3u);
    for (const bool hierarchical : {true, false})
    {
        const auto planning = flatlattice::makeScenePlanning(
            s, "", {{"max_expansions", "5000"}, {"hierarchical", hierarchical ? "1" : "0"}});
        auto *lattice = dynamic_cast<flatlattice::LatticePlanner *>(planning.planner.get());
        ASSERT_NE(lattice, nullptr);
        EXPECT_EQ(lattice->getUSamples(), 2u);  // 5 values per axis: 125 inputs
        planning.planner->setup();
        const auto status = planning.planner->solve(ompl::base::plannerNonTerminatingCondition());
        std::printf("%s: %s after %llu jerk expansions (%llu in the priors)\n", hierarchical ? "hierarchical" : "plain",
                    status.asString().c_str(), lattice->expansions(), lattice->priorExpansions());
        if (!hierarchical)
        {
            EXPECT_EQ(status, ompl::base::PlannerStatus::APPROXIMATE_SOLUTION);
            continue;
        }
        ASSERT_EQ(status, ompl::base::PlannerStatus::EXACT_SOLUTION);
        EXPECT_LT(lattice->expansions(), 5000u);
        // the oracle: the scene's own per-state check and the limits, every millisecond
        const flatlattice::Trajectory &traj = *lattice->getTrajectory();
        ompl::base::ScopedState<> state(planning.space);
        for (double t = 0.0; t <= traj.duration(); t += 1e-3)
        {
            const flatlattice::FlatState x = traj.evaluate(t);
            planning.space->setFlatState(state.get(), x);
            ASSERT_TRUE(planning.si->isValid(state.get())) << "t = " << t;
            ASSERT_LE(x.v().cwiseAbs().maxCoeff(), 10.0 * (1 + 1e-9)) << "t = " << t;
            ASSERT_LE(x.a().cwiseAbs().maxCoeff(), 10.0 * (1 + 1e-9)) << "t = " << t;
        }
        EXPECT_LE((traj.end().p() - flatlattice::Vec3(1.5, 1.5, 5.5)).norm(), 0.5);
    }
}

// The bundled forest at jerk without its rho: the default time weight u_max^2 (400) reaches a first
// solution at the default epsilon in a fraction of the expansions a light weight (the authors' 10)
// needs, where the heuristic's effort term, which it underestimates most, would dominate.
TEST(Scene, TheDefaultTimeWeightFindsAFirstSolutionSoonAtJerk)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    Scene s = Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/benchmarks/scenes/forest-jerk.yaml");
    auto &params = s.plannerParams;
    const auto named = [](const std::string &key)
    { return [key](const std::pair<std::string, std::string> &p) { return p.first == key; }; };
    ASSERT_EQ(std::count_if(params.begin(), params.end(), named("rho")), 1);
    params.erase(std::remove_if(params.begin(), params.end(), named("rho")), params.end());
    params.erase(std::remove_if(params.begin(), params.end(), named("epsilon")), params.end());
    unsigned long long expansions[2] = {0, 0};
    for (const bool light : {false, true})
    {
        std::vector<std::pair<std::string, std::string>> overrides{{"max_expansions", "20000"}};
        if (light)
            overrides.emplace_back("rho", "10");
        const auto planning = flatlattice::makeScenePlanning(s, "", overrides);
        auto *lattice = dynamic_cast<flatlattice::LatticePlanner *>(planning.planner.get());
        ASSERT_NE(lattice, nullptr);
        EXPECT_DOUBLE_EQ(lattice->getRho(), light ? 10.0 : 400.0);  // u_max 20
        EXPECT_DOUBLE_EQ(lattice->getEpsilon(), 5.0);
        EXPECT_FALSE(lattice->isAnytime());  // (the scene's)
        planning.planner->setup();
        ASSERT_EQ(planning.planner->solve(ompl::base::plannerNonTerminatingCondition()),
                  ompl::base::PlannerStatus::EXACT_SOLUTION);
        expansions[light] = lattice->expansions();
    }
    std::printf("first solution: rho u_max^2 %llu expansions, rho 10 %llu\n", expansions[0], expansions[1]);
    EXPECT_LT(10 * expansions[0], expansions[1]);
}

TEST(Scene, FlightLimitsAreReadAndReachThePlanner)
{
    const std::string path =
        write("flight.yaml",
              kBase + "limits: {acceleration: 20, thrust_min: 2, thrust_max: 20, tilt_max: 40, body_rate_max: 6}\n");
    const Scene s = Scene::load(path);
    EXPECT_DOUBLE_EQ(s.thrustMin, 2.0);
    EXPECT_DOUBLE_EQ(s.thrustMax, 20.0);
    EXPECT_DOUBLE_EQ(s.tiltMax, 40.0);
    EXPECT_DOUBLE_EQ(s.bodyRateMax, 6.0);
    const auto planning = flatlattice::makeScenePlanning(s);
    auto *lattice = dynamic_cast<flatlattice::LatticePlanner *>(planning.planner.get());
    ASSERT_NE(lattice, nullptr);
    EXPECT_DOUBLE_EQ(lattice->getThrustMin(), 2.0);
    EXPECT_DOUBLE_EQ(lattice->getThrustMax(), 20.0);
    EXPECT_DOUBLE_EQ(lattice->getTiltMax(), 40.0);
    EXPECT_DOUBLE_EQ(lattice->getBodyRateMax(), 6.0);
    // and OMPL's planners meet the thrust and tilt limits at their states
    const auto *checker =
        dynamic_cast<const flatlattice::EllipsoidValidityChecker *>(planning.si->getStateValidityChecker().get());
    ASSERT_NE(checker, nullptr);
    EXPECT_DOUBLE_EQ(checker->settings().thrustMin, 2.0);
    EXPECT_DOUBLE_EQ(checker->settings().thrustMax, 20.0);
    EXPECT_DOUBLE_EQ(checker->settings().tiltMaxDeg, 40.0);
    ompl::base::ScopedState<flatlattice::FlatStateSpace> state(planning.space);
    flatlattice::FlatState tilted = s.start;
    tilted.a() = flatlattice::Vec3(9.0, 0.0, 0.0);  // a tilt of 42.5 degrees
    planning.space->setFlatState(state.get(), tilted);
    EXPECT_FALSE(planning.si->isValid(state.get()));
    tilted.a() = flatlattice::Vec3(8.0, 0.0, 0.0);  // 39.2 degrees
    planning.space->setFlatState(state.get(), tilted);
    EXPECT_TRUE(planning.si->isValid(state.get()));
    // unset: the planner's defaults (<limits> comes with Scene.h)
    const auto plain = flatlattice::makeScenePlanning(Scene::load(write("noflight.yaml", kBase)));
    auto *unset = dynamic_cast<flatlattice::LatticePlanner *>(plain.planner.get());
    ASSERT_NE(unset, nullptr);
    EXPECT_EQ(unset->getThrustMin(), 0.0);
    EXPECT_EQ(unset->getThrustMax(), std::numeric_limits<double>::infinity());
    EXPECT_EQ(unset->getTiltMax(), std::numeric_limits<double>::infinity());
    EXPECT_EQ(unset->getBodyRateMax(), std::numeric_limits<double>::infinity());
}

TEST(Scene, BadFlightLimitsNameTheKey)
{
    struct Case
    {
        std::string name, text, expect;
    };
    const std::vector<Case> cases{
        {"thrustneg", kBase + "limits: {thrust_min: -1}\n", "limits thrust_min must be >= 0"},
        {"thrustnan", kBase + "limits: {thrust_max: .nan}\n", "limits thrust_max must be finite"},
        {"thrustzero", kBase + "limits: {thrust_max: 0}\n", "limits thrust_max must be > 0"},
        {"thrustorder", kBase + "limits: {thrust_min: 12, thrust_max: 11}\n",
         "limits thrust_min must not exceed thrust_max"},
        {"tiltzero", kBase + "limits: {tilt_max: 0}\n", "limits tilt_max must be > 0"},
        {"tiltbig", kBase + "limits: {tilt_max: 181}\n", "limits tilt_max must be in (0, 180]"},
        {"tiltnan", kBase + "limits: {tilt_max: .nan}\n", "limits tilt_max must be finite"},
        {"ratenegative", kBase + "limits: {body_rate_max: -2}\n", "limits body_rate_max must be > 0"},
        {"rateorder", kBase + "limits: {body_rate_max: 2}\nplanner: {order: 2}\n",
         "limits body_rate_max needs planner order >= 3"},
    };
    for (const Case &c : cases)
    {
        const std::string path = write(c.name + ".yaml", c.text);
        const std::string err = errorOf(path);
        EXPECT_NE(err.find(c.expect), std::string::npos) << c.name << ": " << err;
        EXPECT_NE(err.find(path), std::string::npos) << c.name << ": " << err;
    }
}

TEST(Scene, AYawIsPlannedWhereItsRateIsLimited)
{
    const std::string base =
        "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\n"
        "body: {type: ellipsoid, radius: 0.3, half_height: 0.1}\n"
        "limits: {yaw_rate_max: 1.2}\n";
    const Scene yaw = Scene::load(write("yaw.yaml", base + "start: {position: [0.5, 0, 1.5], yaw: 0.7}\n"
                                                           "goal: {position: [5.5, 0, 1.5], tolerance: 0.5, yaw: -2.5, "
                                                           "yaw_tolerance: 0.15}\n"));
    EXPECT_TRUE(yaw.planYaw);
    EXPECT_EQ(yaw.yawRateMax, 1.2);
    EXPECT_EQ(yaw.start.yaw, 0.7);
    EXPECT_EQ(yaw.goalState.yaw, -2.5);
    EXPECT_EQ(yaw.goalYawTolerance, 0.15);
    const auto planning = flatlattice::makeScenePlanning(yaw);
    EXPECT_TRUE(planning.space->hasYaw());
    auto *lattice = dynamic_cast<flatlattice::LatticePlanner *>(planning.planner.get());
    ASSERT_NE(lattice, nullptr);
    EXPECT_EQ(lattice->getYawRateMax(), 1.2);
    EXPECT_EQ(lattice->getGoalYawTolerance(), 0.15);
    EXPECT_TRUE(std::isinf(lattice->getFovHalfAngle()));
    const Scene fov = Scene::load(write("yawfov.yaml",
                                        "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\n"
                                        "body: {type: ellipsoid, radius: 0.3, half_height: 0.1}\n"
                                        "limits: {yaw_rate_max: 1.2, fov_half_angle: 40, "
                                        "fov_min_speed: 0.8}\n"
                                        "start: {position: [0.5, 0, 1.5]}\n"
                                        "goal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n"));
    const auto fovPlanning = flatlattice::makeScenePlanning(fov);
    auto *fovLattice = dynamic_cast<flatlattice::LatticePlanner *>(fovPlanning.planner.get());
    ASSERT_NE(fovLattice, nullptr);
    EXPECT_EQ(fovLattice->getFovHalfAngle(), 40.0);
    EXPECT_EQ(fovLattice->getFovMinSpeed(), 0.8);
    EXPECT_EQ(planning.space->getFlatState(planning.pdef->getStartState(0)).yaw, 0.7);
    // the rate alone: planned from yaw 0, free at the goal; without it the yaw is held
    const Scene free = Scene::load(write("yawfree.yaml", base + "start: {position: [0.5, 0, 1.5]}\n"
                                                                "goal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n"));
    EXPECT_TRUE(free.planYaw);
    EXPECT_TRUE(std::isinf(free.goalYawTolerance));
    const Scene held = Scene::load(write("yawheld.yaml", kBase));
    EXPECT_FALSE(held.planYaw);
    EXPECT_FALSE(flatlattice::makeScenePlanning(held).space->hasYaw());
}

TEST(Scene, BadYawNamesTheKey)
{
    struct Case
    {
        std::string name, text, expect;
    };
    const std::string body =
        "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\n"
        "body: {type: ellipsoid, radius: 0.3, half_height: 0.1}\n";
    const std::string start = "start: {position: [0.5, 0, 1.5]}\n";
    const std::string goal = "goal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n";
    const std::vector<Case> cases{
        {"startyaw", body + "start: {position: [0.5, 0, 1.5], yaw: 1}\n" + goal, "start yaw needs limits yaw_rate_max"},
        {"goalyaw", body + start + "goal: {position: [5.5, 0, 1.5], tolerance: 0.5, yaw: 1, yaw_tolerance: 0.1}\n",
         "goal yaw needs limits yaw_rate_max"},
        {"notolerance",
         body + "limits: {yaw_rate_max: 1}\n" + start + "goal: {position: [5.5, 0, 1.5], tolerance: 0.5, yaw: 1}\n",
         "goal yaw needs goal yaw_tolerance"},
        {"noyaw",
         body + "limits: {yaw_rate_max: 1}\n" + start +
             "goal: {position: [5.5, 0, 1.5], tolerance: 0.5, yaw_tolerance: 0.1}\n",
         "goal yaw_tolerance needs goal yaw"},
        {"negtolerance",
         body + "limits: {yaw_rate_max: 1}\n" + start +
             "goal: {position: [5.5, 0, 1.5], tolerance: 0.5, yaw: 1, yaw_tolerance: -0.1}\n",
         "goal yaw_tolerance must be >= 0"},
        {"nanyaw", body + "limits: {yaw_rate_max: 1}\n" + "start: {position: [0.5, 0, 1.5], yaw: .nan}\n" + goal,
         "start yaw must be finite"},
        {"ratezero", body + "limits: {yaw_rate_max: 0}\n" + start + goal, "limits yaw_rate_max must be > 0"},
        {"ratenan", body + "limits: {yaw_rate_max: .nan}\n" + start + goal, "limits yaw_rate_max must be finite"},
        {"fovnoyaw", body + "limits: {fov_half_angle: 30}\n" + start + goal,
         "limits fov_half_angle needs limits yaw_rate_max"},
        {"fovzero", body + "limits: {yaw_rate_max: 1, fov_half_angle: 0}\n" + start + goal,
         "limits fov_half_angle must be > 0"},
        {"fovbig", body + "limits: {yaw_rate_max: 1, fov_half_angle: 181}\n" + start + goal,
         "limits fov_half_angle must be in (0, 180]"},
        {"fovspeedalone", body + "limits: {yaw_rate_max: 1, fov_min_speed: 1}\n" + start + goal,
         "limits fov_min_speed needs limits fov_half_angle"},
        {"fovspeedneg", body + "limits: {yaw_rate_max: 1, fov_half_angle: 30, fov_min_speed: -1}\n" + start + goal,
         "limits fov_min_speed must be > 0"},
        {"fovspeedzero", body + "limits: {yaw_rate_max: 1, fov_half_angle: 30, fov_min_speed: 0}\n" + start + goal,
         "limits fov_min_speed must be > 0"},
    };
    for (const Case &c : cases)
    {
        const std::string path = write(c.name + ".yaml", c.text);
        const std::string err = errorOf(path);
        EXPECT_NE(err.find(c.expect), std::string::npos) << c.name << ": " << err;
        EXPECT_NE(err.find(path), std::string::npos) << c.name << ": " << err;
    }
    // a turn of half a turn or more per primitive: refused when the planner is made
    const std::string fast = write("yawfast.yaml", body + "limits: {yaw_rate_max: 20}\n" + start + goal);
    try
    {
        auto planning = flatlattice::makeScenePlanning(Scene::load(fast));
        planning.planner->setup();
        ADD_FAILURE() << "a yaw rate of 20 rad/s at tau 0.2 s was accepted";
    }
    catch (const std::exception &e)
    {
        EXPECT_NE(std::string(e.what()).find("yaw_rate_max * tau"), std::string::npos) << e.what();
    }
}

TEST(Scene, CompoundBodiesAreReadAndChecked)
{
    const Scene quad = Scene::load(kScenes + "window-quadrotor.yaml");
    ASSERT_EQ(quad.bodyParts.size(), 5u);
    EXPECT_EQ(quad.bodyParts[0].offset, flatlattice::Vec3::Zero());
    EXPECT_DOUBLE_EQ(quad.bodyParts[0].shape.radius(), 0.1);
    EXPECT_DOUBLE_EQ(quad.bodyParts[0].shape.halfHeight(), 0.1);  // a sphere
    EXPECT_EQ(quad.bodyParts[4].offset, flatlattice::Vec3(-0.1768, -0.1768, 0.02));
    EXPECT_DOUBLE_EQ(quad.bodyParts[4].shape.halfHeight(), 0.04);
    EXPECT_THROW(quad.body(), std::logic_error);  // not one ellipsoid
    const flatlattice::CompoundBody body = quad.compoundBody();
    EXPECT_DOUBLE_EQ(body.reach(), quad.bodyRadius);
    const auto planning = flatlattice::makeScenePlanning(quad);
    const auto *checker =
        dynamic_cast<const flatlattice::EllipsoidValidityChecker *>(planning.si->getStateValidityChecker().get());
    ASSERT_NE(checker, nullptr);
    EXPECT_EQ(checker->shape().parts().size(), 5u);
    // an ellipsoid body is the compound of one part
    EXPECT_TRUE(Scene::load(kScenes + "window.yaml").compoundBody().isSingleEllipsoid());

    // the frame flies the slot rolled: its first plan, checked again every millisecond part by part
    auto *lattice = dynamic_cast<flatlattice::LatticePlanner *>(planning.planner.get());
    ASSERT_NE(lattice, nullptr);
    lattice->setAnytime(false);
    lattice->setMaxExpansions(3000);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ASSERT_EQ(planning.planner->solve(ompl::base::plannerNonTerminatingCondition()),
              ompl::base::PlannerStatus::EXACT_SOLUTION);
    const flatlattice::Trajectory &plan = *lattice->getTrajectory();
    double maxRoll = 0.0;
    for (double t = 0.0; t <= plan.duration(); t += 1e-3)
    {
        const flatlattice::FlatState st = plan.evaluate(t);
        const Eigen::Matrix3d R = flatlattice::CompoundBody::rotation(st.a());
        for (std::size_t i = 0; i < body.parts().size(); ++i)
            ASSERT_FALSE(quad.obstacles->collides(body.parts()[i].shape, body.partPose(i, st.p(), R))) << t;
        if (std::abs(st.p().x() - 2.02) < 0.02 + body.reach())
            maxRoll = std::max(maxRoll, std::abs(std::asin(R(2, 1))));
    }
    EXPECT_GT(maxRoll, 0.4);  // about 27 degrees at least, at the wall
}

TEST(Scene, BadCompoundBodiesNameTheCulprit)
{
    const std::string head =
        "bounds: {min: [0, -2, 0], max: [6, 2, 3]}\n"
        "start: {position: [0.5, 0, 1.5]}\n"
        "goal: {position: [5.5, 0, 1.5], tolerance: 0.5}\n";
    struct Case
    {
        std::string name, body, expect;
    };
    const std::vector<Case> cases{
        {"noparts", "{type: compound}", "compound body needs 'parts'"},
        {"empty", "{type: compound, parts: []}", "compound body parts must be a list of 1 to 64 parts"},
        {"notalist", "{type: compound, parts: 3}", "compound body parts must be a list"},
        {"partmap", "{type: compound, parts: [3]}", "body part 1 must be a map"},
        {"parttype", "{type: compound, parts: [{type: cube, radius: 1}]}",
         "body part 1 type must be ellipsoid or sphere (got 'cube')"},
        {"nested", "{type: compound, parts: [{type: compound}]}", "body part 1 type must be ellipsoid or sphere"},
        {"partradius", "{type: compound, parts: [{type: sphere, radius: 0.1}, {type: sphere, radius: -1}]}",
         "body part 2 radius must be"},
        {"sphereheight", "{type: compound, parts: [{type: sphere, radius: 0.1, half_height: 0.2}]}",
         "a sphere body part 1 has no half_height"},
        {"noheight", "{type: compound, parts: [{radius: 0.1}]}", "body part 1 needs 'half_height'"},
        {"offset", "{type: compound, parts: [{type: sphere, radius: 0.1, offset: [1, 2]}]}",
         "body part 1 offset must be a list of 3 numbers"},
        {"offsetnan", "{type: compound, parts: [{type: sphere, radius: 0.1, offset: [0, .nan, 0]}]}",
         "body part 1 offset[1] must be finite"},
        {"partkey", "{type: compound, parts: [{type: sphere, radius: 0.1, colour: red}]}",
         "unknown key 'colour' in body part 1"},
        {"compoundkey", "{type: compound, radius: 0.3, parts: [{type: sphere, radius: 0.1}]}",
         "unknown key 'radius' in compound body"},
        {"bodytype", "{type: blob, radius: 0.3}", "body type must be ellipsoid, sphere or compound (got 'blob')"},
    };
    for (const Case &c : cases)
    {
        const std::string path = write("compound-" + c.name + ".yaml", head + "body: " + c.body + "\n");
        const std::string err = errorOf(path);
        EXPECT_NE(err.find(c.expect), std::string::npos) << c.name << ": " << err;
        EXPECT_NE(err.find(path), std::string::npos) << c.name << ": " << err;
    }
    // 65 parts: refused, not checked at every instant
    std::string many = "{type: compound, parts: [";
    for (int i = 0; i < 65; ++i)
        many += std::string(i ? ", " : "") + "{type: sphere, radius: 0.1}";
    const std::string path = write("compound-many.yaml", head + "body: " + many + "]}\n");
    EXPECT_NE(errorOf(path).find("1 to 64 parts"), std::string::npos) << errorOf(path);
}
