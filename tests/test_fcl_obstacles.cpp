#include "flatlattice/FclObstacles.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <fstream>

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

TEST(FclObstacles, OctomapAgreesWithItsLeavesAsBoxes)
{
    const double res = 0.1;
    octomap::OcTree tree(res);
    flatlattice::test::Random rng(10);
    for (int i = 0; i < 300; ++i)
        tree.updateNode(octomap::point3d(static_cast<float>(rng.uniform(0, 2)), static_cast<float>(rng.uniform(0, 2)),
                                         static_cast<float>(rng.uniform(0, 1))),
                        true);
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

TEST(FclObstacles, BundledSkirMeshLoads)
{
    const auto mesh = flatlattice::loadTriangleMesh(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/mpl/skir.stl");
    EXPECT_EQ(mesh.triangles.size(), 229u);  // as examples/scenes/mpl/NOTICE.md says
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
