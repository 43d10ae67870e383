#include "flatlattice/collision/PointCloudObstacles.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <thread>

using flatlattice::BodyPose;
using flatlattice::EllipsoidBody;
using flatlattice::PointCloudObstacles;
using flatlattice::PointCloudSettings;
using flatlattice::Vec3;

namespace
{
    constexpr double kPi = 3.14159265358979323846;

    std::vector<Vec3> randomCloud(flatlattice::test::Random &rng, std::size_t n, double size)
    {
        std::vector<Vec3> pts;
        for (std::size_t i = 0; i < n; ++i)
        {
            // half uniform, half in small clusters (walls and posts are dense, space is empty)
            if (i % 2 == 0 || pts.empty())
                pts.emplace_back(rng.uniform(0, size), rng.uniform(0, size), rng.uniform(0, size));
            else
                pts.push_back(pts[static_cast<std::size_t>(rng.integer(0, static_cast<int>(pts.size()) - 1))] +
                              rng.vector(0.05, 3));
        }
        return pts;
    }

    /// A pose whose z_B is tilted by `tilt` from vertical in a random direction.
    BodyPose tiltedPose(flatlattice::test::Random &rng, const Vec3 &p, double tilt)
    {
        const double az = rng.uniform(-kPi, kPi);
        BodyPose pose;
        pose.position = p;
        pose.zAxis = Vec3(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az), std::cos(tilt));
        return pose;
    }

    double nearestBruteForce(const std::vector<Vec3> &pts, const Vec3 &q)
    {
        double best = flatlattice::kInfiniteClearance;
        for (const Vec3 &x : pts)
            best = std::min(best, (x - q).norm());
        return best;
    }
}  // namespace

class PointCloudResolution : public ::testing::TestWithParam<double>
{
};

TEST_P(PointCloudResolution, CollidesEqualsBruteForce)
{
    flatlattice::test::Random rng(flatlattice::test::kSeed + static_cast<unsigned int>(GetParam() * 1000));
    PointCloudSettings settings;
    settings.distanceFieldResolution = GetParam();
    const PointCloudObstacles cloud(randomCloud(rng, 3000, 6.0), settings);
    int hits = 0, total = 0;
    for (int i = 0; i < 6000; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.3));
        // tilts: upright, exactly 60 degrees, and anything up to 90
        const double tilt = i % 3 == 0 ? 0.0 : i % 3 == 1 ? kPi / 3 : rng.uniform(0, kPi / 2);
        const BodyPose pose = tiltedPose(rng, Vec3(rng.uniform(-1, 7), rng.uniform(-1, 7), rng.uniform(-1, 7)), tilt);
        const double margin = i % 2 == 0 ? 0.0 : rng.uniform(0.0, 0.1);
        // the oracle: every point, by EllipsoidBody::near
        const bool expected = std::any_of(cloud.points().begin(), cloud.points().end(),
                                          [&](const Vec3 &q) { return body.near(pose, q, margin); });
        ASSERT_EQ(cloud.collides(body, pose, margin), expected) << "case " << i;
        hits += expected;
        ++total;
    }
    // both answers occur often, so the comparison means something
    EXPECT_GT(hits, total / 10);
    EXPECT_LT(hits, total * 9 / 10);
}

TEST_P(PointCloudResolution, ClearanceBoundNeverExceedsTheNearestPoint)
{
    flatlattice::test::Random rng(flatlattice::test::kSeed + 7);
    PointCloudSettings settings;
    settings.distanceFieldResolution = GetParam();
    const auto pts = randomCloud(rng, 1500, 5.0);
    const PointCloudObstacles cloud(pts, settings);
    double slack = 0.0;
    for (int i = 0; i < 3000; ++i)
    {
        const Vec3 q(rng.uniform(-3, 8), rng.uniform(-3, 8), rng.uniform(-3, 8));
        const double exact = nearestBruteForce(pts, q);
        const double bound = cloud.clearanceBound(q);
        ASSERT_LE(bound, exact) << q.transpose();
        ASSERT_GE(bound, 0.0);
        slack = std::max(slack, exact - bound);
    }
    // and it is useful: within the voxel slack of the truth (plus the box bound outside the field)
    if (GetParam() > 0.0)
    {
        EXPECT_LT(slack, 3.0);
    }
}

TEST_P(PointCloudResolution, DistanceEqualsBruteForce)
{
    flatlattice::test::Random rng(flatlattice::test::kSeed + 11);
    PointCloudSettings settings;
    settings.distanceFieldResolution = GetParam();
    const auto pts = randomCloud(rng, 800, 4.0);
    const PointCloudObstacles cloud(pts, settings);
    for (int i = 0; i < 1000; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.3));
        const BodyPose pose =
            tiltedPose(rng, Vec3(rng.uniform(-1, 5), rng.uniform(-1, 5), rng.uniform(-1, 5)), rng.uniform(0, kPi / 2));
        double expected = flatlattice::kInfiniteClearance;
        for (const Vec3 &q : pts)
            expected = std::min(expected, body.distance(pose, q));
        ASSERT_DOUBLE_EQ(cloud.distance(body, pose), expected);
    }
}

INSTANTIATE_TEST_SUITE_P(FieldResolutions, PointCloudResolution, ::testing::Values(0.0, 0.05, 0.1, 0.37));

TEST(PointCloud, TiltLetsTheBodyThroughWhereTheSphereTouches)
{
    // two walls of points 0.55 apart (x = +-0.275), the body between them
    std::vector<Vec3> pts;
    for (double y = -1; y <= 1; y += 0.02)
        for (double z = -1; z <= 1; z += 0.02)
        {
            pts.emplace_back(-0.275, y, z);
            pts.emplace_back(0.275, y, z);
        }
    const PointCloudObstacles cloud(pts);
    const EllipsoidBody disc(0.35, 0.1);
    BodyPose upright;
    EXPECT_TRUE(cloud.collides(disc, upright));
    BodyPose rolled;
    rolled.zAxis = Vec3(std::sin(kPi / 3), 0, std::cos(kPi / 3));  // 60 degrees of roll
    EXPECT_FALSE(cloud.collides(disc, rolled));
    EXPECT_TRUE(cloud.collides(flatlattice::SphereBody(0.35), rolled));
}

TEST(PointCloud, EmptyCloudIsFree)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const PointCloudObstacles cloud({});
    const EllipsoidBody body(0.3, 0.1);
    EXPECT_FALSE(cloud.collides(body, BodyPose{}, 1.0));
    EXPECT_EQ(cloud.clearanceBound(Vec3::Zero()), flatlattice::kInfiniteClearance);
    EXPECT_EQ(cloud.distance(body, BodyPose{}), flatlattice::kInfiniteClearance);
    EXPECT_NE(cloud.describe().find("0 points"), std::string::npos);
}

TEST(PointCloud, RejectsNonFinitePointsByIndex)
{
    std::vector<Vec3> pts(5, Vec3::Ones());
    pts[3].y() = std::nan("");
    try
    {
        PointCloudObstacles cloud(pts);
        FAIL();
    }
    catch (const std::invalid_argument &e)
    {
        EXPECT_NE(std::string(e.what()).find("point 3"), std::string::npos) << e.what();
    }
    pts[3] = Vec3(0, std::numeric_limits<double>::infinity(), 0);
    EXPECT_THROW(PointCloudObstacles{pts}, std::invalid_argument);
}

TEST(PointCloud, SettingsAreCheckedAndTheFieldIsCoarsenedToFit)
{
    std::vector<Vec3> pts{Vec3::Zero(), Vec3(10, 10, 10)};
    PointCloudSettings bad;
    bad.distanceFieldResolution = -0.1;
    EXPECT_THROW(PointCloudObstacles(pts, bad), std::invalid_argument);
    bad.distanceFieldResolution = std::nan("");
    EXPECT_THROW(PointCloudObstacles(pts, bad), std::invalid_argument);
    bad = PointCloudSettings{};
    bad.maxDistanceFieldVoxels = 0;
    EXPECT_THROW(PointCloudObstacles(pts, bad), std::invalid_argument);

    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    PointCloudSettings small;
    small.distanceFieldResolution = 0.01;  // 1200^3 voxels asked for
    small.maxDistanceFieldVoxels = 100000;
    const PointCloudObstacles cloud(pts, small);
    EXPECT_LE(cloud.distanceFieldVoxels(), 100000u);
    EXPECT_GT(cloud.distanceFieldResolution(), 0.01);
    EXPECT_LE(cloud.clearanceBound(Vec3(5, 5, 5)), std::sqrt(75.0));

    // a long thin cloud (found by fuzz_point_cloud: the per-axis voxel count overflowed): the field
    // is coarsened per axis too, and the answers stay exact
    const std::vector<Vec3> thin{Vec3(0, 0, 0), Vec3(1e300, 0, 0), Vec3(0.5, 0, 0)};
    const PointCloudObstacles far(thin);
    EXPECT_LE(far.distanceFieldVoxels(), PointCloudSettings{}.maxDistanceFieldVoxels);
    // a few points far apart get a field of at most 2^20 voxels (16 MB to build), not 2^26 (1 GB)
    EXPECT_LE(far.distanceFieldVoxels(), std::size_t{1} << 20);
    const std::vector<Vec3> spread{Vec3(0, 0, 0), Vec3(1e7, 1e7, 0), Vec3(0, 1e7, 1e7)};
    const PointCloudObstacles sparse(spread);
    EXPECT_LE(sparse.distanceFieldVoxels(), std::size_t{1} << 20);
    EXPECT_GT(sparse.distanceFieldVoxels(), std::size_t{1} << 19);
    const EllipsoidBody probe(0.3, 0.1);
    EXPECT_TRUE(sparse.collides(probe, BodyPose{Vec3(1e7, 1e7, 0.05), Vec3::UnitZ()}));
    EXPECT_FALSE(sparse.collides(probe, BodyPose{Vec3(1e7, 1e7, 0.5), Vec3::UnitZ()}));
    bad = PointCloudSettings{};
    bad.distanceFieldVoxelsPerPoint = 0;
    EXPECT_THROW(PointCloudObstacles(pts, bad), std::invalid_argument);
    const EllipsoidBody body(0.3, 0.1);
    EXPECT_TRUE(far.collides(body, BodyPose{Vec3(0.6, 0, 0), Vec3::UnitZ()}));
    EXPECT_FALSE(far.collides(body, BodyPose{Vec3(2, 0, 0), Vec3::UnitZ()}));
    // an extent that overflows a double is refused, naming the axis
    const std::vector<Vec3> huge{Vec3(-1e308, 0, 0), Vec3(1e308, 0, 0)};
    try
    {
        const PointCloudObstacles overflow(huge);
        ADD_FAILURE() << "accepted an extent of 2e308";
    }
    catch (const std::invalid_argument &e)
    {
        EXPECT_NE(std::string(e.what()).find("extent along axis 0 overflows"), std::string::npos) << e.what();
    }
}

TEST(PointCloud, ConcurrentQueriesGiveTheSerialAnswers)
{
    flatlattice::test::Random rng;
    const PointCloudObstacles cloud(randomCloud(rng, 5000, 6.0));
    const EllipsoidBody body(0.3, 0.1);
    std::vector<BodyPose> poses;
    for (int i = 0; i < 4000; ++i)
        poses.push_back(
            tiltedPose(rng, Vec3(rng.uniform(0, 6), rng.uniform(0, 6), rng.uniform(0, 6)), rng.uniform(0, 1.2)));
    std::vector<char> serial(poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i)
        serial[i] = cloud.collides(body, poses[i], 0.02);
    std::vector<std::vector<char>> parallel(4, std::vector<char>(poses.size()));
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back(
            [&, t]
            {
                for (std::size_t i = 0; i < poses.size(); ++i)
                    parallel[t][i] = cloud.collides(body, poses[i], 0.02);
            });
    for (auto &th : threads)
        th.join();
    for (const auto &p : parallel)
        EXPECT_EQ(p, serial);
}

TEST(PointCloud, DistanceFieldIsTheExactVoxelTransform)
{
    // The field's bound in voxel c is the distance between the box of c and the nearest box of a
    // voxel that holds a point: compare with brute force over those voxels.
    flatlattice::test::Random rng(99);
    const auto pts = randomCloud(rng, 300, 3.0);
    PointCloudSettings settings;
    settings.distanceFieldResolution = 0.2;
    settings.distanceFieldPadding = 1.0;
    const PointCloudObstacles cloud(pts, settings);
    Vec3 lo = pts.front();
    for (const Vec3 &p : pts)
        lo = lo.cwiseMin(p);
    const Vec3 origin = lo.array() - 1.0;
    const double res = 0.2;
    std::vector<Eigen::Vector3d> occupied;
    for (const Vec3 &p : pts)
        occupied.push_back(((p - origin) / res).array().floor());
    int compared = 0;
    for (int i = 0; i < 2000; ++i)
    {
        const Eigen::Vector3d cell(rng.integer(0, 24), rng.integer(0, 24), rng.integer(0, 24));
        double gap = 1e9;
        for (const auto &c : occupied)
            gap = std::min(gap, ((c - cell).cwiseAbs().array() - 1.0).cwiseMax(0.0).matrix().norm() * res);
        // anywhere inside the voxel, not only at its centre
        const Vec3 q =
            origin +
            (cell.array() + Eigen::Array3d(rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1))).matrix() * res;
        ASSERT_NEAR(cloud.clearanceBound(q), gap, 1e-5) << q.transpose();
        compared += gap > 0.0;
    }
    EXPECT_GT(compared, 500);
}
