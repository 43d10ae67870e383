// The flight loop (flight/FlightLoop.h) against brute force: the unknown space and the sensor
// against exhaustive checks of every element and dense samples of every body, the braking tail
// against its definition, and whole flights against an independent dense oracle and an
// independent replay of the scans. Budgets are expansions; no test reads the clock.
#include "FlightAudit.h"
#include "MotionMetrics.h"
#include "TestUtil.h"

#include <flatlattice/core/FlightLimits.h>
#include <flatlattice/flight/FlightLoop.h>
#include <flatlattice/io/PointCloudIO.h>
#include <flatlattice/io/Scene.h>
#include <flatlattice/planner/LatticePlanner.h>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/util/Console.h>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace fl = flatlattice;
using fl::Vec3;

namespace
{
    constexpr double kInf = std::numeric_limits<double>::infinity();
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

    std::string writeFile(const std::string &name, const std::string &text)
    {
        const std::string path = fl::test::tempDir() + name;
        std::ofstream(path) << text;
        return path;
    }

    Vec3 randomIn(fl::test::Random &rng, const Vec3 &lo, const Vec3 &hi)
    {
        return Vec3(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
    }

    Vec3 randomUnit(fl::test::Random &rng)
    {
        for (;;)
        {
            const Vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
            if (v.norm() > 0.1 && v.norm() <= 1.0)
                return v.normalized();
        }
    }

    /// Points of the surface of the ellipsoid (r, r, h) about z at the pose, dense.
    std::vector<Vec3> surface(const fl::EllipsoidBody &body, const fl::BodyPose &pose, int n = 24)
    {
        const Eigen::Matrix3d R = fl::CompoundBody::rotation(pose.zAxis * fl::kGravity - Vec3(0, 0, fl::kGravity));
        std::vector<Vec3> out;
        for (int i = 0; i <= n; ++i)
            for (int k = 0; k < 2 * n; ++k)
            {
                const double th = M_PI * i / n, ph = M_PI * k / n;
                const Vec3 x(std::sin(th) * std::cos(ph) * body.radius(), std::sin(th) * std::sin(ph) * body.radius(),
                             std::cos(th) * body.halfHeight());
                out.push_back(pose.position + R * x);
            }
        return out;
    }

    /// The distance from p to the nearest of the points.
    double nearest(const std::vector<Vec3> &points, const Vec3 &p)
    {
        double best = kInf;
        for (const Vec3 &q : points)
            best = std::min(best, (q - p).norm());
        return best;
    }

    /// A scene of shapes, a point cloud and a mesh spread over a 10 m cube, for the sensor's tests.
    fl::Scene mixedScene(fl::test::Random &rng)
    {
        std::vector<Vec3> cloud;
        for (int i = 0; i < 3000; ++i)
            cloud.push_back(randomIn(rng, Vec3(0, 0, 0), Vec3(10, 10, 10)));
        fl::writePointCloudPly(fl::test::tempDir() + "sensor-cloud.ply", cloud);
        std::string obj;
        for (int t = 0; t < 200; ++t)
        {
            const Vec3 c = randomIn(rng, Vec3(0, 0, 0), Vec3(10, 10, 10));
            for (int v = 0; v < 3; ++v)
            {
                const Vec3 p = c + randomUnit(rng) * rng.uniform(0.1, 1.5);
                obj += "v " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
            }
        }
        for (int t = 0; t < 200; ++t)
            obj += "f " + std::to_string(3 * t + 1) + " " + std::to_string(3 * t + 2) + " " +
                   std::to_string(3 * t + 3) + "\n";
        writeFile("sensor-mesh.obj", obj);
        std::string shapes;
        for (int i = 0; i < 12; ++i)
        {
            const Vec3 c = randomIn(rng, Vec3(0, 0, 0), Vec3(10, 10, 10));
            const char *kind = i % 3 == 0 ? "box" : i % 3 == 1 ? "cylinder" : "sphere";
            shapes += std::string("  - ") + kind + ": {center: [" + std::to_string(c.x()) + ", " +
                      std::to_string(c.y()) + ", " + std::to_string(c.z()) + "], " +
                      (i % 3 == 0   ? "size: [0.8, 1.5, 0.4]"
                       : i % 3 == 1 ? "radius: 0.4, height: 2"
                                    : "radius: 0.6") +
                      "}\n";
        }
        const std::string path = writeFile("sensor.yaml",
                                           "bounds: {min: [-2, -2, -2], max: [12, 12, 12]}\n"
                                           "obstacles:\n  - point_cloud: sensor-cloud.ply\n"
                                           "  - mesh: sensor-mesh.obj\n" +
                                               shapes +
                                               "body: {type: ellipsoid, radius: 0.3, half_height: 0.1}\n"
                                               "start: {position: [-1.5, -1.5, -1.5]}\n"
                                               "goal: {position: [11.5, 11.5, 11.5], tolerance: 0.3}\n");
        return fl::Scene::load(path);
    }

    /// A shape's points at spacing h: its distance from p, within h sqrt(3) / 2 of the truth.
    double shapeDistanceBrute(const fl::SceneObstacle &o, const Vec3 &p, double h)
    {
        double best = kInf;
        const Vec3 half = o.size / 2.0;
        for (double x = -half.x(); x <= half.x() + 1e-12; x += h)
            for (double y = -half.y(); y <= half.y() + 1e-12; y += h)
                for (double z = -half.z(); z <= half.z() + 1e-12; z += h)
                {
                    const Vec3 q = o.center + Vec3(x, y, z);
                    const Vec3 d = q - o.center;
                    const bool inside = o.kind == "box"        ? true
                                        : o.kind == "cylinder" ? d.head<2>().norm() <= half.x()
                                                               : d.norm() <= half.x();
                    if (inside)
                        best = std::min(best, (q - p).norm());
                }
        return best;
    }

    double triangleDistanceBrute(const Vec3 *v, const Vec3 &p, int n = 60)
    {
        double best = kInf;
        for (int i = 0; i <= n; ++i)
            for (int k = 0; i + k <= n; ++k)
            {
                const double a = static_cast<double>(i) / n, b = static_cast<double>(k) / n;
                best = std::min(best, (v[0] + a * (v[1] - v[0]) + b * (v[2] - v[0]) - p).norm());
            }
        return best;
    }

    /// The brute-force distance from p to a cube: the nearest of its points at spacing edge / n,
    /// within edge sqrt(3) / (2 n) above the truth.
    double cubeDistanceBrute(const fl::OccupiedCell &c, const Vec3 &p, int n = 10)
    {
        double best = kInf;
        for (int i = 0; i <= n; ++i)
            for (int j = 0; j <= n; ++j)
                for (int k = 0; k <= n; ++k)
                {
                    const Vec3 q = c.centre + c.edge * (Vec3(i, j, k) / n - Vec3::Constant(0.5));
                    best = std::min(best, (q - p).norm());
                }
        return best;
    }

    /// An OctoMap of the cells (x, y, z) (metres: cell centres at resolution `res`) written to a
    /// file of the test's folder.
    std::string writeOctomap(const std::string &name, double res, const std::vector<Vec3> &occupied)
    {
        octomap::OcTree tree(res);
        for (const Vec3 &c : occupied)
            tree.updateNode(
                octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())),
                true);
        tree.updateInnerOccupancy();
        tree.prune();
        const std::string path = fl::test::tempDir() + name;
        EXPECT_TRUE(tree.writeBinary(path));
        return path;
    }

    /// A scene of an OctoMap (random cells and a solid block), a 3-D occupancy map and a point
    /// cloud over a 6 m cube, for the sensor's tests of cubes.
    fl::Scene mapScene(fl::test::Random &rng)
    {
        std::vector<Vec3> cells;
        for (int i = 0; i < 400; ++i)
            cells.push_back(randomIn(rng, Vec3(0, 0, 0), Vec3(6, 6, 3)));
        for (int x = 0; x < 8; ++x)
            for (int y = 0; y < 8; ++y)
                for (int z = 0; z < 8; ++z)
                    cells.push_back(Vec3(3.2, 3.2, 0.8) + 0.1 * Vec3(x + 0.5, y + 0.5, z + 0.5));
        writeOctomap("sensor-map.bt", 0.1, cells);
        // a 3-D occupancy map of 0.25 m cells from (0, 0, 3): every 7th cell occupied
        std::string data;
        const int nx = 24, ny = 24, nz = 8;
        for (int i = 0; i < nx * ny * nz; ++i)
            data += std::string(i > 0 ? ", " : "") + (i % 7 == 0 ? "100" : "0");
        writeFile("sensor-grid.yaml", "- start: [0, 0, 0]\n- goal: [1, 1, 1]\n- origin: [0, 0, 3]\n- dim: [" +
                                          std::to_string(nx) + ", " + std::to_string(ny) + ", " + std::to_string(nz) +
                                          "]\n- resolution: 0.25\n- data: [" + data + "]\n");
        std::vector<Vec3> cloud;
        for (int i = 0; i < 500; ++i)
            cloud.push_back(randomIn(rng, Vec3(0, 0, 0), Vec3(6, 6, 6)));
        fl::writePointCloudPly(fl::test::tempDir() + "sensor-map-cloud.ply", cloud);
        const std::string path = writeFile("sensor-map.yaml",
                                           "bounds: {min: [-1, -1, -1], max: [7, 7, 7]}\n"
                                           "obstacles:\n  - octomap: sensor-map.bt\n"
                                           "  - occupancy_map: sensor-grid.yaml\n"
                                           "  - point_cloud: sensor-map-cloud.ply\n"
                                           "body: {type: ellipsoid, radius: 0.3, half_height: 0.1}\n"
                                           "start: {position: [-0.5, -0.5, -0.5]}\n"
                                           "goal: {position: [6.5, 6.5, 6.5], tolerance: 0.3}\n");
        return fl::Scene::load(path);
    }

    /// The lemma the loop's safety rests on, on `cases` random bodies about the sensor's scans: a
    /// body inside the known space touches `revealed` (the sensor's obstacles) exactly when it
    /// touches an obstacle of the whole scene. Returns how many bodies lay in the known space and
    /// how many of those touch; the first disagreement fails the test and ends the comparison.
    std::pair<int, int> compareInsideTheKnownSpace(const fl::Scene &scene, const fl::SensorModel &sensor,
                                                   const fl::Obstacles &revealed, fl::test::Random &rng, int cases)
    {
        const fl::UnknownSpace unknown(sensor.scans(), sensor.range());
        int known = 0, contacts = 0;
        for (int i = 0; i < cases; ++i)
        {
            const fl::EllipsoidBody body(rng.uniform(0.1, 0.4), rng.uniform(0.05, 0.4));
            const auto s = static_cast<std::size_t>(rng.integer(0, static_cast<int>(sensor.scans().size()) - 1));
            const fl::BodyPose pose{sensor.scans()[s] + randomUnit(rng) * rng.uniform(0.0, sensor.range()),
                                    randomUnit(rng)};
            if (pose.zAxis.z() <= 0.05 || unknown.collides(body, pose))
                continue;
            ++known;
            const bool truth = scene.obstacles->collides(body, pose);
            contacts += truth ? 1 : 0;
            if (revealed.collides(body, pose) != truth)
            {
                ADD_FAILURE() << "the revealed obstacles and the scene disagree at a body inside the known space ("
                              << (truth ? "the scene's touches" : "the scene's is free") << ")";
                break;
            }
        }
        return {known, contacts};
    }

    /// The wall flights' scene: jerk control through a wall at x = 4 whose opening lies off the
    /// straight line, the wall the given obstacle entry (a file of the test's folder).
    fl::Scene wallScene(const std::string &name, const std::string &obstacle)
    {
        return fl::Scene::load(
            writeFile(name,
                      "bounds: {min: [0, -2.5, 0.5], max: [8, 2.5, 2.5]}\n"
                      "obstacles:\n  - " +
                          obstacle +
                          "\n"
                          "body: {type: ellipsoid, radius: 0.25, half_height: 0.1}\n"
                          "limits: {velocity: 3, acceleration: 5, jerk: 20}\n"
                          "start: {position: [0.5, 0, 1.5]}\n"
                          "goal: {position: [7.5, 0, 1.5], tolerance: 0.4}\n"
                          "planner: {name: LatticePlanner, order: 3, tau: 0.3, u_max: 10, u_samples: 1, "
                          "epsilon: 5}\n"));
    }

    /// Settings for a deterministic flight: expansion budgets, no clock.
    fl::FlightLoopSettings budgeted(double range, unsigned int expansions)
    {
        fl::FlightLoopSettings s;
        s.sensorRange = range;
        s.planTimeLimit = kInf;
        s.planExpansions = expansions;
        s.maxFlightTime = 60.0;
        return s;
    }

    /// Everything a flight promises, checked independently of the loop (FlightAudit.h): no
    /// contact with the whole scene, the scans replayed, every commitment inside the space its
    /// scans made known and ending at rest or in the goal.
    void expectSafeFlight(const fl::Scene &scene, const fl::FlightLoopSettings &s, const fl::FlightResult &r)
    {
        ASSERT_FALSE(r.scans.empty());
        ASSERT_FALSE(r.commitments.empty());
        const auto audit = fl::bench::auditFlight(scene, s, r);
        EXPECT_TRUE(audit.ok()) << audit.problem;
    }

    fl::Scene forest()
    {
        return fl::Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/forest.yaml");
    }
}  // namespace

TEST(UnknownSpace, BodiesItCallsFreeLieWithinRangeOfAScan)
{
    fl::test::Random rng(fl::test::kSeed);
    std::vector<Vec3> scans;
    for (int i = 0; i < 6; ++i)
        scans.push_back(randomIn(rng, Vec3(0, 0, 0), Vec3(6, 6, 2)));
    const double range = 2.0;
    const fl::UnknownSpace unknown(scans, range);
    int free = 0, touching = 0;
    for (int i = 0; i < 3000; ++i)
    {
        const fl::EllipsoidBody body(rng.uniform(0.05, 0.5), rng.uniform(0.05, 0.5));
        const fl::BodyPose pose{randomIn(rng, Vec3(-1, -1, -1), Vec3(7, 7, 3)), randomUnit(rng)};
        const double margin = rng.uniform(0.0, 0.2);
        if (unknown.collides(body, pose, margin))
        {
            ++touching;
            continue;
        }
        ++free;
        for (const Vec3 &q : surface(body, pose))
            ASSERT_LE(nearest(scans, q), range - margin + 1e-9) << "a point of a free body outside every ball";
        // the distance is a lower bound: the body moved by less stays free of the unknown space
        const double d = unknown.distance(body, pose);
        const Vec3 moved = pose.position + randomUnit(rng) * 0.999 * d;
        for (const Vec3 &q : surface(body, {moved, pose.zAxis}))
            ASSERT_LE(nearest(scans, q), range + 1e-9);
    }
    EXPECT_GT(free, 300);
    EXPECT_GT(touching, 300);
    for (int i = 0; i < 2000; ++i)
    {
        const Vec3 q = randomIn(rng, Vec3(-1, -1, -1), Vec3(7, 7, 3));
        // a point at a positive bound lies inside a ball, and moving it by less keeps it inside
        const double bound = unknown.clearanceBound(q);
        if (bound > 0.0)
            ASSERT_LE(nearest(scans, q + randomUnit(rng) * 0.999 * bound), range + 1e-9);
        else
            ASSERT_GE(nearest(scans, q), range - 1e-9);
    }
    EXPECT_THROW(fl::UnknownSpace(scans, 0.0), std::invalid_argument);
    EXPECT_THROW(fl::UnknownSpace({Vec3(kNaN, 0, 0)}, 1.0), std::invalid_argument);
}

TEST(SensorModel, RevealsEveryElementWithinRangeAndNothingElse)
{
    fl::test::Random rng(fl::test::kSeed + 1);
    const fl::Scene scene = mixedScene(rng);
    const double range = 2.5;
    fl::SensorModel sensor(scene, range);
    EXPECT_EQ(sensor.revealedCount(), 0u);
    std::vector<Vec3> scans;
    std::size_t last = 0;
    for (int i = 0; i < 8; ++i)
    {
        scans.push_back(randomIn(rng, Vec3(0, 0, 0), Vec3(10, 10, 10)));
        sensor.scan(scans.back());
        ASSERT_GE(sensor.revealedCount(), last);
        last = sensor.revealedCount();
        // points: exactly those within range of a scan
        std::set<std::tuple<double, double, double>> revealed;
        for (const Vec3 &p : sensor.revealedPoints())
            revealed.insert({p.x(), p.y(), p.z()});
        EXPECT_EQ(revealed.size(), sensor.revealedPoints().size()) << "a point revealed twice";
        for (const Vec3 &p : scene.cloudPoints)
            ASSERT_EQ(revealed.count({p.x(), p.y(), p.z()}) == 1, nearest(scans, p) <= range);
        // triangles and shapes: against their densely sampled distance
        std::set<std::tuple<double, double, double>> seen;
        for (std::size_t t = 0; t < sensor.revealedTriangles().size(); t += 3)
        {
            const Vec3 c = (sensor.revealedTriangles()[t] + sensor.revealedTriangles()[t + 1] +
                            sensor.revealedTriangles()[t + 2]) /
                           3.0;
            seen.insert({c.x(), c.y(), c.z()});
        }
        for (std::size_t t = 0; t < scene.meshTriangles.size(); t += 3)
        {
            const Vec3 *v = &scene.meshTriangles[t];
            const Vec3 c = (v[0] + v[1] + v[2]) / 3.0;
            double brute = kInf;
            for (const Vec3 &s : scans)
                brute = std::min(brute, triangleDistanceBrute(v, s));
            const double tolerance = 3.0 * (v[1] - v[0]).norm() / 60 + 3.0 * (v[2] - v[0]).norm() / 60;
            if (seen.count({c.x(), c.y(), c.z()}))
                EXPECT_LE(brute, range + tolerance) << "triangle " << t / 3 << " revealed";
            else
                EXPECT_GT(brute, range) << "triangle " << t / 3 << " not revealed";
        }
        const std::set<std::size_t> shapes(sensor.revealedShapes().begin(), sensor.revealedShapes().end());
        for (std::size_t k = 0; k < scene.obstacleEntries.size(); ++k)
        {
            const auto &o = scene.obstacleEntries[k];
            if (o.kind != "box" && o.kind != "cylinder" && o.kind != "sphere")
                continue;
            double brute = kInf;
            for (const Vec3 &s : scans)
                brute = std::min(brute, shapeDistanceBrute(o, s, 0.05));
            if (shapes.count(k))
                EXPECT_LE(brute, range + 0.05) << o.kind << " " << k << " revealed";
            else
                EXPECT_GT(brute, range) << o.kind << " " << k << " not revealed";
        }
    }
    EXPECT_GT(sensor.revealedPoints().size(), 100u);
    EXPECT_GT(sensor.revealedTriangles().size(), 30u);
    EXPECT_FALSE(sensor.revealedShapes().empty());
    EXPECT_EQ(sensor.scans().size(), scans.size());
}

TEST(SensorModel, WhereTheUnknownSpaceIsNotTouchedTheRevealedObstaclesAreTheWholeScene)
{
    // the lemma the loop's safety rests on: a body inside the known space touches a revealed
    // obstacle exactly when it touches one of the whole scene
    fl::test::Random rng(fl::test::kSeed + 2);
    const fl::Scene scene = mixedScene(rng);
    const double range = 3.0;
    fl::SensorModel sensor(scene, range);
    for (int i = 0; i < 5; ++i)
        sensor.scan(randomIn(rng, Vec3(1, 1, 1), Vec3(9, 9, 9)));
    const auto revealed = sensor.obstacles();
    const auto [known, contacts] = compareInsideTheKnownSpace(scene, sensor, *revealed, rng, 20000);
    EXPECT_GT(known, 2000);
    EXPECT_GT(contacts, 50);
}

TEST(SensorModel, RevealsOctomapLeavesAndOccupancyCellsCubeByCube)
{
    fl::test::Random rng(fl::test::kSeed + 3);
    const fl::Scene scene = mapScene(rng);
    // the cubes of the scene: the octomap's occupied leaves, the occupancy map's occupied cells
    std::vector<fl::OccupiedCell> all;
    for (const auto &o : scene.obstacleEntries)
        all.insert(all.end(), o.cells.begin(), o.cells.end());
    ASSERT_GT(all.size(), 500u);
    const std::vector<Vec3> &cloud = scene.cloudPoints;
    ASSERT_EQ(cloud.size(), 500u) << "the cloud's points only, not the occupancy map's cells";
    const std::set<std::tuple<double, double, double>> cloudSet = [&]
    {
        std::set<std::tuple<double, double, double>> out;
        for (const Vec3 &p : cloud)
            out.insert({p.x(), p.y(), p.z()});
        return out;
    }();
    // 1.5 m: every cube through the buckets; 0.5 m: the solid block's leaf (edge 0.8 m) is larger
    // than a bucket and tried at every scan
    for (const double range : {1.5, 0.5})
    {
        fl::SensorModel sensor(scene, range);
        std::vector<Vec3> scans;
        for (int i = 0; i < 6; ++i)
        {
            scans.push_back(i == 5 ? Vec3(3.6, 3.6, 0.4) : randomIn(rng, Vec3(0.5, 0.5, 0.5), Vec3(5.5, 5.5, 5.5)));
            sensor.scan(scans.back());
            std::set<std::tuple<double, double, double, double>> revealed;
            for (const auto &c : sensor.revealedCells())
                revealed.insert({c.centre.x(), c.centre.y(), c.centre.z(), c.edge});
            ASSERT_EQ(revealed.size(), sensor.revealedCells().size()) << "a cube revealed twice";
            for (const auto &c : all)
            {
                // revealed: its sampled points (above the distance by at most edge sqrt(3) / 20)
                // come within range; not revealed: its clamped nearest point lies beyond it
                double brute = kInf, exact = kInf;
                const Vec3 half = Vec3::Constant(0.5 * c.edge);
                for (const Vec3 &q : scans)
                {
                    brute = std::min(brute, cubeDistanceBrute(c, q));
                    exact = std::min(exact, (q - q.cwiseMax(c.centre - half).cwiseMin(c.centre + half)).norm());
                }
                if (revealed.count({c.centre.x(), c.centre.y(), c.centre.z(), c.edge}) == 1)
                    ASSERT_LE(brute, range + c.edge * std::sqrt(3.0) / 20 + 1e-12) << "a cube revealed beyond range";
                else
                    ASSERT_GT(exact, range) << "a cube within range not revealed";
            }
            // the points revealed are the cloud's within range
            std::size_t within = 0;
            for (const Vec3 &p : cloud)
                within += nearest(scans, p) <= range ? 1 : 0;
            ASSERT_EQ(sensor.revealedPoints().size(), within);
            for (const Vec3 &p : sensor.revealedPoints())
                ASSERT_EQ(cloudSet.count({p.x(), p.y(), p.z()}), 1u) << "a revealed point not of the cloud";
        }
        bool largeSeen = false;
        for (const auto &c : sensor.revealedCells())
            largeSeen = largeSeen || c.edge > 0.5;
        EXPECT_TRUE(largeSeen) << "the block's leaf, seen from beside it";
        EXPECT_GT(sensor.revealedCells().size(), 20u);
        EXPECT_LT(sensor.revealedCells().size(), all.size());
        if (range > 1.0)
        {
            // the revealed cubes collide as the whole scene does where the unknown space is not touched
            const auto revealed = sensor.obstacles();
            const auto [known, contacts] = compareInsideTheKnownSpace(scene, sensor, *revealed, rng, 6000);
            EXPECT_GT(known, 500);
            EXPECT_GT(contacts, 30);
        }
    }
    // with an infinite range the scene's own obstacles serve, and everything counts as revealed
    fl::SensorModel allKnown(scene, kInf);
    EXPECT_EQ(allKnown.obstacles(), scene.obstacles);
    EXPECT_EQ(allKnown.revealedCount(), all.size() + cloud.size());
}

TEST(SensorModel, MapsItCannotRevealAreRefusedBeforeTheFlight)
{
    fl::test::Random rng(fl::test::kSeed + 4);
    const fl::Scene scene = mapScene(rng);
    auto refusal = [](const fl::Scene &s) { return fl::test::invalidArgumentOf([&] { fl::SensorModel(s, 2.0); }); };
    std::size_t octomap = 0;
    while (scene.obstacleEntries[octomap].kind != "octomap")
        ++octomap;
    // an octomap entry built in code without its cubes
    fl::Scene noCubes = scene;
    noCubes.obstacleEntries[octomap].cells.clear();
    noCubes.obstacleEntries[octomap].cellResolution = 0.0;
    EXPECT_NE(refusal(noCubes).find("no cubes"), std::string::npos) << refusal(noCubes);
    EXPECT_NO_THROW(fl::SensorModel(noCubes, kInf)) << "the scene's own obstacles serve an infinite range";
    // a cube of 2^27 grid cells
    fl::Scene huge = scene;
    huge.obstacleEntries[octomap].cells.push_back({Vec3(25.6, 25.6, 25.6), 51.2});
    EXPECT_NE(refusal(huge).find("2^24"), std::string::npos) << refusal(huge);
    // two maps of one resolution, 2^24 grid cells each: together too many for one OctoMap
    fl::Scene two = scene;
    two.obstacleEntries[octomap].cells = {{Vec3(12.8, 12.8, 12.8), 25.6}};
    fl::SceneObstacle second = two.obstacleEntries[octomap];
    second.cells = {{Vec3(-12.8, 12.8, 12.8), 25.6}};
    fl::Scene one = two;
    EXPECT_NO_THROW(fl::SensorModel(one, 2.0)) << "2^24 grid cells are allowed";
    two.obstacleEntries.push_back(second);
    EXPECT_NE(refusal(two).find("2^24"), std::string::npos) << refusal(two);
    // a cube off its map's grid
    fl::Scene off = scene;
    off.obstacleEntries[octomap].cells.push_back({Vec3(1.03, 1.05, 1.05), 0.1});
    EXPECT_NE(refusal(off).find("off the grid"), std::string::npos) << refusal(off);
}

TEST(FlightLoop, AnOctomapWallIsFlownSafelyAsItIsRevealed)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    // a wall of 0.1 m cells at x = 4 with a 1.2 m opening off the straight line, seen from 2.5 m
    std::vector<Vec3> wall;
    for (int j = 0; j < 60; ++j)
        for (int k = 0; k < 30; ++k)
        {
            const double y = -3.0 + 0.1 * (j + 0.5), z = 0.1 * (k + 0.5);
            if (!(y > 0.3 && y < 1.5 && z > 0.8 && z < 2.2))
                wall.push_back(Vec3(4.05, y, z));
        }
    writeOctomap("wall.bt", 0.1, wall);
    const fl::Scene scene = wallScene("octowall.yaml", "octomap: wall.bt");
    const auto settings = budgeted(2.5, 20000);
    const fl::FlightResult r = fl::flyScene(scene, settings);
    ASSERT_EQ(r.status, fl::FlightStatus::Reached) << r.reason;
    ASSERT_EQ(scene.obstacleEntries.size(), 1u);
    EXPECT_GT(r.revealedCells.size(), 0u);
    EXPECT_LT(r.revealedCells.size(), scene.obstacleEntries[0].cells.size()) << "parts of the wall stay unseen";
    expectSafeFlight(scene, settings, r);
}

TEST(SensorModel, ScenesItCannotRevealAreRefused)
{
    const fl::Scene grid = fl::Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/corridor.yaml");
    EXPECT_NE(fl::test::messageOf<std::invalid_argument>([&] { fl::SensorModel(grid, 5.0); }).find("point robot"),
              std::string::npos);
    const fl::Scene f = forest();
    for (const double bad : {0.0, -1.0, kNaN})
        EXPECT_NE(fl::test::messageOf<std::invalid_argument>([&] { fl::SensorModel(f, bad); }).find("sensor range"),
                  std::string::npos);
}

TEST(BrakingPrimitives, BringEveryOrderToRestInOrderMinusOnePieces)
{
    fl::test::Random rng(fl::test::kSeed + 3);
    for (unsigned int order = 1; order <= fl::kMaxOrder; ++order)
        for (int i = 0; i < 500; ++i)
        {
            fl::FlatState s;
            for (unsigned int m = 0; m < order; ++m)
                s.d[m] = randomIn(rng, Vec3(-5, -5, -5), Vec3(5, 5, 5));
            const double tau = rng.uniform(0.05, 3.0);
            const auto pieces = fl::brakingPrimitives(s, tau, order, 3);
            ASSERT_EQ(pieces.size(), order - 1);
            fl::FlatState at = s;
            for (const auto &p : pieces)
            {
                EXPECT_TRUE(p.start().equalTo(at, order));
                EXPECT_EQ(p.duration(), tau);
                at = p.end();
            }
            double scale = 1.0;
            for (unsigned int m = 1; m < order; ++m)
                scale = std::max(scale, s.d[m].norm() * std::pow(tau, -static_cast<double>(m)));
            for (unsigned int m = 1; m < order; ++m)
                EXPECT_LT(at.d[m].norm(), 1e-9 * scale * std::pow(std::max(1.0, tau), 4.0))
                    << "order " << order << " derivative " << m;
        }
    const auto planar = fl::brakingPrimitives(fl::FlatState{}, 1.0, 3, 2);
    EXPECT_EQ(planar.size(), 2u);
    EXPECT_THROW(fl::brakingPrimitives(fl::FlatState{}, 0.0, 3, 3), std::invalid_argument);
    EXPECT_THROW(fl::brakingPrimitives(fl::FlatState{}, kNaN, 3, 3), std::invalid_argument);
}

TEST(FlightLoop, ForestAtAccelerationWithAShortSensorIsFlownSafelyToTheGoal)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const fl::Scene scene = forest();
    const auto settings = budgeted(3.0, 20000);
    const fl::FlightResult r = fl::flyScene(scene, settings);
    ASSERT_EQ(r.status, fl::FlightStatus::Reached) << r.reason;
    EXPECT_LE((r.executed.evaluate(r.goalTime).p() - scene.goal).norm(), scene.goalTolerance + 1e-9);
    EXPECT_GT(r.replans.size(), 5u) << "a short sensor should make the loop replan";
    EXPECT_LT(r.revealedShapes.size(), 24u) << "some trees stay unseen";
    expectSafeFlight(scene, settings, r);
    // the plans are LatticePlanner's: each starts where the vehicle is when it is ready
    for (const auto &[start, plan] : r.plans)
        EXPECT_LT((plan.start().p() - r.executed.evaluate(start).p()).norm(), 1e-6);
    std::size_t reused = 0;
    for (const auto &p : r.replans)
        reused += p.reused ? 1 : 0;
    EXPECT_GT(reused, 0u) << "the plan flown should often still hold";
}

TEST(FlightLoop, JerkThroughARevealedCloudWallIsFlownSafely)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    // a wall of points at x = 4 with a 1.2 m opening off the straight line, seen from 2.5 m
    std::vector<Vec3> wall;
    for (double y = -3.0; y <= 3.0; y += 0.1)
        for (double z = 0.0; z <= 3.0; z += 0.1)
            if (!(y > 0.3 && y < 1.5 && z > 0.8 && z < 2.2))
                wall.push_back(Vec3(4.0, y, z));
    fl::writePointCloudPly(fl::test::tempDir() + "wall.ply", wall);
    const fl::Scene scene = wallScene("wall.yaml", "point_cloud: wall.ply");
    const auto settings = budgeted(2.5, 20000);
    const fl::FlightResult r = fl::flyScene(scene, settings);
    ASSERT_EQ(r.status, fl::FlightStatus::Reached) << r.reason;
    EXPECT_LT(r.revealedPoints.size(), wall.size());
    expectSafeFlight(scene, settings, r);
    const fl::FlightExtrema flight = fl::flightExtrema(r.executed);
    EXPECT_TRUE(flight.attitudeContinuous);
}

TEST(FlightLoop, WithAnInfiniteRangeTheFirstPlanIsTheOneShotPlan)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const fl::Scene scene = forest();
    const auto settings = budgeted(kInf, 200000);
    const fl::FlightResult r = fl::flyScene(scene, settings);
    ASSERT_EQ(r.status, fl::FlightStatus::Reached) << r.reason;
    ASSERT_FALSE(r.plans.empty());
    auto planning = fl::makeScenePlanning(scene, "", {{"anytime", "false"}, {"max_expansions", "200000"}});
    planning.planner->setup();
    ASSERT_EQ(planning.planner->solve(ompl::base::plannerNonTerminatingCondition()),
              ompl::base::PlannerStatus::EXACT_SOLUTION);
    const auto &oneShot = *dynamic_cast<fl::LatticePlanner &>(*planning.planner).getTrajectory();
    const fl::Trajectory &first = r.plans.front().second;
    ASSERT_EQ(first.size(), oneShot.size());
    for (std::size_t i = 0; i < first.size(); ++i)
    {
        EXPECT_EQ(first.primitives()[i].input(), oneShot.primitives()[i].input()) << "primitive " << i;
        EXPECT_EQ(first.primitives()[i].duration(), oneShot.primitives()[i].duration()) << "primitive " << i;
    }
    expectSafeFlight(scene, settings, r);
}

TEST(FlightLoop, AReusedPlanCostsWhatAFreshSearchFindsAtEpsilonOne)
{
    // obstacles are only added, so the rest of a lattice-optimal plan is optimal from its node:
    // at every reused plan a search from scratch on the same map finds the same cost
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const fl::Scene scene = forest();  // epsilon 1, anytime off
    auto settings = budgeted(3.0, 200000);
    settings.compareWithScratch = true;
    const fl::FlightResult r = fl::flyScene(scene, settings);
    ASSERT_EQ(r.status, fl::FlightStatus::Reached) << r.reason;
    std::size_t reused = 0, searched = 0;
    for (const auto &p : r.replans)
    {
        if (!p.reused)
        {
            searched += p.status == "Exact solution" ? 1 : 0;
            EXPECT_TRUE(std::isnan(p.scratchCost));
            continue;
        }
        ++reused;
        EXPECT_EQ(p.expansions, 0u);
        ASSERT_FALSE(std::isnan(p.scratchCost)) << "at " << p.t << " s";
        EXPECT_NEAR(p.cost, p.scratchCost, 1e-9 * p.scratchCost) << "at " << p.t << " s";
    }
    EXPECT_GT(reused, 3u);
    EXPECT_GT(searched, 0u);
    expectSafeFlight(scene, settings, r);
    // and without reuse every plan is a search
    settings.reusePlans = false;
    settings.compareWithScratch = false;
    const fl::FlightResult fresh = fl::flyScene(scene, settings);
    ASSERT_EQ(fresh.status, fl::FlightStatus::Reached) << fresh.reason;
    for (const auto &p : fresh.replans)
        EXPECT_FALSE(p.reused);
    expectSafeFlight(scene, settings, fresh);
}

TEST(FlightLoop, APeriodLongerThanWhatTheSensorKnowsFliesStopAndGo)
{
    // a plan every 2 s with a 3 m sensor: a cut 2 s into a plan leaves the known space, so
    // shorter cuts are committed, each braking before the next plan
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const fl::Scene scene = forest();
    auto settings = budgeted(3.0, 20000);
    settings.replanPeriod = 2.0;
    const fl::FlightResult r = fl::flyScene(scene, settings);
    ASSERT_EQ(r.status, fl::FlightStatus::Reached) << r.reason;
    expectSafeFlight(scene, settings, r);
    bool stopped = false;  // the vehicle came to rest on the way
    for (const auto &c : r.commitments)
        for (unsigned int m = 1; m < scene.order; ++m)
            stopped = stopped || (!c.toGoal && c.primitives.front().start().d[m].norm() < 1e-9 && c.from > 0.0);
    EXPECT_TRUE(stopped);
}

TEST(FlightLoop, AMovingStartBrakesInsideWhatTheFirstScanKnows)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    fl::Scene moving = forest();
    moving.start.v() = Vec3(2, 0.5, 0);
    const auto settings = budgeted(3.0, 20000);
    const fl::FlightResult r = fl::flyScene(moving, settings);
    ASSERT_EQ(r.status, fl::FlightStatus::Reached) << r.reason;
    EXPECT_EQ(r.executed.start().v(), Vec3(2, 0.5, 0));
    expectSafeFlight(moving, settings, r);
    // the first scan's known space, brute force: the flight up to the first plan's start in it
    const double reach = moving.compoundBody().reach();
    for (const auto &sample : r.executed.sample(1e-3))
    {
        if (sample.t > r.commitments.front().from)
            break;
        ASSERT_LE((sample.state.p() - r.scans.front()).norm(), settings.sensorRange - reach + 1e-9) << sample.t;
    }
    // too fast to stop inside 0.5 m: nothing is flown
    moving.start.v() = Vec3(3.5, 0, 0);
    const fl::FlightResult stuck = fl::flyScene(moving, budgeted(0.8, 20000));
    EXPECT_EQ(stuck.status, fl::FlightStatus::Stuck);
    EXPECT_NE(stuck.reason.find("braking tail"), std::string::npos) << stuck.reason;
    EXPECT_TRUE(stuck.executed.empty());
}

TEST(FlightLoop, AGoalRevealedInsideAnObstacleEndsAsUnreachable)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const std::string path = writeFile("buried.yaml",
                                       "bounds: {min: [0, -2, 0.5], max: [10, 2, 2.5]}\n"
                                       "obstacles:\n  - box: {center: [9, 0, 1.5], size: [1, 1, 1]}\n"
                                       "body: {type: ellipsoid, radius: 0.2, half_height: 0.1}\n"
                                       "limits: {velocity: 2, acceleration: 3}\n"
                                       "start: {position: [0.5, 0, 1.5]}\n"
                                       "goal: {position: [9, 0, 1.5], tolerance: 0.2}\n"
                                       "planner: {name: LatticePlanner, order: 2, tau: 0.3, u_max: 3, "
                                       "u_samples: 1, epsilon: 3}\n");
    const fl::Scene scene = fl::Scene::load(path);
    const auto settings = budgeted(3.0, 20000);
    const fl::FlightResult r = fl::flyScene(scene, settings);
    EXPECT_EQ(r.status, fl::FlightStatus::GoalUnreachable) << r.reason;
    EXPECT_NE(r.reason.find("goal is in collision"), std::string::npos) << r.reason;
    EXPECT_GT(r.replans.size(), 1u) << "the goal is seen only on the way";
    const fl::DenseMotionOracle oracle(scene.compoundBody(), scene.obstacles, nullptr);
    EXPECT_TRUE(oracle.collisionFree(r.executed));
    // the vehicle ends at rest
    for (unsigned int m = 1; m < scene.order; ++m)
        EXPECT_LT(r.executed.end().d[m].norm(), 1e-6);
}

TEST(FlightLoop, BadSettingsNameTheCulprit)
{
    const fl::Scene scene = forest();
    auto message = [&](const fl::FlightLoopSettings &s)
    { return fl::test::messageOf<std::invalid_argument>([&] { fl::flyScene(scene, s); }); };
    auto with = [](auto change)
    {
        fl::FlightLoopSettings s;
        change(s);
        return s;
    };
    for (const double bad : {0.0, -2.0, kNaN})
        EXPECT_NE(message(with([&](auto &s) { s.sensorRange = bad; })).find("sensor range"), std::string::npos);
    for (const double bad : {0.0, -1.0, kNaN, kInf})
        EXPECT_NE(message(with([&](auto &s) { s.replanPeriod = bad; })).find("replan period"), std::string::npos);
    for (const double bad : {0.0, 0.3, kNaN})
        EXPECT_NE(message(with([&](auto &s) { s.sensorPeriod = bad; })).find("sensor period"), std::string::npos);
    for (const double bad : {-1.0, kNaN})
        EXPECT_NE(message(with([&](auto &s) { s.planTimeLimit = bad; })).find("plan time limit"), std::string::npos);
    for (const double bad : {0.0, kNaN, kInf})
        EXPECT_NE(message(with([&](auto &s) { s.maxFlightTime = bad; })).find("max flight time"), std::string::npos);
    EXPECT_NE(message(with([](auto &s) { s.maxStalls = 0; })).find("max stalls"), std::string::npos);
    // a planner parameter it does not know fails before the flight, naming it
    EXPECT_THROW(fl::flyScene(scene, {}, {{"no_such_parameter", "1"}}), fl::SceneError);
}

TEST(FlightLoop, AGapPassableOnlyAtAYawIsFlownTurnedAsItIsRevealed)
{
    // slot-yaw.yaml: a frame 0.8 m across through a 0.4 m slot, which it passes only turned by
    // about a quarter turn; the wall 1.5 m ahead, seen from 1.5 m. The plans turn the yaw (the
    // yaw held, no plan passes), the flight reaches the goal within its yaw tolerance, and the
    // audit finds every promise kept (the turned frame against the whole scene, the yaw's rate
    // and continuity, the goal's yaw).
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const fl::Scene scene = fl::Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/slot-yaw.yaml");
    const auto settings = budgeted(1.5, 5000);
    const fl::FlightResult r = fl::flyScene(scene, settings);
    ASSERT_EQ(r.status, fl::FlightStatus::Reached) << r.reason;
    expectSafeFlight(scene, settings, r);
    EXPECT_GT(r.replans.size(), 3u);
    EXPECT_LE(std::abs(fl::wrapAngle(r.executed.end().yaw - scene.goalState.yaw)), scene.goalYawTolerance);
    // through the slot (the frame's centre at the wall) it is turned by more than 1 rad
    double crossing = -1.0;
    for (const auto &sample : r.executed.sample(1e-3))
        if (crossing < 0.0 && sample.state.p().x() >= 2.02)
            crossing = std::abs(fl::wrapAngle(sample.state.yaw));
    EXPECT_GT(crossing, 1.0);
    EXPECT_LE(r.executed.maxYawRate(), scene.yawRateMax);
    // the plans start at the vehicle's yaw where it is when they are ready
    for (const auto &[start, plan] : r.plans)
        EXPECT_LT(std::abs(plan.start().yaw - r.executed.evaluate(start).yaw), 1e-9);
    // the goal's position reached at rest is not the goal while the yaw is off: the vehicle
    // starting there turned half round turns to the goal's yaw first, and arrives when it has
    fl::Scene turned = scene;
    turned.start.p() = scene.goal;
    turned.start.yaw = 3.0;
    const fl::FlightResult t = fl::flyScene(turned, settings);
    ASSERT_EQ(t.status, fl::FlightStatus::Reached) << t.reason;
    expectSafeFlight(turned, settings, t);
    EXPECT_GT(t.executed.duration(), 1.0);
    EXPECT_LE(std::abs(fl::wrapAngle(t.executed.evaluate(t.goalTime).yaw - scene.goalState.yaw)),
              scene.goalYawTolerance);
}

TEST(FlightLoop, TheHeadingFollowsTheVelocityInFlight)
{
    // the forest, the start facing away from the goal, the heading within 30 degrees of the
    // horizontal velocity above 0.5 m/s: every plan and braking tail keeps it, so the flight does
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    fl::Scene scene = forest();
    scene.planYaw = true;
    scene.yawRateMax = 1.5;
    scene.start.yaw = 2.5;
    scene.fovHalfAngle = 30.0;
    scene.fovMinSpeed = 0.5;
    const auto settings = budgeted(3.0, 20000);
    const fl::FlightResult r = fl::flyScene(scene, settings);
    ASSERT_EQ(r.status, fl::FlightStatus::Reached) << r.reason;
    expectSafeFlight(scene, settings, r);
    EXPECT_GT(r.executed.maxYawRate(), 0.0);
    EXPECT_LE(fl::sampleFlight(r.executed, 1e-3, 0.5).maxHeadingErrorDeg, 30.0 + 1e-9);
    // the constraint binds: without it the flight faces away for a while
    fl::Scene free = scene;
    free.fovHalfAngle = kInf;
    const fl::FlightResult unconstrained = fl::flyScene(free, settings);
    ASSERT_EQ(unconstrained.status, fl::FlightStatus::Reached) << unconstrained.reason;
    EXPECT_GT(fl::sampleFlight(unconstrained.executed, 1e-3, 0.5).maxHeadingErrorDeg, 30.0);
}
