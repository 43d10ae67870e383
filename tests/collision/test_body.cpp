#include "flatlattice/collision/Body.h"
#include "flatlattice/core/Flatness.h"

#include "TestUtil.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using flatlattice::BodyPose;
using flatlattice::EllipsoidBody;
using flatlattice::SphereBody;
using flatlattice::Vec3;

namespace
{
    constexpr double kPi = 3.14159265358979323846;

    /// Distance to the ellipse by dense sampling of its boundary, then golden-section refinement
    /// of the best sample's neighbourhood (a numeric oracle independent of the bisection).
    double ellipseDistanceOracle(double e0, double e1, double x, double y)
    {
        if ((x / e0) * (x / e0) + (y / e1) * (y / e1) <= 1.0)
            return 0.0;
        const int n = 4000;
        auto dist = [&](double t) { return std::hypot(e0 * std::cos(t) - x, e1 * std::sin(t) - y); };
        int best = 0;
        for (int i = 1; i < n; ++i)
            if (dist(2 * kPi * i / n) < dist(2 * kPi * best / n))
                best = i;
        double a = 2 * kPi * (best - 1) / n, b = 2 * kPi * (best + 1) / n;
        const double g = (std::sqrt(5.0) - 1) / 2;
        for (int it = 0; it < 200; ++it)
        {
            const double c = b - g * (b - a), d = a + g * (b - a);
            if (dist(c) < dist(d))
                b = d;
            else
                a = c;
        }
        return dist(0.5 * (a + b));
    }

    Vec3 randomUnit(flatlattice::test::Random &rng)
    {
        Vec3 v;
        do
            v = rng.vector(1.0, 3);
        while (v.norm() < 1e-3 || v.norm() > 1.0);
        return v.normalized();
    }
}  // namespace

TEST(Body, EllipseDistanceMatchesNumericOracle)
{
    flatlattice::test::Random rng;
    for (int i = 0; i < 2000; ++i)
    {
        const double e0 = rng.uniform(0.05, 1.0), e1 = rng.uniform(0.05, 1.0);
        double x = std::abs(rng.uniform(-2, 2)), y = std::abs(rng.uniform(-2, 2));
        if (i % 10 == 0)
            y = 0.0;  // on the axes: the special branches
        if (i % 10 == 1)
            x = 0.0;
        const double d = flatlattice::distanceToEllipse(e0, e1, x, y);
        EXPECT_NEAR(d, ellipseDistanceOracle(e0, e1, x, y), 1e-9) << e0 << " " << e1 << " " << x << " " << y;
    }
}

TEST(Body, ContainsAndDistanceAgreeWithTheDefinition)
{
    // E = { p + R diag(r, r, h) x : |x| <= 1 } with R from the flatness map, any yaw.
    flatlattice::test::Random rng;
    for (int i = 0; i < 3000; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.05, 0.6), rng.uniform(0.05, 0.6));
        const Vec3 a = rng.vector(12.0, 3);
        const double yaw = rng.uniform(-kPi, kPi);
        const Eigen::Matrix3d R = flatlattice::Flatness::rotation(a, yaw);
        const BodyPose pose = EllipsoidBody::pose(rng.vector(3.0, 3), a);
        ASSERT_NEAR((R.col(2) - pose.zAxis).norm(), 0.0, 1e-12);
        const Vec3 q = pose.position + rng.vector(1.0, 3);
        const Vec3 local = R.transpose() * (q - pose.position);
        const Vec3 scaled(local.x() / body.radius(), local.y() / body.radius(), local.z() / body.halfHeight());
        const double level = scaled.squaredNorm();
        if (std::abs(level - 1.0) > 1e-9)
        {
            EXPECT_EQ(body.contains(pose, q), level < 1.0);
        }
        // Distance: the body-frame point reduces to (radial, axial) in the plane of the axis.
        const double d = body.distance(pose, q);
        const double oracle =
            ellipseDistanceOracle(body.radius(), body.halfHeight(), local.head<2>().norm(), std::abs(local.z()));
        EXPECT_NEAR(d, oracle, 1e-9);
        // near() is distance <= margin
        const double margin = rng.uniform(0.0, 0.3);
        if (std::abs(oracle - margin) > 1e-9)
        {
            EXPECT_EQ(body.near(pose, q, margin), oracle <= margin);
        }
    }
}

TEST(Body, DistanceIsAttainedBySurfacePoints)
{
    // A 3-D brute-force check that the reduction to 2-D is right: no surface point is closer than
    // distance(), and some sampled surface point is within the sampling spacing of it.
    flatlattice::test::Random rng;
    for (int i = 0; i < 50; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.5));
        const Vec3 a = rng.vector(10.0, 3);
        const Eigen::Matrix3d R = flatlattice::Flatness::rotation(a, 0.3);
        const BodyPose pose = EllipsoidBody::pose(Vec3::Zero(), a);
        const Vec3 q = randomUnit(rng) * rng.uniform(0.6, 2.0);
        const double d = body.distance(pose, q);
        double best = 1e9;
        const int n = 300;
        for (int u = 0; u <= n; ++u)
            for (int v = 0; v < 2 * n; ++v)
            {
                const double th = kPi * u / n, ph = kPi * v / n;
                const Vec3 x(body.radius() * std::sin(th) * std::cos(ph), body.radius() * std::sin(th) * std::sin(ph),
                             body.halfHeight() * std::cos(th));
                best = std::min(best, (R * x - q).norm());
            }
        EXPECT_LE(d, best + 1e-12);
        EXPECT_GE(d, best - 2 * kPi * body.reach() / n);
    }
}

TEST(Body, SphereIgnoresAttitudeAndPoseFollowsThrust)
{
    const SphereBody sphere(0.35);
    EXPECT_TRUE(sphere.isSphere());
    EXPECT_DOUBLE_EQ(sphere.reach(), 0.35);
    const BodyPose tilted = EllipsoidBody::pose(Vec3::Zero(), Vec3(9.81, 0, 0));
    EXPECT_NEAR(tilted.zAxis.x(), std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(sphere.distance(tilted, Vec3(1, 0, 0)), 0.65, 1e-12);
    const BodyPose hover = EllipsoidBody::pose(Vec3::Zero(), Vec3(9.81, 0, 0), false);
    EXPECT_EQ(hover.zAxis, Vec3::UnitZ());
    // a flat ellipsoid rolled 90 degrees is thin sideways
    const EllipsoidBody disc(0.35, 0.1);
    BodyPose side;
    side.zAxis = Vec3::UnitY();
    EXPECT_TRUE(disc.contains(side, Vec3(0, 0.09, 0)));
    EXPECT_FALSE(disc.contains(side, Vec3(0, 0.11, 0)));
    EXPECT_TRUE(disc.contains(side, Vec3(0, 0, 0.34)));
}

TEST(Body, RejectsBadSemiAxes)
{
    EXPECT_THROW(EllipsoidBody(0.0, 0.1), std::invalid_argument);
    EXPECT_THROW(EllipsoidBody(0.3, -0.1), std::invalid_argument);
    EXPECT_THROW(EllipsoidBody(std::nan(""), 0.1), std::invalid_argument);
    EXPECT_THROW(SphereBody{std::numeric_limits<double>::infinity()}, std::invalid_argument);
    try
    {
        EllipsoidBody(0.3, 0.0);
        FAIL();
    }
    catch (const std::invalid_argument &e)
    {
        EXPECT_NE(std::string(e.what()).find("half height"), std::string::npos) << e.what();
    }
}
