#include "flatlattice/collision/FclObstacles.h"

#include "flatlattice/collision/EllipsoidValidityChecker.h"
#include "flatlattice/ompl/FlatStateSpace.h"

#include "TestUtil.h"
#include "collision/EllipsoidCheckerProbe.h"
#include "collision/ShapeDistance.h"

#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <ompl/base/SpaceInformation.h>
#include <assimp/Importer.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <future>
#include <iostream>
#include <iterator>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

using flatlattice::BodyPose;
using flatlattice::EllipsoidBody;
using flatlattice::FclObstacles;
using flatlattice::TriangleMesh;
using flatlattice::Vec3;

namespace
{
    constexpr double kPi = 3.14159265358979323846;

    BodyPose randomPose(flatlattice::test::Random &rng, const Vec3 &lo, const Vec3 &hi)
    {
        BodyPose pose;
        pose.position = Vec3(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
        const double tilt = rng.uniform(0, kPi / 2), az = rng.uniform(-kPi, kPi);
        pose.zAxis = Vec3(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az), std::cos(tilt));
        return pose;
    }

    /// Samples of a triangle: every point of it lies within `spacing` of one.
    void sampleTriangle(const Vec3 &a, const Vec3 &b, const Vec3 &c, double spacing, std::vector<Vec3> &out)
    {
        const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
        const int k = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
        for (int i = 0; i <= k; ++i)
            for (int j = 0; i + j <= k; ++j)
                out.push_back(a + (b - a) * (static_cast<double>(i) / k) + (c - a) * (static_cast<double>(j) / k));
    }

    /// Compares collides() with the distance to dense samples; cases within the sampling error
    /// are skipped. Returns how many cases were decided.
    int compareWithSamples(const FclObstacles &obstacles, const std::vector<Vec3> &samples, double error,
                           flatlattice::test::Random &rng, const Vec3 &lo, const Vec3 &hi, int cases, int *hits)
    {
        int decided = 0;
        for (int i = 0; i < cases; ++i)
        {
            const EllipsoidBody body(rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.3));
            BodyPose pose = randomPose(rng, lo, hi);
            if (i % 4 >= 2)  // half the poses close to the geometry's surface, where it is hard
                pose.position =
                    samples[static_cast<std::size_t>(rng.integer(0, static_cast<int>(samples.size()) - 1))] +
                    rng.vector(0.4, 3);
            const double margin = i % 2 == 0 ? 0.0 : rng.uniform(0.0, 0.1);
            const double tolerance = 1e-6;  // FCL's GJK tolerance
            // samples farther than this from the centre are farther than margin + error from the body
            const double relevant = body.reach() + margin + error + 2 * tolerance;
            double d = 1e9;
            for (const Vec3 &s : samples)
                if ((s - pose.position).squaredNorm() <= relevant * relevant)
                    d = std::min(d, body.distance(pose, s));
            bool expected;
            if (d <= margin - tolerance)
                expected = true;  // a sample is within the margin: the geometry is too
            else if (d > margin + error + tolerance)
                expected = false;  // every point of the geometry is farther than the margin
            else
                continue;
            ++decided;
            *hits += expected;
            EXPECT_EQ(obstacles.collides(body, pose, margin), expected)
                << "case " << i << " d " << d << " margin " << margin << " at " << pose.position.transpose();
        }
        return decided;
    }

    TriangleMesh boxMesh(const Vec3 &lo, const Vec3 &hi)
    {
        TriangleMesh m;
        for (int i = 0; i < 8; ++i)
            m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
        const unsigned int faces[12][3] = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                                           {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
        for (const auto &f : faces)
            m.triangles.push_back({{f[0], f[1], f[2]}});
        return m;
    }

    void writeObj(const std::string &path, const TriangleMesh &m)
    {
        std::ofstream out(path);
        for (const Vec3 &v : m.vertices)
            out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
        for (const auto &t : m.triangles)
            out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
    }

    std::string errorOf(const std::function<void()> &f)
    {
        try
        {
            f();
        }
        catch (const std::exception &e)
        {
            return e.what();
        }
        return "";
    }
}  // namespace

TEST(FclObstacles, BoxAgreesWithDenseSampling)
{
    flatlattice::test::Random rng;
    FclObstacles obstacles;
    const Vec3 c(1, 2, 0.5), size(0.8, 0.4, 1.2);
    obstacles.addBox(c, size);
    const double s = 0.02;
    std::vector<Vec3> samples;  // the solid box on a grid
    for (double x = -size.x() / 2; x <= size.x() / 2 + 1e-12; x += s)
        for (double y = -size.y() / 2; y <= size.y() / 2 + 1e-12; y += s)
            for (double z = -size.z() / 2; z <= size.z() / 2 + 1e-12; z += s)
                samples.push_back(c + Vec3(x, y, z));
    int hits = 0;
    const int decided = compareWithSamples(obstacles, samples, s * std::sqrt(3.0) / 2, rng, c.array() - 1.2,
                                           c.array() + 1.2, 400, &hits);
    EXPECT_GT(decided, 300);
    EXPECT_GT(hits, decided / 10);
    EXPECT_LT(hits, decided * 9 / 10);
}

TEST(FclObstacles, MeshFileAgreesWithDenseSamplingOfItsSurface)
{
    // two boxes and a sloped triangle, written as OBJ and read back through assimp
    TriangleMesh mesh = boxMesh(Vec3(0, 0, 0), Vec3(1, 0.5, 0.5));
    const TriangleMesh other = boxMesh(Vec3(1.5, -0.5, 0), Vec3(2, 0, 1.5));
    for (const auto &t : other.triangles)
        mesh.triangles.push_back({{t[0] + 8, t[1] + 8, t[2] + 8}});
    mesh.vertices.insert(mesh.vertices.end(), other.vertices.begin(), other.vertices.end());
    mesh.vertices.emplace_back(0, 1, 0);
    mesh.vertices.emplace_back(2, 1, 0.5);
    mesh.vertices.emplace_back(1, 2, 1.5);
    mesh.triangles.push_back({{16, 17, 18}});
    const std::string path = flatlattice::test::tempDir() + "mesh.obj";
    writeObj(path, mesh);

    flatlattice::ModelPlacement placement;
    placement.scale = 2.0;
    placement.translation = Vec3(0.5, 0, -0.25);
    placement.rotation = Eigen::AngleAxisd(0.4, Vec3(0.3, 0.2, 1).normalized()).toRotationMatrix();
    const TriangleMesh loaded = flatlattice::loadTriangleMesh(path, placement);
    ASSERT_EQ(loaded.triangles.size(), mesh.triangles.size());
    FclObstacles obstacles;
    obstacles.addMesh(loaded);

    const double s = 0.02;
    std::vector<Vec3> samples;
    for (const auto &t : mesh.triangles)
    {
        auto place = [&](unsigned int i)
        { return Vec3(placement.rotation * (placement.scale * mesh.vertices[i]) + placement.translation); };
        sampleTriangle(place(t[0]), place(t[1]), place(t[2]), s, samples);
    }
    flatlattice::test::Random rng(5);
    int hits = 0;
    Vec3 lo = samples.front(), hi = samples.front();
    for (const Vec3 &v : samples)
    {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
    }
    const int decided = compareWithSamples(obstacles, samples, s, rng, lo.array() - 0.5, hi.array() + 0.5, 300, &hits);
    EXPECT_GT(decided, 200);
    EXPECT_GT(hits, decided / 10);
    EXPECT_LT(hits, decided * 9 / 10);
}

TEST(FclObstacles, SphereAgreesWithTheExactDistance)
{
    flatlattice::test::Random rng(8);
    FclObstacles obstacles;
    const Vec3 c(0, 0, 1);
    obstacles.addSphere(c, 0.4);
    int decided = 0, hits = 0;
    for (int i = 0; i < 500; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.3));
        const BodyPose pose = randomPose(rng, c.array() - 1.0, c.array() + 1.0);
        // the ball of radius 0.4 touches the body exactly when the body is within 0.4 of its centre
        const double gap = body.distance(pose, c) - 0.4;
        if (std::abs(gap) < 1e-5)
            continue;
        ++decided;
        hits += gap < 0.0;
        EXPECT_EQ(obstacles.collides(body, pose), gap < 0.0) << i;
        if (gap > 1e-3)
        {
            // a lower bound within FCL's GJK error plus the slack taken off it
            const double d = obstacles.distance(body, pose);
            EXPECT_LE(d, gap) << i;
            EXPECT_GE(d, gap - 2.0 * FclObstacles::kDistanceSlack) << i;
            // with a margin below the gap less the slack it is free, above the gap it is not
            if (gap > 2.0 * FclObstacles::kDistanceSlack)
            {
                EXPECT_FALSE(obstacles.collides(body, pose, gap - 2.0 * FclObstacles::kDistanceSlack)) << i;
            }
            EXPECT_TRUE(obstacles.collides(body, pose, gap + 1e-6)) << i;
        }
    }
    EXPECT_GT(hits, 50);
    EXPECT_LT(hits, decided - 50);
    EXPECT_GT(decided, 400);
}

TEST(FclObstacles, CylinderAgreesWithDenseSampling)
{
    flatlattice::test::Random rng(9);
    FclObstacles obstacles;
    const Vec3 c(3, 1, 1.5);
    obstacles.addCylinder(c, 0.2, 3.0);
    const double s = 0.02;
    std::vector<Vec3> samples;
    for (double z = -1.5; z <= 1.5 + 1e-12; z += s)
        for (double x = -0.2; x <= 0.2 + 1e-12; x += s)
            for (double y = -0.2; y <= 0.2 + 1e-12; y += s)
                if (x * x + y * y <= 0.04)
                    samples.push_back(c + Vec3(x, y, z));
    int hits = 0;
    // the sampled disc misses the rim by at most s (grid cells straddling the circle)
    const int decided = compareWithSamples(obstacles, samples, s * std::sqrt(3.0), rng, Vec3(2.2, 0.2, 0.5),
                                           Vec3(3.8, 1.8, 2.5), 300, &hits);
    EXPECT_GT(decided, 200);
    EXPECT_GT(hits, decided / 10);
}

namespace
{
    /// `cells` random occupied cells of `tree` in [0, 2] x [0, 2] x [0, 1].
    void occupyRandomCells(octomap::OcTree &tree, flatlattice::test::Random &rng, int cells)
    {
        for (int i = 0; i < cells; ++i)
            tree.updateNode(
                octomap::point3d(static_cast<float>(rng.uniform(0, 2)), static_cast<float>(rng.uniform(0, 2)),
                                 static_cast<float>(rng.uniform(0, 1))),
                true);
    }
}  // namespace

TEST(FclObstacles, OctomapAgreesWithItsLeavesAsBoxes)
{
    const double res = 0.1;
    octomap::OcTree tree(res);
    flatlattice::test::Random rng(10);
    occupyRandomCells(tree, rng, 300);
    tree.updateInnerOccupancy();
    const std::string path = flatlattice::test::tempDir() + "map.bt";
    ASSERT_TRUE(tree.writeBinary(path));
    FclObstacles map, boxes;
    map.addOctomapFile(path);
    octomap::OcTree reread(res);
    ASSERT_TRUE(reread.readBinary(path));
    for (auto it = reread.begin_leafs(); it != reread.end_leafs(); ++it)
        if (reread.isNodeOccupied(*it))
        {
            const double size = it.getSize();
            boxes.addBox(Vec3(it.getX(), it.getY(), it.getZ()), Vec3(size, size, size));
        }
    ASSERT_GT(boxes.objectCount(), 100u);
    int hits = 0;
    for (int i = 0; i < 400; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.05, 0.3), rng.uniform(0.05, 0.2));
        const BodyPose pose = randomPose(rng, Vec3(-0.3, -0.3, -0.3), Vec3(2.3, 2.3, 1.3));
        const bool expected = boxes.collides(body, pose);
        hits += expected;
        EXPECT_EQ(map.collides(body, pose), expected) << i;
    }
    EXPECT_GT(hits, 40);
    EXPECT_LT(hits, 360);
}

TEST(FclObstacles, OctomapCellsAreTheLeavesItCollidesWithAndRebuildTheSameMap)
{
    const double res = 0.1;
    octomap::OcTree tree(res);
    flatlattice::test::Random rng(11);
    occupyRandomCells(tree, rng, 200);
    // a solid block of 4 x 4 x 4 cells (pruned to one leaf of edge 4 res) and a free cell
    for (int x = 0; x < 4; ++x)
        for (int y = 0; y < 4; ++y)
            for (int z = 0; z < 4; ++z)
                tree.updateNode(octomap::point3d(static_cast<float>(0.8 + res * (x + 0.5)),
                                                 static_cast<float>(0.8 + res * (y + 0.5)),
                                                 static_cast<float>(0.4 + res * (z + 0.5))),
                                true);
    tree.updateNode(octomap::point3d(1.55f, 0.05f, 0.05f), false);
    tree.updateInnerOccupancy();
    tree.prune();
    const std::string path = flatlattice::test::tempDir() + "cells.bt";
    ASSERT_TRUE(tree.writeBinary(path));
    const flatlattice::OctomapCells read = FclObstacles::readOctomapCells(path);
    EXPECT_DOUBLE_EQ(read.resolution, res);
    FclObstacles file, rebuilt, half, halfBoxes;
    const flatlattice::OctomapCells returned = file.addOctomapFile(path);
    ASSERT_EQ(returned.cells.size(), read.cells.size());
    std::size_t leaves = 0, large = 0;
    for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
        leaves += tree.isNodeOccupied(*it) ? 1 : 0;
    EXPECT_EQ(read.cells.size(), leaves) << "every occupied leaf, no free one";
    std::vector<flatlattice::OccupiedCell> everyOther;
    for (std::size_t i = 0; i < read.cells.size(); ++i)
    {
        const auto &c = read.cells[i];
        large += c.edge > 1.5 * res ? 1 : 0;
        if (i % 2 == 0)
        {
            everyOther.push_back(c);
            halfBoxes.addBox(c.centre, Vec3::Constant(c.edge));
        }
    }
    EXPECT_GT(large, 0u) << "the block is one leaf";
    rebuilt.addOctomapCells(read.cells, read.resolution);
    half.addOctomapCells(everyOther, read.resolution);
    int hits = 0, halfHits = 0;
    for (int i = 0; i < 1500; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.03, 0.3), rng.uniform(0.03, 0.2));
        const BodyPose pose = randomPose(rng, Vec3(-0.3, -0.3, -0.3), Vec3(2.3, 2.3, 1.3));
        const bool expected = file.collides(body, pose);
        hits += expected;
        ASSERT_EQ(rebuilt.collides(body, pose), expected) << i;
        // the cubes of a subset as an OctoMap against the same cubes as boxes
        const bool some = halfBoxes.collides(body, pose);
        halfHits += some;
        ASSERT_EQ(half.collides(body, pose), some) << i;
    }
    EXPECT_GT(hits, 100);
    EXPECT_LT(hits, 1400);
    EXPECT_GT(halfHits, 50);
    EXPECT_LT(halfHits, hits);
    // nothing to add adds nothing
    FclObstacles none;
    none.addOctomapCells({}, res);
    EXPECT_EQ(none.objectCount(), 0u);
}

TEST(FclObstacles, OctomapCellsLeaveOutTheLeavesFclTakesAsFree)
{
    // a full (.ot) map keeps log-odds: a leaf at exactly 0 is occupied to OctoMap's default
    // threshold (0.5) but free to fcl::OcTree, which tests "free" (log-odds <= 0) first
    const double res = 0.1;
    octomap::OcTree tree(res);
    const octomap::point3d hit(0.55f, 0.55f, 0.55f), zero(1.05f, 0.55f, 0.55f);
    tree.updateNode(hit, true);
    tree.setNodeValue(zero, 0.0f);
    tree.updateInnerOccupancy();
    ASSERT_TRUE(tree.isNodeOccupied(tree.search(zero)));
    const std::string path = flatlattice::test::tempDir() + "zero.ot";
    ASSERT_TRUE(tree.write(path));
    FclObstacles file, rebuilt;
    const flatlattice::OctomapCells cells = file.addOctomapFile(path);
    ASSERT_EQ(cells.cells.size(), 1u) << "only the leaf FCL collides with";
    EXPECT_LT((cells.cells[0].centre - Vec3(0.55, 0.55, 0.55)).norm(), 1e-9);
    rebuilt.addOctomapCells(cells.cells, cells.resolution);
    const EllipsoidBody body(0.02, 0.02);
    for (const auto &[at, touching] : {std::pair{Vec3(0.55, 0.55, 0.55), true}, {Vec3(1.05, 0.55, 0.55), false}})
    {
        EXPECT_EQ(file.collides(body, {at, Vec3::UnitZ()}), touching) << at.transpose();
        EXPECT_EQ(rebuilt.collides(body, {at, Vec3::UnitZ()}), touching) << at.transpose();
    }
}

TEST(FclObstacles, OctomapCellsOffTheirGridAreRefusedByName)
{
    FclObstacles o;
    const double res = 0.1;
    auto refused = [&](const std::vector<flatlattice::OccupiedCell> &cells, double r)
    { return flatlattice::test::invalidArgumentOf([&] { o.addOctomapCells(cells, r); }); };
    const flatlattice::OccupiedCell good{Vec3(0.05, 0.05, 0.05), res};
    for (const double r : {0.0, -0.1, std::nan(""), 1e30})
        EXPECT_NE(refused({good}, r).find("resolution"), std::string::npos) << r;
    EXPECT_NE(refused({good, {Vec3(0.05, 0.05, 0.05), 0.15}}, res).find("cube 1"), std::string::npos);
    EXPECT_NE(refused({{Vec3(0.05, 0.05, 0.05), 0.15}}, res).find("power of 2"), std::string::npos);
    EXPECT_NE(refused({{Vec3(0.08, 0.05, 0.05), res}}, res).find("off the grid"), std::string::npos);
    EXPECT_NE(refused({{Vec3(0.15, 0.1, 0.1), 0.2}}, res).find("off the grid"), std::string::npos);
    EXPECT_NE(refused({{Vec3(3276.85, 0.05, 0.05), res}}, res).find("beyond"), std::string::npos);
    EXPECT_NE(refused({{Vec3(-3276.85, 0.05, 0.05), res}}, res).find("beyond"), std::string::npos);
    EXPECT_NE(refused({{Vec3(std::nan(""), 0.05, 0.05), res}}, res).find("not finite"), std::string::npos);
    EXPECT_NE(refused({{Vec3(0.05, 0.05, 0.05), 0.0}}, res).find("not finite"), std::string::npos);
    // 2^9 cells per axis: 2^27 grid cells
    EXPECT_NE(refused({{Vec3(25.6, 25.6, 25.6), 51.2}}, res).find("2^24"), std::string::npos);
    EXPECT_EQ(o.objectCount(), 0u) << "a refused call adds nothing";
    // the grid's last cells on each side are accepted
    o.addOctomapCells({{Vec3(3276.75, -3276.75, 0.05), res}}, res);
    EXPECT_EQ(o.objectCount(), 1u);
}

TEST(FclObstacles, BundledSkirMeshLoads)
{
    const auto mesh =
        flatlattice::loadTriangleMesh(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/mpl/skir.stl");
    // 229 in the file, as examples/scenes/mpl/NOTICE.md says, of which 5 have collinear vertices
    EXPECT_EQ(mesh.triangles.size(), 224u);
    FclObstacles obstacles;
    obstacles.addMesh(mesh);
    const EllipsoidBody body(0.3, 0.1);
    BodyPose start;
    start.position = Vec3(5.5, 5.5, 0.5);
    EXPECT_FALSE(obstacles.collides(body, start));
    start.position.z() = 0.05;  // through the floor
    EXPECT_TRUE(obstacles.collides(body, start));
}

TEST(FclObstacles, BadInputNamesTheCulprit)
{
    FclObstacles o;
    EXPECT_NE(errorOf([&] { o.addBox(Vec3::Zero(), Vec3(1, 0, 1)); }).find("box size"), std::string::npos);
    EXPECT_NE(errorOf([&] { o.addSphere(Vec3(std::nan(""), 0, 0), 1); }).find("sphere center"), std::string::npos);
    EXPECT_NE(errorOf([&] { o.addCylinder(Vec3::Zero(), -1, 1); }).find("cylinder radius"), std::string::npos);
    EXPECT_NE(errorOf([&] { o.addMesh(TriangleMesh{}); }).find("at least one triangle"), std::string::npos);
    TriangleMesh bad = boxMesh(Vec3::Zero(), Vec3::Ones());
    bad.triangles[3][1] = 99;
    EXPECT_NE(errorOf([&] { o.addMesh(bad); }).find("triangle 3 names vertex 99"), std::string::npos);
    const std::string missing = flatlattice::test::tempDir() + "missing.stl";
    EXPECT_NE(errorOf([&] { o.addMeshFile(missing); }).find("cannot open '" + missing), std::string::npos);
    const std::string points = flatlattice::test::tempDir() + "points.obj";
    std::ofstream(points) << "v 0 0 0\nv 1 0 0\n";
    EXPECT_NE(errorOf([&] { o.addMeshFile(points); }).find(points), std::string::npos);
    const std::string junk = flatlattice::test::tempDir() + "junk.bt";
    std::ofstream(junk) << "not an octomap\n";
    EXPECT_NE(errorOf([&] { o.addOctomapFile(junk); }).find(junk), std::string::npos);
    flatlattice::ModelPlacement flip;
    flip.rotation = -Eigen::Matrix3d::Identity();
    EXPECT_NE(errorOf([&] { flatlattice::loadTriangleMesh(points, flip); }).find("rotation"), std::string::npos);
    EXPECT_EQ(o.objectCount(), 0u);
}

// FCL's MPR did not return for a triangle with vertices near 1e31 m (a fuzzer's STL): geometry
// beyond FclObstacles::kMaxCoordinate is refused, naming what and where; geometry just inside is kept.
TEST(FclObstacles, GeometryBeyondTheSupportedExtentIsRefused)
{
    const double far = FclObstacles::kMaxCoordinate;
    FclObstacles o;
    EXPECT_NE(errorOf([&] { o.addBox(Vec3(far, 0, 0), Vec3(1, 1, 1)); }).find("a box at (1e+06, 0, 0)"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { o.addBox(Vec3::Zero(), Vec3(1, 1, 1e300)); }).find("a box at"), std::string::npos);
    EXPECT_NE(errorOf([&] { o.addSphere(Vec3(0, -far, 0), 0.5); }).find("a sphere at"), std::string::npos);
    EXPECT_NE(errorOf([&] { o.addCylinder(Vec3(0, 0, 1e31), 0.5, 1); }).find("a cylinder at"), std::string::npos);
    TriangleMesh mesh = boxMesh(Vec3::Zero(), Vec3::Ones());
    mesh.vertices[5] = Vec3(1.0, 1.8e31, 1.0);
    EXPECT_NE(errorOf([&] { o.addMesh(mesh); }).find("mesh vertex 5 lies at (1, 1.8e+31, 1)"), std::string::npos);
    const std::string triangle = flatlattice::test::tempDir() + "far.obj";
    std::ofstream(triangle) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    flatlattice::ModelPlacement shifted;
    shifted.translation = Vec3(0, 0, 2 * far);
    const std::string message = errorOf([&] { flatlattice::loadTriangleMesh(triangle, shifted); });
    EXPECT_NE(message.find(triangle), std::string::npos) << message;
    EXPECT_NE(message.find("beyond the 1e+06 m"), std::string::npos) << message;
    EXPECT_EQ(o.objectCount(), 0u);

    o.addBox(Vec3(far - 1, 0, 0), Vec3(2, 2, 2));
    o.addSphere(Vec3(0, 0, -far + 1), 1);
    o.addMesh(boxMesh(Vec3(0, far - 2, 0), Vec3(1, far - 1, 1)));
    EXPECT_EQ(o.objectCount(), 3u);
    flatlattice::BodyPose pose;
    pose.position = Vec3(far - 1, 0, 0);
    EXPECT_TRUE(o.collides(EllipsoidBody(0.3, 0.1), pose));
    pose.position = Vec3(0, 0, 0);
    EXPECT_FALSE(o.collides(EllipsoidBody(0.3, 0.1), pose));
}

namespace
{
    using flatlattice::OccupancyGrid;

    /// A 3-D occupancy map in the authors' YAML (x fastest); returns its path.
    std::string writeGrid(const std::string &name, const Vec3 &origin, const Eigen::Vector3i &cells, double res,
                          const std::vector<int> &data)
    {
        const std::string path = flatlattice::test::tempDir() + name;
        std::ofstream out(path);
        out.precision(17);
        out << "- start: [0, 0, 0]\n- goal: [0, 0, 0]\n- origin: [" << origin.x() << ", " << origin.y() << ", "
            << origin.z() << "]\n- dim: [" << cells.x() << ", " << cells.y() << ", " << cells.z()
            << "]\n- resolution: " << res << "\n- data: [";
        for (std::size_t i = 0; i < data.size(); ++i)
            out << (i ? ", " : "") << data[i];
        out << "]\n";
        return path;
    }

    /// A ball much smaller than a cell at each cell's centre hits exactly the occupied cells.
    void expectCellsAsInTheGrid(const FclObstacles &obstacles, const Vec3 &origin, const Eigen::Vector3i &n, double res,
                                const std::vector<int> &data)
    {
        const EllipsoidBody ball(0.2 * res, 0.2 * res);
        std::size_t i = 0;
        for (int z = 0; z < n.z(); ++z)
            for (int y = 0; y < n.y(); ++y)
                for (int x = 0; x < n.x(); ++x, ++i)
                {
                    BodyPose pose;
                    pose.position = origin + (Vec3(x, y, z).array() + 0.5).matrix() * res;
                    EXPECT_EQ(obstacles.collides(ball, pose), data[i] > 0) << "cell " << x << " " << y << " " << z;
                }
    }

    void writeBinaryStl(const std::string &path, const std::vector<std::array<Vec3, 3>> &triangles)
    {
        std::ofstream out(path, std::ios::binary);
        const std::string header(80, ' ');
        out.write(header.data(), 80);
        const auto count = static_cast<std::uint32_t>(triangles.size());
        out.write(reinterpret_cast<const char *>(&count), 4);
        for (const auto &t : triangles)
        {
            float values[12] = {0, 0, 1};
            for (int v = 0; v < 3; ++v)
                for (int a = 0; a < 3; ++a)
                    values[3 + 3 * v + a] = static_cast<float>(t[static_cast<std::size_t>(v)][a]);
            out.write(reinterpret_cast<const char *>(values), sizeof values);
            out.write("\0\0", 2);
        }
    }

    /// Sends what reaches file descriptor 2 (fprintf(stderr) and std::cerr alike) to a file in
    /// tempDir() while it lives; text() is what arrived.
    class StderrToFile
    {
    public:
        explicit StderrToFile(const std::string &name) : path_(flatlattice::test::tempDir() + name)
        {
            std::fflush(stderr);
            std::cerr.flush();
            saved_ = ::dup(2);
            const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
            ::dup2(fd, 2);
            ::close(fd);
        }
        ~StderrToFile() { restore(); }
        StderrToFile(const StderrToFile &) = delete;
        StderrToFile &operator=(const StderrToFile &) = delete;

        std::string text()
        {
            restore();
            std::ifstream in(path_);
            return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        }

    private:
        std::string path_;
        int saved_ = -1;
        void restore()
        {
            if (saved_ < 0)
                return;
            std::fflush(stderr);
            std::cerr.flush();
            ::dup2(saved_, 2);
            ::close(saved_);
            saved_ = -1;
        }
    };

    /// Runs `load` on a thread of its own and returns what it returns, or "error: " and the message
    /// of what it throws. The one place a test waits on the clock: a load still running after 20 s
    /// is taken to be blocked on opening one of `fifos`; they are then opened for writing (which
    /// lets a blocked open return, so the thread ends) and "hung" is returned.
    std::string loadWithoutHanging(std::function<std::string()> load, const std::vector<std::string> &fifos)
    {
        auto result = std::make_shared<std::promise<std::string>>();
        std::future<std::string> done = result->get_future();
        std::thread(
            [load = std::move(load), result]
            {
                try
                {
                    result->set_value(load());
                }
                catch (const std::exception &e)
                {
                    result->set_value(std::string("error: ") + e.what());
                }
            })
            .detach();
        if (done.wait_for(std::chrono::seconds(20)) == std::future_status::ready)
            return done.get();
        for (int round = 0; round < 100 && done.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready;
             ++round)
            for (const std::string &fifo : fifos)
            {
                const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);  // fails unless a reader waits
                if (fd >= 0)
                    ::close(fd);
            }
        return "hung";
    }

    std::string triangleCount(const std::string &path)
    {
        return std::to_string(flatlattice::loadTriangleMesh(path).triangles.size()) + " triangles";
    }
}  // namespace

TEST(FclObstacles, OccupancyGridFarFromTheOriginGivesTheAnswersOfTheGridAtTheOriginShifted)
{
    const double res = 0.1;
    const Eigen::Vector3i n(12, 10, 8);
    flatlattice::test::Random rng(21);
    std::vector<int> data(static_cast<std::size_t>(n.prod()));
    for (int &d : data)
        d = rng.uniform(0, 1) < 0.25 ? 100 : 0;
    const Vec3 offset(3000, -3000, 1000);  // keys 62768, 2768 and 42768: far out, inside OctoMap's range
    FclObstacles near, far;
    near.addOccupancyGrid(OccupancyGrid::load(writeGrid("near.yaml", Vec3::Zero(), n, res, data)));
    far.addOccupancyGrid(OccupancyGrid::load(writeGrid("far.yaml", offset, n, res, data)));
    expectCellsAsInTheGrid(near, Vec3::Zero(), n, res, data);
    expectCellsAsInTheGrid(far, offset, n, res, data);
    int hits = 0;
    for (int i = 0; i < 300; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.05, 0.3), rng.uniform(0.05, 0.2));
        BodyPose pose = randomPose(rng, Vec3(-0.3, -0.3, -0.3), Vec3(1.5, 1.3, 1.1));
        const double margin = i % 2 == 0 ? 0.0 : rng.uniform(0.0, 0.1);
        const bool expected = near.collides(body, pose, margin);
        hits += expected;
        pose.position += offset;
        EXPECT_EQ(far.collides(body, pose, margin), expected) << i;
    }
    EXPECT_GT(hits, 30);
    EXPECT_LT(hits, 270);
}

TEST(FclObstacles, OccupancyGridCollidesAsItsOccupiedCellsAsBoxes)
{
    // small bodies about the grid's faces and inside, so that a box of the OctoMap (its occupied
    // cells' box, not fcl::OcTree's) that missed part of a boundary cell would be seen
    const double res = 0.1;
    const Eigen::Vector3i n(12, 10, 8);
    const Vec3 origin(0.3, -0.2, 0.1);
    flatlattice::test::Random rng(22);
    std::vector<int> data(static_cast<std::size_t>(n.prod()));
    for (int &d : data)
        d = rng.uniform(0, 1) < 0.25 ? 100 : 0;
    FclObstacles grid, boxes;
    grid.addOccupancyGrid(OccupancyGrid::load(writeGrid("asboxes.yaml", origin, n, res, data)));
    std::size_t i = 0;
    for (int z = 0; z < n.z(); ++z)
        for (int y = 0; y < n.y(); ++y)
            for (int x = 0; x < n.x(); ++x, ++i)
                if (data[i] > 0)
                    boxes.addBox(origin + (Vec3(x, y, z).array() + 0.5).matrix() * res, Vec3::Constant(res));
    const Vec3 lo = origin, hi = origin + n.cast<double>() * res;
    int hits = 0;
    for (int k = 0; k < 3000; ++k)
    {
        const EllipsoidBody body(rng.uniform(0.005, 0.05), rng.uniform(0.005, 0.05));
        BodyPose pose = randomPose(rng, lo - Vec3::Constant(0.06), hi + Vec3::Constant(0.06));
        const int axis = rng.integer(0, 2);
        pose.position[axis] =
            rng.uniform(0, 1) < 0.5 ? lo[axis] + rng.uniform(-0.06, 0.06) : hi[axis] + rng.uniform(-0.06, 0.06);
        const bool expected = boxes.collides(body, pose);
        hits += expected;
        ASSERT_EQ(grid.collides(body, pose), expected) << k << " at " << pose.position.transpose();
    }
    EXPECT_GT(hits, 200);
    EXPECT_LT(hits, 2800);
}

TEST(FclObstacles, OccupancyGridBeyondOctomapsRangeIsRefusedNamingTheExtent)
{
    const double res = 0.1;
    const Eigen::Vector3i n(4, 3, 2);
    std::vector<int> data(static_cast<std::size_t>(n.prod()), 0);
    data.front() = data.back() = data[5] = 100;
    // wholly beyond (x from 4000 m), straddling the upper end, below the lower end
    const std::pair<Vec3, std::string> beyond[] = {
        {Vec3(4000, 0, 0), "axis x"}, {Vec3(0, 3276.6, 0), "axis y"}, {Vec3(0, 0, -3276.9), "axis z"}};
    int k = 0;
    for (const auto &[origin, axis] : beyond)
    {
        const OccupancyGrid grid =
            OccupancyGrid::load(writeGrid("beyond" + std::to_string(k++) + ".yaml", origin, n, res, data));
        FclObstacles o;
        try
        {
            o.addOccupancyGrid(grid);
            ADD_FAILURE() << "a grid at " << origin.transpose() << " was accepted";
        }
        catch (const std::invalid_argument &e)
        {
            const std::string what = e.what();
            EXPECT_NE(what.find(axis), std::string::npos) << what;
            EXPECT_NE(what.find("OctoMap"), std::string::npos) << what;
            EXPECT_NE(what.find("3276.8"), std::string::npos) << what;
        }
        EXPECT_EQ(o.objectCount(), 0u);
    }
    // a resolution above kMaxCoordinate / 32768 (30.5 m), as for OctoMap files: refused at any origin
    {
        const OccupancyGrid coarse = OccupancyGrid::load(writeGrid("coarse.yaml", Vec3::Zero(), n, 100.0, data));
        FclObstacles o;
        try
        {
            o.addOccupancyGrid(coarse);
            ADD_FAILURE() << "a grid of 100 m cells was accepted";
        }
        catch (const std::invalid_argument &e)
        {
            const std::string what = e.what();
            EXPECT_NE(what.find("resolution 100 m"), std::string::npos) << what;
            EXPECT_NE(what.find("30.5"), std::string::npos) << what;
        }
        EXPECT_EQ(o.objectCount(), 0u);
        FclObstacles fine;
        fine.addOccupancyGrid(OccupancyGrid::load(writeGrid("coarse30.yaml", Vec3::Zero(), n, 30.0, data)));
        expectCellsAsInTheGrid(fine, Vec3::Zero(), n, 30.0, data);
    }
    // the first and the last cells of the range (keys 0 and 65535) hold
    for (const Vec3 &origin : {Vec3(-3276.8, 0, 0), Vec3(0, 3276.4, 0), Vec3(0, 0, 3276.6)})
    {
        FclObstacles o;
        o.addOccupancyGrid(OccupancyGrid::load(writeGrid("edge.yaml", origin, n, res, data)));
        expectCellsAsInTheGrid(o, origin, n, res, data);
    }
}

TEST(FclObstacles, DegenerateTrianglesAreDroppedBeforeTheyReachFcl)
{
    // a good triangle in the plane x = 0 and one with two equal vertices on the x axis
    const std::string path = flatlattice::test::tempDir() + "degenerate.stl";
    writeBinaryStl(
        path, {{Vec3(0, -1, -1), Vec3(0, 1, -1), Vec3(0, 0, 1)}, {Vec3(0.75, 0, 0), Vec3(1.5, 0, 0), Vec3(1.5, 0, 0)}});
    const TriangleMesh mesh = flatlattice::loadTriangleMesh(path);
    EXPECT_EQ(mesh.triangles.size(), 1u);
    FclObstacles o;
    o.addMeshFile(path);
    EXPECT_NE(o.describe().find("mesh of 1 triangles"), std::string::npos) << o.describe();
    // the body's +x end lies exactly on the degenerate triangle's first vertex (where FCL's libccd
    // GJK aborts); what remains is the good triangle, 0.25 away
    const EllipsoidBody body(0.25, 0.1);
    BodyPose pose;
    pose.position = Vec3(0.5, 0, 0);
    EXPECT_FALSE(o.collides(body, pose));
    EXPECT_FALSE(o.collides(body, pose, 0.05));
    EXPECT_NEAR(o.distance(body, pose), 0.25 - FclObstacles::kDistanceSlack, 1e-5);
    EXPECT_TRUE(o.collides(body, pose, 0.26));

    // collinear distinct vertices and a sliver of height 1e-14 over an edge of 2: all degenerate
    const std::string all = flatlattice::test::tempDir() + "all-degenerate.stl";
    writeBinaryStl(
        all, {{Vec3(0.8, 0, 0), Vec3(1.1, 0, 0), Vec3(1.5, 0, 0)}, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)}});
    const std::string message = errorOf([&] { flatlattice::loadTriangleMesh(all); });
    EXPECT_NE(message.find(all), std::string::npos) << message;
    EXPECT_NE(message.find("degenerate"), std::string::npos) << message;

    TriangleMesh memory = boxMesh(Vec3::Zero(), Vec3::Ones());
    memory.vertices.emplace_back(0.5, 0.5, 2.0);
    memory.vertices.emplace_back(1.5, 0.5, 2.0);
    memory.vertices.emplace_back(1.0, 0.5, 2.0 + 1e-14);  // height 1e-14 over an edge of 1
    memory.triangles.push_back({{8, 9, 10}});
    memory.triangles.push_back({{8, 8, 9}});
    FclObstacles m;
    m.addMesh(memory);
    EXPECT_NE(m.describe().find("mesh of 12 triangles"), std::string::npos) << m.describe();
    TriangleMesh none;
    none.vertices = memory.vertices;
    none.triangles = {{{8, 9, 10}}, {{0, 0, 0}}};
    EXPECT_THROW(m.addMesh(none), std::invalid_argument);
    EXPECT_EQ(m.objectCount(), 1u);
}

TEST(FclObstacles, ExactTouchDoesNotAbortTheDistance)
{
    // FCL's libccd GJK meets the origin as its first support point when the body touches an
    // object exactly along +x (its first search direction), and aborts: a ball of radius 0.5 at
    // 1 m from a sphere's or a cylinder's centre, a body whose end lies on a triangle's vertex
    const EllipsoidBody ball(0.5, 0.5), body(0.3, 0.1);
    BodyPose at;
    at.position = Vec3(0, 0, 1);
    FclObstacles sphere, cylinder, triangle;
    sphere.addSphere(Vec3(1, 0, 1), 0.5);
    cylinder.addCylinder(Vec3(1, 0, 1), 0.5, 1.0);
    TriangleMesh mesh;
    mesh.vertices = {Vec3(0.3, 0, 1), Vec3(1, 0, 1), Vec3(1, 1, 1)};
    mesh.triangles = {{{0, 1, 2}}};
    triangle.addMesh(mesh);
    for (const auto *o : {&sphere, &cylinder})
    {
        EXPECT_TRUE(o->collides(ball, at, 0.01));
        EXPECT_EQ(o->distance(ball, at), 0.0);
    }
    EXPECT_TRUE(triangle.collides(body, at, 0.01));
    EXPECT_EQ(triangle.distance(body, at), 0.0);
    at.position.x() = -0.1;  // 0.1 away: the distance is a lower bound within the slack
    EXPECT_LE(sphere.distance(ball, at), 0.1);
    EXPECT_GE(sphere.distance(ball, at), 0.1 - 2 * FclObstacles::kDistanceSlack);
}

TEST(FclObstacles, SideFilesThatAreFifosNeverBlockTheLoad)
{
    const std::string dir = flatlattice::test::tempDir() + "fifos/";
    ASSERT_EQ(::mkdir(dir.c_str(), 0700), 0);
    // an OBJ whose material library is a FIFO: read without its materials
    const std::string obj = dir + "model.obj", mtl = dir + "x.mtl";
    std::ofstream(obj) << "mtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    ASSERT_EQ(::mkfifo(mtl.c_str(), 0600), 0);
    EXPECT_EQ(loadWithoutHanging([obj] { return triangleCount(obj); }, {mtl}), "1 triangles");

    // a glTF whose buffer is a FIFO: refused, naming the model and the buffer; with the buffer a
    // regular file, the same model reads
    auto gltf = [&](const std::string &name, const std::string &buffer)
    {
        const std::string path = dir + name;
        std::ofstream(path) << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
"nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
"buffers": [{"uri": ")" << buffer
                            << R"(", "byteLength": 36}],
"bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
"accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
               "min": [0, 0, 0], "max": [1, 1, 0]}]})";
        return path;
    };
    const float corners[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::ofstream(dir + "good.bin", std::ios::binary).write(reinterpret_cast<const char *>(corners), sizeof corners);
    const std::string good = gltf("good.gltf", "good.bin");
    EXPECT_EQ(loadWithoutHanging([good] { return triangleCount(good); }, {}), "1 triangles");
    const std::string fifo = dir + "buffer.bin", blocked = gltf("blocked.gltf", "buffer.bin");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const std::string result = loadWithoutHanging([blocked] { return triangleCount(blocked); }, {fifo});
    EXPECT_EQ(result.rfind("error: ", 0), 0u) << result;
    EXPECT_NE(result.find(blocked), std::string::npos) << result;
    EXPECT_NE(result.find("buffer.bin"), std::string::npos) << result;
}

TEST(FclObstacles, BadOctomapFilesGiveOneMessageAndPrintNothing)
{
    octomap::OcTree tree(0.1);
    flatlattice::test::Random rng(31);
    for (int i = 0; i < 200; ++i)
        tree.updateNode(octomap::point3d(static_cast<float>(rng.uniform(0, 2)), static_cast<float>(rng.uniform(0, 2)),
                                         static_cast<float>(rng.uniform(0, 1))),
                        rng.uniform(0, 1) < 0.8);
    tree.updateInnerOccupancy();
    std::ostringstream bt, ot;
    tree.writeBinaryData(bt);
    tree.writeData(ot);
    const std::string size = std::to_string(tree.size());
    auto binary = [&](const std::string &id, const std::string &n, const std::string &res, const std::string &data) {
        return "# Octomap OcTree binary file\n# a comment\nid " + id + "\nsize " + n + "\nres " + res + "\ndata\n" +
               data;
    };
    auto full = [&](const std::string &id, const std::string &n, const std::string &res, const std::string &data)
    { return "# Octomap OcTree file\n# a comment\nid " + id + "\nsize " + n + "\nres " + res + "\ndata\n" + data; };
    const std::string b = bt.str(), f = ot.str(), more = std::to_string(tree.size() + 5),
                      fewer = std::to_string(tree.size() - 1);
    std::string nanLogOdds = f;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&nanLogOdds[0], &nan, 4);
    const std::pair<std::string, std::string> files[] = {
        {"empty.bt", ""},
        {"junk.bt", "not an octomap\n"},
        {"res-zero.bt", binary("OcTree", size, "0", b)},
        {"res-nan.bt", binary("OcTree", size, "nan", b)},
        {"res-negative.bt", binary("OcTree", size, "-0.1", b)},
        {"res-huge.bt", binary("OcTree", size, "1e30", b)},
        {"res-above-extent.bt", binary("OcTree", size, "31", b)},
        {"size-more.bt", binary("OcTree", more, "0.1", b)},
        {"size-fewer.bt", binary("OcTree", fewer, "0.1", b)},
        {"size-zero.bt", binary("OcTree", "0", "0.1", "")},
        {"truncated.bt", binary("OcTree", size, "0.1", b.substr(0, b.size() / 2))},
        {"no-data-line.bt", "# Octomap OcTree binary file\nid OcTree\nsize 9\nres 0.1\n"},
        {"ends-at-data.bt", "# Octomap OcTree binary file\nid OcTree\nsize 9\nres 0.1\ndata"},
        {"color.bt", binary("ColorOcTree", size, "0.1", b)},
        {"unknown-type.bt", binary("Foo", size, "0.1", b)},
        {"deep.bt", binary("OcTree", "100000", "0.1", std::string(4000, '\xff'))},
        {"empty.ot", ""},
        {"res-zero.ot", full("OcTree", size, "0", f)},
        {"res-nan.ot", full("OcTree", size, "nan", f)},
        {"res-huge.ot", full("OcTree", size, "1e30", f)},
        {"size-more.ot", full("OcTree", more, "0.1", f)},
        {"size-fewer.ot", full("OcTree", fewer, "0.1", f)},
        {"truncated.ot", full("OcTree", size, "0.1", f.substr(0, f.size() / 2))},
        {"color.ot", full("ColorOcTree", size, "0.1", f)},
        {"unknown-type.ot", full("Foo", size, "0.1", f)},
        {"nan-log-odds.ot", full("OcTree", size, "0.1", nanLogOdds)},
        {"deep.ot", full("OcTree", "100000", "0.1", std::string(4000, '\x01'))},
    };
    for (const auto &[name, content] : files)
    {
        const std::string path = flatlattice::test::tempDir() + name;
        std::ofstream(path, std::ios::binary) << content;
        FclObstacles o;
        std::string message = "(nothing thrown)";
        StderrToFile capture("stderr-" + name);
        try
        {
            o.addOctomapFile(path);
        }
        catch (const std::runtime_error &e)
        {
            message = e.what();
        }
        EXPECT_EQ(capture.text(), "") << name;
        EXPECT_NE(message.find(path), std::string::npos) << name << ": " << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << name << ": " << message;
        EXPECT_EQ(o.objectCount(), 0u) << name;
    }

    // the good files, written by OctoMap, read in silence and agree with each other
    const std::string goodBt = flatlattice::test::tempDir() + "good.bt",
                      goodOt = flatlattice::test::tempDir() + "good.ot";
    ASSERT_TRUE(tree.writeBinary(goodBt));
    ASSERT_TRUE(tree.write(goodOt));
    FclObstacles fromBt, fromOt;
    {
        StderrToFile capture("stderr-good");
        fromBt.addOctomapFile(goodBt);
        fromOt.addOctomapFile(goodOt);
        EXPECT_EQ(capture.text(), "");
    }
    int hits = 0;
    for (int i = 0; i < 300; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.05, 0.3), rng.uniform(0.05, 0.2));
        const BodyPose pose = randomPose(rng, Vec3(-0.3, -0.3, -0.3), Vec3(2.3, 2.3, 1.3));
        const bool expected = fromBt.collides(body, pose);
        hits += expected;
        EXPECT_EQ(fromOt.collides(body, pose), expected) << i;
    }
    EXPECT_GT(hits, 20);
}

TEST(FclObstacles, HeaderCountsBeyondTheFileAreRefusedWithoutAllocating)
{
    const std::string dir = flatlattice::test::tempDir();
    auto expectRefused = [&](const std::string &name, const std::string &content, const std::string &claim)
    {
        const std::string path = dir + name;
        std::ofstream(path, std::ios::binary) << content;
        std::string message = "(nothing thrown)";
        try
        {
            flatlattice::loadTriangleMesh(path);
        }
        catch (const std::runtime_error &e)
        {
            message = e.what();
        }
        EXPECT_NE(message.find(path), std::string::npos) << name << ": " << message;
        EXPECT_NE(message.find(claim), std::string::npos) << name << ": " << message;
    };
    // OFF: 2e9 vertices (24 GB in assimp) in a 36-byte file
    expectRefused("huge.off", "OFF\n2000000000 1 0\n0 0 0\n3 0 0 0\n", "2000000000 vertices");
    expectRefused("huge-faces.off", "OFF\n3 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "2000000000 faces");
    // binary STL: a count of 2e9 with one triangle's bytes; one that wraps around 32 bits to the
    // file's size (84 + 50 * (2^31 + 1) = 134 mod 2^32), its header starting with "solid"
    std::string stl(84 + 50, '\0');
    std::uint32_t count = 2000000000;
    std::memcpy(&stl[80], &count, 4);
    expectRefused("huge.stl", stl, "claims 2000000000 triangles");
    stl.replace(0, 5, "solid");
    count = 2147483649u;
    std::memcpy(&stl[80], &count, 4);
    expectRefused("wrapping.stl", stl, "claims 2147483649 triangles");
    // PLY: an element count, and a list length in the data
    const std::string ply = "ply\nformat ascii 1.0\nelement vertex ";
    expectRefused("huge.ply",
                  ply +
                      "2000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
                      "property list uchar int vertex_indices\nend_header\n0 0 0\n3 0 0 0\n",
                  "2000000000 rows of element 'vertex'");
    expectRefused("huge-list.ply",
                  ply +
                      "3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
                      "property list uint int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n",
                  "claims 2000000000 entries");
    std::string binaryList = ply.substr(0, 4) +
                             "format binary_little_endian 1.0\nelement face 1\n"
                             "property list uint int vertex_indices\nend_header\n";
    const std::uint32_t entries = 4000000000u;
    binaryList.append(reinterpret_cast<const char *>(&entries), 4);
    binaryList.append(12, '\0');
    expectRefused("huge-list-binary.ply", binaryList, "claims 4000000000 entries");
}

TEST(FclObstacles, PlyStlAndOffMeshesReadAsTheSameObj)
{
    // the two boxes and the sloped triangle of MeshFileAgreesWithDenseSamplingOfItsSurface, one
    // box face as a quad (but in STL); the OBJ (read by assimp) is the oracle
    TriangleMesh mesh = boxMesh(Vec3(0, 0, 0), Vec3(1, 0.5, 0.5));
    const TriangleMesh other = boxMesh(Vec3(1.5, -0.5, 0), Vec3(2, 0, 1.5));
    for (const auto &t : other.triangles)
        mesh.triangles.push_back({{t[0] + 8, t[1] + 8, t[2] + 8}});
    mesh.vertices.insert(mesh.vertices.end(), other.vertices.begin(), other.vertices.end());
    mesh.vertices.emplace_back(0, 1, 0);
    mesh.vertices.emplace_back(2, 1, 0.5);
    mesh.vertices.emplace_back(1, 2, 1.5);
    mesh.triangles.push_back({{16, 17, 18}});
    const std::string obj = flatlattice::test::tempDir() + "oracle.obj";
    writeObj(obj, mesh);
    // faces: the first two triangles as one quad (0 1 3 2), the rest as triangles
    auto ply = [&](const std::string &format)
    {
        std::ostringstream out;
        out << "ply\nformat " << format << " 1.0\ncomment made by the test\nelement vertex " << mesh.vertices.size()
            << "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nelement face "
            << mesh.triangles.size() - 1 << "\nproperty list uchar int vertex_indices\nproperty float quality\n"
            << "end_header\n";
        const bool big = format == "binary_big_endian";
        auto raw = [&](const void *p, std::size_t n)
        {
            std::string bytes(static_cast<const char *>(p), n);
            if (big)
                std::reverse(bytes.begin(), bytes.end());
            out << bytes;
        };
        auto polygon = [&](const std::vector<int> &v)
        {
            if (format == "ascii")
            {
                out << v.size();
                for (int i : v)
                    out << " " << i;
                out << " 0.5\n";
                return;
            }
            const auto n = static_cast<unsigned char>(v.size());
            raw(&n, 1);
            for (int i : v)
                raw(&i, 4);
            const float q = 0.5f;
            raw(&q, 4);
        };
        for (const Vec3 &v : mesh.vertices)
        {
            if (format == "ascii")
                out << v.x() << " " << v.y() << " " << v.z() << " 7\n";
            else
            {
                for (int a = 0; a < 3; ++a)
                    raw(&v[a], 8);
                const unsigned char red = 7;
                raw(&red, 1);
            }
        }
        polygon({0, 1, 3, 2});
        for (std::size_t t = 2; t < mesh.triangles.size(); ++t)
            polygon({static_cast<int>(mesh.triangles[t][0]), static_cast<int>(mesh.triangles[t][1]),
                     static_cast<int>(mesh.triangles[t][2])});
        const std::string path = flatlattice::test::tempDir() + format + ".ply";
        std::ofstream(path, std::ios::binary) << out.str();
        return path;
    };
    // OFF with comments and the quad; STL as ASCII (keywords in capitals) and binary
    const std::string off = flatlattice::test::tempDir() + "mesh.off",
                      ascii = flatlattice::test::tempDir() + "ascii.stl",
                      binary = flatlattice::test::tempDir() + "binary.stl";
    {
        std::ofstream out(off);
        out << "# an OFF file\nOFF\n" << mesh.vertices.size() << " " << mesh.triangles.size() - 1 << " 0\n";
        for (const Vec3 &v : mesh.vertices)
            out << v.x() << " " << v.y() << " " << v.z() << "  # a vertex\n";
        out << "\n4 0 1 3 2\n";
        for (std::size_t t = 2; t < mesh.triangles.size(); ++t)
            out << "3 " << mesh.triangles[t][0] << " " << mesh.triangles[t][1] << " " << mesh.triangles[t][2]
                << " 255 0 0\n";
        std::ofstream stl(ascii);
        stl << "SOLID test\n";
        std::vector<std::array<Vec3, 3>> corners;
        for (const auto &t : mesh.triangles)
        {
            corners.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
            stl << "FACET NORMAL 0 0 0\n  OUTER LOOP\n";
            for (unsigned int v : t)
                stl << "    VERTEX " << mesh.vertices[v].x() << " " << mesh.vertices[v].y() << " "
                    << mesh.vertices[v].z() << "\n";
            stl << "  ENDLOOP\nENDFACET\n";
        }
        stl << "ENDSOLID test\n";
        writeBinaryStl(binary, corners);
    }
    FclObstacles oracle;
    oracle.addMeshFile(obj);
    std::vector<std::unique_ptr<FclObstacles>> plys;
    for (const std::string format :
         {"ascii", "binary_little_endian", "binary_big_endian", "off", "ascii.stl", "binary.stl"})
    {
        const std::string path = format == "off"          ? off
                                 : format == "ascii.stl"  ? ascii
                                 : format == "binary.stl" ? binary
                                                          : ply(format);
        const TriangleMesh read = flatlattice::loadTriangleMesh(path);
        EXPECT_EQ(read.triangles.size(), mesh.triangles.size()) << format;
        if (format.find("stl") == std::string::npos)  // STL repeats the vertices of each triangle
        {
            EXPECT_EQ(read.vertices.size(), mesh.vertices.size()) << format;
        }
        plys.push_back(std::make_unique<FclObstacles>());
        plys.back()->addMesh(read);
    }
    flatlattice::test::Random rng(41);
    int hits = 0;
    for (int i = 0; i < 300; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.1, 0.4), rng.uniform(0.05, 0.3));
        const BodyPose pose = randomPose(rng, Vec3(-0.5, -1, -0.5), Vec3(2.5, 2.5, 2));
        const bool expected = oracle.collides(body, pose);
        hits += expected;
        for (const auto &p : plys)
            EXPECT_EQ(p->collides(body, pose), expected) << i;
    }
    EXPECT_GT(hits, 30);
    EXPECT_LT(hits, 270);
}

TEST(FclObstacles, DistanceOverestimatesByFarLessThanTheSlack)
{
    // the gap between an ellipsoid and a ball is exact (the body's distance to the ball's centre
    // less its radius); FCL's distance is the reported one plus the slack taken off it
    flatlattice::test::Random rng(51);
    FclObstacles ball;
    const Vec3 c(0, 0, 1);
    const double radius = 0.35;
    ball.addSphere(c, radius);
    double worst = -1.0;
    int measured = 0;
    for (int i = 0; i < 20000; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.3));
        const BodyPose pose = randomPose(rng, c.array() - 1.5, c.array() + 1.5);
        const double gap = body.distance(pose, c) - radius;
        if (gap < 2 * FclObstacles::kDistanceSlack)
            continue;
        ++measured;
        worst = std::max(worst, ball.distance(body, pose) + FclObstacles::kDistanceSlack - gap);
    }
    EXPECT_GT(measured, 15000);
    EXPECT_LT(worst, 1e-5) << "FCL's distance exceeded the exact gap by " << worst << " m";
}

namespace
{
    /// Distance from q to the closed triangle abc, by its plane or its three edges (independent of
    /// the library's closest-point code).
    double pointTriangleDistance(const Vec3 &q, const Vec3 &a, const Vec3 &b, const Vec3 &c)
    {
        const Vec3 n = (b - a).cross(c - a);
        const Vec3 foot = q - n * (n.dot(q - a) / n.squaredNorm());
        auto inside = [&](const Vec3 &u, const Vec3 &v) { return (v - u).cross(foot - u).dot(n) >= 0.0; };
        if (inside(a, b) && inside(b, c) && inside(c, a))
            return (q - foot).norm();
        auto segment = [&](const Vec3 &u, const Vec3 &v)
        {
            const double t = std::clamp((q - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
            return (q - (u + t * (v - u))).norm();
        };
        return std::min({segment(a, b), segment(b, c), segment(c, a)});
    }

    /// The shapes of the closed-form tests, one set of each, with dense samples of their surfaces
    /// (every surface point within `spacing` of a sample) and an inside test.
    struct ShapeCase
    {
        std::string name;
        std::function<void(FclObstacles &)> add;
        std::vector<Vec3> surface;
        std::function<bool(const Vec3 &)> inside;
        Vec3 lo, hi;
    };

    std::vector<ShapeCase> shapeCases(double spacing)
    {
        std::vector<ShapeCase> cases;
        {
            ShapeCase box;
            box.name = "box";
            const Vec3 c(1, 2, 0.5), size(0.8, 0.04, 1.2);  // a thin wall, as the window's
            box.add = [=](FclObstacles &o) { o.addBox(c, size); };
            const TriangleMesh m = boxMesh(c - size / 2, c + size / 2);
            for (const auto &t : m.triangles)
                sampleTriangle(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]], spacing, box.surface);
            box.inside = [=](const Vec3 &q) { return ((q - c).cwiseAbs() - size / 2).maxCoeff() <= 0.0; };
            box.lo = c - size / 2;
            box.hi = c + size / 2;
            cases.push_back(box);
        }
        {
            ShapeCase ball;
            ball.name = "sphere";
            const Vec3 c(-1, 0.5, 1);
            const double r = 0.3;
            ball.add = [=](FclObstacles &o) { o.addSphere(c, r); };
            const int k = static_cast<int>(std::ceil(kPi * r / spacing));
            for (int i = 0; i <= k; ++i)
            {
                const double polar = kPi * i / k;
                const int m = std::max(1, static_cast<int>(std::ceil(2 * kPi * r * std::sin(polar) / spacing)));
                for (int j = 0; j < m; ++j)
                {
                    const double az = 2 * kPi * j / m;
                    ball.surface.push_back(
                        c + r * Vec3(std::sin(polar) * std::cos(az), std::sin(polar) * std::sin(az), std::cos(polar)));
                }
            }
            ball.inside = [=](const Vec3 &q) { return (q - c).norm() <= r; };
            ball.lo = c.array() - r;
            ball.hi = c.array() + r;
            cases.push_back(ball);
        }
        {
            ShapeCase cyl;
            cyl.name = "cylinder";
            const Vec3 c(0.5, -1, 1);
            const double r = 0.25, height = 0.9;
            cyl.add = [=](FclObstacles &o) { o.addCylinder(c, r, height); };
            const int m = static_cast<int>(std::ceil(2 * kPi * r / spacing));
            for (int j = 0; j < m; ++j)
            {
                const Vec3 dir(std::cos(2 * kPi * j / m), std::sin(2 * kPi * j / m), 0);
                for (double z = -height / 2; z <= height / 2 + 1e-12; z += spacing)
                    cyl.surface.push_back(c + r * dir + Vec3(0, 0, z));
                for (double rho = 0; rho <= r + 1e-12; rho += spacing)
                    for (double z : {-height / 2, height / 2})
                        cyl.surface.push_back(c + rho * dir + Vec3(0, 0, z));
            }
            cyl.inside = [=](const Vec3 &q)
            { return std::hypot(q.x() - c.x(), q.y() - c.y()) <= r && std::abs(q.z() - c.z()) <= height / 2; };
            cyl.lo = c - Vec3(r, r, height / 2);
            cyl.hi = c + Vec3(r, r, height / 2);
            cases.push_back(cyl);
        }
        return cases;
    }
}  // namespace

TEST(FclObstacles, ShapesWithoutFclNeverMissAContactOfTheDenseOracleNorOfFcl)
{
    // 4,000 random poses per shape, a third within 0.4 m of its surface, margins 0 and 0-0.1 m:
    // the closed-form answers against dense surface samples (never free when a sample is within the
    // margin or the centre is inside; never near when every sample is farther than margin + slack +
    // the sampling error) and against FCL (FclSettings::analytic false): they may differ only for
    // a body within FCL's GJK tolerance of the threshold.
    const double spacing = 0.02;
    flatlattice::FclSettings fclOnly;
    fclOnly.analytic = false;
    for (const ShapeCase &shape : shapeCases(spacing))
    {
        FclObstacles analytic, reference(fclOnly);
        shape.add(analytic);
        shape.add(reference);
        flatlattice::test::Random rng(71);
        int hits = 0, decided = 0, disagreements = 0, moreConservative = 0;
        double worstDisagreement = 0.0;
        for (int i = 0; i < 4000; ++i)
        {
            const EllipsoidBody body(rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.3));
            BodyPose pose = randomPose(rng, shape.lo.array() - 0.8, shape.hi.array() + 0.8);
            if (i % 3 == 0)
                pose.position =
                    shape
                        .surface[static_cast<std::size_t>(rng.integer(0, static_cast<int>(shape.surface.size()) - 1))] +
                    rng.vector(0.4, 3);
            const double margin = i % 2 == 0 ? 0.0 : rng.uniform(0.0, 0.1);
            const bool answer = analytic.collides(body, pose, margin);
            const bool fcl = reference.collides(body, pose, margin);
            if (answer != fcl)
            {
                ++disagreements;
                moreConservative += answer;
                // the threshold FCL applies, and its own distance (plus the slack it took off)
                const double threshold = margin > 0.0 ? margin + FclObstacles::kDistanceSlack : 0.0;
                const double off = std::abs(reference.distance(body, pose) + FclObstacles::kDistanceSlack - threshold);
                worstDisagreement = std::max(worstDisagreement, margin > 0.0 ? off : 0.0);
            }
            const double relevant = body.reach() + margin + 2 * spacing;
            double d = 1e9;
            for (const Vec3 &s : shape.surface)
                if ((s - pose.position).squaredNorm() <= relevant * relevant)
                    d = std::min(d, body.distance(pose, s));
            const bool within = d <= margin || shape.inside(pose.position);
            if (within)
            {
                ++decided;
                ++hits;
                EXPECT_TRUE(answer) << shape.name << " case " << i << ": free, but a sample is within the margin";
            }
            else if (d > margin + FclObstacles::kDistanceSlack + spacing)
            {
                ++decided;
                EXPECT_FALSE(answer) << shape.name << " case " << i << ": near, but every sample is " << d << " away";
            }
        }
        std::cout << shape.name << ": " << decided << " of 4000 decided by the samples (" << hits << " in contact); "
                  << disagreements << " answers differ from FCL's (" << moreConservative
                  << " more conservative), at most " << worstDisagreement << " m from the threshold\n";
        EXPECT_GT(decided, 3000) << shape.name;
        EXPECT_GT(hits, 400) << shape.name;
        EXPECT_LE(disagreements, 8) << shape.name;
        EXPECT_LT(worstDisagreement, 1e-4) << shape.name;
    }
}

TEST(FclObstacles, ShapeClearanceBoundsNeverExceedTheDistance)
{
    const double spacing = 0.01;
    for (const ShapeCase &shape : shapeCases(spacing))
    {
        FclObstacles obstacles;
        shape.add(obstacles);
        flatlattice::test::Random rng(72);
        int tight = 0;
        for (int i = 0; i < 2000; ++i)
        {
            const Vec3 q(rng.uniform(shape.lo.x() - 1, shape.hi.x() + 1),
                         rng.uniform(shape.lo.y() - 1, shape.hi.y() + 1),
                         rng.uniform(shape.lo.z() - 1, shape.hi.z() + 1));
            double d = 1e9;
            for (const Vec3 &s : shape.surface)
                d = std::min(d, (s - q).norm());
            if (shape.inside(q))
                d = 0.0;
            const double bound = obstacles.clearanceBound(q);
            EXPECT_LE(bound, d + 1e-12) << shape.name << " at " << q.transpose();
            tight += bound >= d - spacing;
        }
        EXPECT_EQ(tight, 2000) << shape.name << ": the bound is the exact distance to the shape";
    }
}

TEST(ShapeDistance, CylinderDistanceIsTheDistanceToItsNearestPoint)
{
    // the clearance bound's closed form against the distance to the projection (hypot), on points
    // inside, beside, above and off the rims of random cylinders
    flatlattice::test::Random rng(73);
    int inside = 0, radial = 0, axial = 0;
    for (int i = 0; i < 20000; ++i)
    {
        const flatlattice::detail::CylinderShape c{Vec3(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-5, 5)),
                                                   rng.uniform(0.05, 2.0), rng.uniform(0.05, 3.0)};
        const Vec3 x = c.centre + Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-4, 4));
        const double expected = (x - c.project(x)).norm();
        ASSERT_NEAR(c.distance(x), expected, 1e-12 * (1.0 + x.cwiseAbs().maxCoeff())) << x.transpose();
        const bool within = (x - c.centre).head<2>().norm() <= c.radius,
                   level = std::abs(x.z() - c.centre.z()) <= c.halfHeight;
        inside += within && level;
        radial += !within && level;
        axial += within && !level;
    }
    EXPECT_GT(inside, 500);
    EXPECT_GT(radial, 2000);
    EXPECT_GT(axial, 500);
}

TEST(FclObstacles, MeshFieldAndTrianglesNeverMissAContactOfFcl)
{
    // the bundled skir mesh and the OBJ test mesh of two boxes and a slope, 4,000 random poses each
    // (half within 0.4 m of a vertex): the mesh's distance field and closed-form triangle tests
    // against FCL, and clearanceBound against the exact distance to every triangle
    TriangleMesh slope = boxMesh(Vec3(0, 0, 0), Vec3(1, 0.5, 0.5));
    slope.vertices.emplace_back(0, 1, 0);
    slope.vertices.emplace_back(2, 1, 0.5);
    slope.vertices.emplace_back(1, 2, 1.5);
    slope.triangles.push_back({{8, 9, 10}});
    const std::vector<TriangleMesh> meshes = {
        flatlattice::loadTriangleMesh(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/mpl/skir.stl"), slope};
    flatlattice::FclSettings fclOnly;
    fclOnly.analytic = false;
    for (std::size_t m = 0; m < meshes.size(); ++m)
    {
        const TriangleMesh &mesh = meshes[m];
        FclObstacles analytic, reference(fclOnly);
        analytic.addMesh(mesh);
        reference.addMesh(mesh);
        Vec3 lo = mesh.vertices.front(), hi = lo;
        for (const Vec3 &v : mesh.vertices)
        {
            lo = lo.cwiseMin(v);
            hi = hi.cwiseMax(v);
        }
        flatlattice::test::Random rng(73 + static_cast<unsigned int>(m));
        int hits = 0, disagreements = 0, moreConservative = 0, skippable = 0;
        double worstDisagreement = 0.0, slackSum = 0.0;
        for (int i = 0; i < 4000; ++i)
        {
            const EllipsoidBody body(rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.3));
            BodyPose pose = randomPose(rng, lo.array() - 0.5, hi.array() + 0.5);
            if (i % 2 == 0)
                pose.position = mesh.vertices[static_cast<std::size_t>(
                                    rng.integer(0, static_cast<int>(mesh.vertices.size()) - 1))] +
                                rng.vector(0.4, 3);
            const double margin = i % 2 == 0 ? 0.0 : rng.uniform(0.0, 0.1);
            const bool answer = analytic.collides(body, pose, margin);
            const bool fcl = reference.collides(body, pose, margin);
            hits += fcl;
            if (answer != fcl)
            {
                ++disagreements;
                moreConservative += answer;
                const double threshold = margin > 0.0 ? margin + FclObstacles::kDistanceSlack : 0.0;
                worstDisagreement = std::max(worstDisagreement, std::abs(reference.distance(body, pose) +
                                                                         FclObstacles::kDistanceSlack - threshold));
            }
            double d = 1e9;
            for (const auto &t : mesh.triangles)
                d = std::min(d, pointTriangleDistance(pose.position, mesh.vertices[t[0]], mesh.vertices[t[1]],
                                                      mesh.vertices[t[2]]));
            const double bound = analytic.clearanceBound(pose.position);
            EXPECT_LE(bound, d + 1e-12) << "mesh " << m << " at " << pose.position.transpose();
            slackSum += d - bound;
            skippable += bound > body.reach();
        }
        std::cout << "mesh " << m << ": " << hits << " of 4000 in contact (FCL); " << disagreements
                  << " answers differ from FCL's (" << moreConservative << " more conservative), at most "
                  << worstDisagreement << " m from the threshold; clearanceBound below the distance by "
                  << slackSum / 4000 << " m on average, " << skippable << " centres cleared by it\n";
        EXPECT_GT(hits, 800);
        EXPECT_LE(disagreements, 8);
        EXPECT_LT(worstDisagreement, 1e-4);
    }
}

TEST(FclObstacles, CertifiedPrimitivesThroughShapesAndMeshesNeverTouchThemUnderAnFclOracle)
{
    // 1,200 random primitives of orders 1-4 through boxes, cylinders, spheres and a mesh, checked by
    // the certified EllipsoidValidityChecker on the closed-form tests; the oracle is FCL alone
    // (FclSettings::analytic false) at 1 ms steps. No valid primitive may touch an object, and the
    // checker's answers equal those it gives on FCL alone.
    flatlattice::test::Random rng(74);
    flatlattice::FclSettings fclOnly;
    fclOnly.analytic = false;
    auto analytic = std::make_shared<FclObstacles>();
    auto reference = std::make_shared<FclObstacles>(fclOnly);
    for (FclObstacles *o : {analytic.get(), reference.get()})
    {
        o->addBox(Vec3(2.02, -1.6, 2), Vec3(0.04, 2.7, 4));  // the window's wall, a slot at y = 0
        o->addBox(Vec3(2.02, 1.6, 2), Vec3(0.04, 2.7, 4));
        o->addCylinder(Vec3(1, 3, 2), 0.2, 2.5);
        o->addSphere(Vec3(3, 1, 1), 0.4);
        o->addMesh(boxMesh(Vec3(0.5, 0.5, 0.5), Vec3(1.2, 1.5, 0.9)));
    }
    const EllipsoidBody body(0.35, 0.1);
    int colliding = 0, valid = 0, differ = 0;
    for (unsigned int order = 1; order <= 4; ++order)
    {
        auto space =
            std::make_shared<flatlattice::FlatStateSpace>(3, order, flatlattice::FlatLimits{10.0, 20.0, 100.0});
        space->setPositionBounds(Vec3(-6, -6, -6), Vec3(6, 6, 6));
        auto si = std::make_shared<ompl::base::SpaceInformation>(space);
        const flatlattice::EllipsoidValidityChecker checker(si, body, analytic);
        const flatlattice::EllipsoidValidityChecker fclChecker(si, body, reference);
        for (int i = 0; i < 300; ++i)
        {
            const flatlattice::Primitive p = flatlattice::test::randomPrimitive(rng, order);
            bool truth = false;
            for (double t = 0.0;; t = std::min(p.duration(), t + 1e-3))
            {
                truth = truth ||
                        reference->collides(body, flatlattice::detail::EllipsoidCheckerProbe::poseAt(checker, p, t));
                if (truth || t >= p.duration())
                    break;
            }
            const bool ok = checker.isPrimitiveValid(p);
            colliding += truth;
            valid += ok;
            differ += ok != fclChecker.isPrimitiveValid(p);
            if (truth)
            {
                EXPECT_FALSE(ok) << "order " << order << " case " << i;
            }
        }
    }
    std::cout << colliding << " of 1200 primitives touch an object (FCL at 1 ms), " << valid << " valid, " << differ
              << " answers differ from the check on FCL alone\n";
    EXPECT_GT(colliding, 200);
    EXPECT_GT(valid, 200);
    EXPECT_LE(differ, 2);
}

namespace
{
    /// Every triangle of a model as assimp reads it (no post-processing; polygons as fans, as
    /// loadTriangleMesh makes them), each as its three corners in order.
    std::multiset<std::array<double, 9>> assimpTriangles(const std::string &path)
    {
        Assimp::Importer importer;
        const aiScene *scene = importer.ReadFile(path, 0);
        EXPECT_NE(scene, nullptr) << importer.GetErrorString();
        std::multiset<std::array<double, 9>> out;
        if (scene == nullptr)
            return out;
        std::function<void(const aiNode *, const aiMatrix4x4 &)> visit = [&](const aiNode *node, const aiMatrix4x4 &up)
        {
            const aiMatrix4x4 transform = up * node->mTransformation;
            for (unsigned int m = 0; m < node->mNumMeshes; ++m)
            {
                const aiMesh *mesh = scene->mMeshes[node->mMeshes[m]];
                for (unsigned int f = 0; f < mesh->mNumFaces; ++f)
                {
                    const aiFace &face = mesh->mFaces[f];
                    for (unsigned int k = 2; k < face.mNumIndices; ++k)
                    {
                        std::array<double, 9> t{};
                        const unsigned int corners[3] = {face.mIndices[0], face.mIndices[k - 1], face.mIndices[k]};
                        for (int c = 0; c < 3; ++c)
                        {
                            const aiVector3D p = transform * mesh->mVertices[corners[c]];
                            t[3 * c] = static_cast<double>(p.x);
                            t[3 * c + 1] = static_cast<double>(p.y);
                            t[3 * c + 2] = static_cast<double>(p.z);
                        }
                        out.insert(t);
                    }
                }
            }
            for (unsigned int c = 0; c < node->mNumChildren; ++c)
                visit(node->mChildren[c], transform);
        };
        visit(scene->mRootNode, aiMatrix4x4());
        return out;
    }

    /// The same of loadTriangleMesh's result.
    std::multiset<std::array<double, 9>> ourTriangles(const TriangleMesh &mesh)
    {
        std::multiset<std::array<double, 9>> out;
        for (const auto &t : mesh.triangles)
        {
            std::array<double, 9> corners{};
            for (int c = 0; c < 3; ++c)
                for (int a = 0; a < 3; ++a)
                    corners[3 * c + a] = mesh.vertices[t[c]][a];
            out.insert(corners);
        }
        return out;
    }
}  // namespace

// The oracle is assimp's OBJ importer, which loadTriangleMesh no longer uses: on random models
// with every vertex-reference form, negative references, polygons, attributes, groups, materials,
// comments and CRLF line ends, both read the same triangles.
TEST(FclObstacles, ObjReaderReadsWhatAssimpReads)
{
    flatlattice::test::Random rng;
    const std::string dir = flatlattice::test::tempDir();
    for (int model = 0; model < 60; ++model)
    {
        std::ostringstream obj;
        obj.precision(7);
        const char *eol = model % 3 == 0 ? "\r\n" : "\n";
        obj << "# model " << model << eol << "o thing" << eol;
        int vertices = 0;
        for (int block = 0; block < 4; ++block)
        {
            obj << "g part" << block << eol << "usemtl m" << block % 2 << eol << "s " << block % 2 << eol;
            const int add = 3 + static_cast<int>(rng.uniform(0, 6));
            for (int v = 0; v < add; ++v)
            {
                obj << "v " << rng.uniform(-5, 5) << " " << rng.uniform(-5, 5) << " " << rng.uniform(-5, 5);
                if (v % 4 == 1)
                    obj << " 1.0";  // a weight
                obj << eol << "vt " << rng.uniform(0, 1) << " " << rng.uniform(0, 1) << eol << "vn 0 0 1" << eol;
            }
            vertices += add;
            for (int f = 0; f < 3; ++f)
            {
                const int corners = 3 + static_cast<int>(rng.uniform(0, 3));
                const int form = static_cast<int>(rng.uniform(0, 4));
                obj << "f";
                std::vector<int> chosen;  // distinct corners (a repeated one makes a degenerate triangle,
                                          // which loadTriangleMesh drops and assimp keeps)
                while (static_cast<int>(chosen.size()) < std::min(corners, vertices))
                {
                    const int at = 1 + static_cast<int>(rng.uniform(0, vertices - 0.001));
                    if (std::find(chosen.begin(), chosen.end(), at) == chosen.end())
                        chosen.push_back(at);
                }
                for (const int at : chosen)
                {
                    const int ref = rng.uniform(0, 1) < 0.3 ? at - vertices - 1 : at;  // negative: from the end
                    obj << " " << ref;
                    if (form == 1)
                        obj << "/" << std::abs(ref);
                    else if (form == 2)
                        obj << "//" << std::abs(ref);
                    else if (form == 3)
                        obj << "/" << std::abs(ref) << "/" << std::abs(ref);
                }
                obj << eol << "# a comment line (assimp reads no comment after a face)" << eol;
            }
        }
        const std::string path = dir + "model" + std::to_string(model) + ".obj";
        std::ofstream(path, std::ios::binary) << obj.str();
        const TriangleMesh ours = flatlattice::loadTriangleMesh(path);
        // the same triangles, corners in the same order, to assimp's float parsing (not correctly
        // rounded: it differs in the last digit)
        std::vector<std::array<double, 9>> theirs;
        for (const auto &t : assimpTriangles(path))
            theirs.push_back(t);
        ASSERT_EQ(ours.triangles.size(), theirs.size()) << obj.str();
        for (const auto &t : ourTriangles(ours))
        {
            const auto match = std::find_if(theirs.begin(), theirs.end(),
                                            [&](const std::array<double, 9> &u)
                                            {
                                                for (int k = 0; k < 9; ++k)
                                                    if (std::abs(t[k] - u[k]) > 1e-5)
                                                        return false;
                                                return true;
                                            });
            ASSERT_NE(match, theirs.end()) << obj.str();
            theirs.erase(match);
        }
    }
}

TEST(FclObstacles, ObjReaderNamesTheLineOfWhatIsWrong)
{
    const std::string dir = flatlattice::test::tempDir();
    int n = 0;
    auto load = [&](const std::string &text)
    {
        const std::string path = dir + "case" + std::to_string(n++) + ".obj";
        std::ofstream(path, std::ios::binary) << text;
        return flatlattice::loadTriangleMesh(path);
    };
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    // what the specification allows beyond assimp's tests: a statement continued with '\', extra
    // numbers after a vertex (colours, as MeshLab writes them), points and lines (no surface)
    const TriangleMesh continued = load("v 0 0 \\\n 0\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\np 1\nl 1 2\nf 1 \\\n2 3\n");
    ASSERT_EQ(continued.triangles.size(), 1u);
    EXPECT_EQ(continued.vertices[continued.triangles[0][1]], Vec3(1, 0, 0));
    EXPECT_EQ(load(tri + "f -3 -2 -1\n").triangles.size(), 1u);
    EXPECT_EQ(load(tri + "v 1 1 0\nf 1 2 4 3\n").triangles.size(), 2u);

    const std::pair<std::string, std::string> cases[] = {
        {tri + "f 1 2 0\n", "OBJ line 4: a face names vertex 0 of the 3 read so far"},
        {tri + "f 1 2 4\n", "OBJ line 4: a face names vertex 4 of the 3 read so far"},
        {tri + "f -4 1 2\n", "OBJ line 4: a face names vertex -4"},
        {tri + "f 1 2\n", "OBJ line 4: a face needs three vertices or more"},
        {tri + "f 1 x 3\n", "OBJ line 4: 'x' is not a vertex reference"},
        {tri + "f 1 2 99999999999999999999\n", "is not a vertex reference"},
        {"v 0 0\n", "OBJ line 1: a vertex needs three coordinates"},
        {"# c\nv 0 one 0\n", "OBJ line 2: 'one' is not a number"},
        {"v 0 0 1e999\n", "OBJ line 1: a vertex coordinate is not finite"},
        {"v 0 0 nan\n", "not finite"},
        {tri + "vv 1 2 3\n", "OBJ line 4: unknown statement 'vv'"},
        {"cstype bspline\n", "OBJ line 1: free-form geometry ('cstype') is not read"},
        {"format%tllib missmn\n", "OBJ line 1: unknown statement 'format%tllib'"},  // fuzz_mesh's find
        {"v 0 0 \\\n0\nvv\n", "OBJ line 3: unknown statement 'vv'"},  // lines counted through a continuation
        {tri, "has no triangles"},
    };
    for (const auto &[bad, expected] : cases)
    {
        const std::string text = bad;  // (a structured binding cannot be captured in C++17)
        const std::string message = errorOf([&] { load(text); });
        EXPECT_NE(message.find(expected), std::string::npos) << text << " -> " << message;
        EXPECT_NE(message.find(dir), std::string::npos) << message;
    }
}

namespace
{
    /// One object, added to an FclObstacles of its own (too few to be indexed) and to a group.
    using AddObject = std::function<void(FclObstacles &)>;

    /// Random boxes, spheres, cylinders and small box meshes about `offset`, spread over a
    /// forest-sized region.
    std::vector<AddObject> randomObjects(flatlattice::test::Random &rng, int count, const Vec3 &offset)
    {
        std::vector<AddObject> objects;
        for (int i = 0; i < count; ++i)
        {
            const Vec3 c = offset + Vec3(rng.uniform(0, 12), rng.uniform(-3, 3), rng.uniform(0, 3));
            const double r = rng.uniform(0.05, 0.4);
            switch (i % 4)
            {
                case 0:
                    objects.push_back([c, r](FclObstacles &o) { o.addBox(c, Vec3(2 * r, r, 3 * r)); });
                    break;
                case 1:
                    objects.push_back([c, r](FclObstacles &o) { o.addSphere(c, r); });
                    break;
                case 2:
                    objects.push_back([c, r](FclObstacles &o) { o.addCylinder(c, r, 3.0); });
                    break;
                default:
                    objects.push_back([c, r](FclObstacles &o) { o.addMesh(boxMesh(c, c + Vec3(r, 2 * r, r))); });
            }
        }
        return objects;
    }

    /// The least of the objects' own clearance bounds at q.
    double leastOwnBound(const std::vector<std::unique_ptr<FclObstacles>> &own, const Vec3 &q)
    {
        double least = flatlattice::kInfiniteClearance;
        for (const auto &o : own)
            least = std::min(least, o->clearanceBound(q));
        return least;
    }
}  // namespace

TEST(FclObstacles, ClearanceBoundOfManyObjectsIsTheLeastOfEachObjectsOwn)
{
    // the group's bound (through its index of which objects can be nearest) against the minimum
    // over each object alone, bit for bit: 5,000 points in and around the objects and 500 far
    // outside, for 8 to 120 objects, with and without the closed-form shapes, near the origin and
    // 50 km from it
    flatlattice::test::Random rng(2026);
    for (const bool analytic : {true, false})
        for (const Vec3 &offset : {Vec3(0, 0, 0), Vec3(5e4, -3e4, 100)})
            for (const int count : {8, 40, 120})
            {
                const std::vector<AddObject> objects = randomObjects(rng, count, offset);
                flatlattice::FclSettings settings;
                settings.analytic = analytic;
                FclObstacles group(settings);
                std::vector<std::unique_ptr<FclObstacles>> own;
                for (const AddObject &add : objects)
                {
                    add(group);
                    own.push_back(std::make_unique<FclObstacles>(settings));
                    add(*own.back());
                }
                int differing = 0;
                for (int i = 0; i < 5500; ++i)
                {
                    const double far = i < 5000 ? 2.0 : 200.0;
                    const Vec3 q = offset + Vec3(rng.uniform(-far, 12 + far), rng.uniform(-3 - far, 3 + far),
                                                 rng.uniform(-far, 3 + far));
                    const double expected = leastOwnBound(own, q);
                    differing += group.clearanceBound(q) != expected;
                    EXPECT_EQ(group.clearanceBound(q), expected)
                        << count << " objects, analytic " << analytic << ", at " << q.transpose();
                }
                EXPECT_EQ(differing, 0);
                // a point with a NaN coordinate lies in no cell: the group answers as the objects do
                const Vec3 nan(std::nan(""), offset.y(), offset.z());
                const double answer = group.clearanceBound(nan), least = leastOwnBound(own, nan);
                EXPECT_TRUE(answer == least || (std::isnan(answer) && std::isnan(least))) << answer << " " << least;
            }
}

TEST(FclObstacles, ClearanceBoundFollowsGeometryAddedAfterAQuery)
{
    flatlattice::test::Random rng(7);
    const std::vector<AddObject> objects = randomObjects(rng, 30, Vec3::Zero());
    FclObstacles group;
    std::vector<std::unique_ptr<FclObstacles>> own;
    for (std::size_t k = 0; k < objects.size(); ++k)
    {
        objects[k](group);
        own.push_back(std::make_unique<FclObstacles>());
        objects[k](*own.back());
        if (k % 10 != 9)
            continue;
        for (int i = 0; i < 500; ++i)
        {
            const Vec3 q(rng.uniform(-1, 13), rng.uniform(-4, 4), rng.uniform(-1, 4));
            ASSERT_EQ(group.clearanceBound(q), leastOwnBound(own, q)) << k + 1 << " objects, at " << q.transpose();
        }
    }
}

TEST(FclObstacles, ClearanceBoundsOnFourThreadsAreTheSerialOnes)
{
    // the first queries race to build the index: each answer must be the serial one
    flatlattice::test::Random rng(11);
    const std::vector<AddObject> objects = randomObjects(rng, 60, Vec3::Zero());
    FclObstacles group;
    FclObstacles serial;
    for (const AddObject &add : objects)
    {
        add(group);
        add(serial);
    }
    std::vector<Vec3> points;
    for (int i = 0; i < 4000; ++i)
        points.emplace_back(rng.uniform(-1, 13), rng.uniform(-4, 4), rng.uniform(-1, 4));
    std::vector<double> expected;
    for (const Vec3 &q : points)
        expected.push_back(serial.clearanceBound(q));
    std::vector<std::future<int>> runs;
    for (int t = 0; t < 4; ++t)
        runs.push_back(std::async(std::launch::async,
                                  [&, t]
                                  {
                                      int wrong = 0;
                                      for (std::size_t i = 0; i < points.size(); ++i)
                                      {
                                          const std::size_t j =
                                              (i + 1000 * static_cast<std::size_t>(t)) % points.size();
                                          wrong += group.clearanceBound(points[j]) != expected[j];
                                      }
                                      return wrong;
                                  }));
    for (auto &r : runs)
        EXPECT_EQ(r.get(), 0);
}
