#include "flatlattice/core/Flatness.h"
#include "flatlattice/core/Primitive.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>

using flatlattice::Flatness;
using flatlattice::kGravity;
using flatlattice::Vec3;

TEST(Flatness, HoverIsTheIdentity)
{
    const auto att = Flatness::attitude(Vec3::Zero(), Vec3::Zero());
    EXPECT_TRUE(att.R.isApprox(Eigen::Matrix3d::Identity(), 1e-15));
    EXPECT_DOUBLE_EQ(att.thrust, kGravity);
    EXPECT_DOUBLE_EQ(att.tilt, 0.0);
    EXPECT_EQ(att.bodyRates, Vec3::Zero());
}

TEST(Flatness, RotationIsProperAndFollowsThrustAndYaw)
{
    flatlattice::test::Random rng;
    for (int trial = 0; trial < 2000; ++trial)
    {
        const Vec3 a = rng.vector(8.0, 3);
        const double yaw = rng.uniform(-3.0, 3.0);
        const Eigen::Matrix3d R = Flatness::rotation(a, yaw);
        EXPECT_TRUE((R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
        EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
        const Vec3 n = a + Vec3(0, 0, kGravity);
        EXPECT_LT((R.col(2) - n.normalized()).norm(), 1e-12);
        // tilt = atan(|a_xy| / (a_z + g)) while the thrust points up
        EXPECT_NEAR(Flatness::tilt(a), std::atan(a.head<2>().norm() / (a.z() + kGravity)), 1e-12);
        const auto att = Flatness::attitude(a, Vec3::Zero(), yaw);
        EXPECT_NEAR(att.yaw, yaw, 1e-12);
        EXPECT_NEAR(att.thrust, n.norm(), 1e-12);
        // Z-X-Y Euler angles rebuild R
        const Eigen::Matrix3d E =
            (Eigen::AngleAxisd(att.yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(att.roll, Vec3::UnitX()) *
             Eigen::AngleAxisd(att.pitch, Vec3::UnitY()))
                .toRotationMatrix();
        EXPECT_TRUE(E.isApprox(R, 1e-10));
    }
}

TEST(Flatness, PureRollForLateralAcceleration)
{
    // accelerating along -y rolls the vehicle about x by atan(|a_y| / g)
    const auto att = Flatness::attitude(Vec3(0.0, -kGravity, 0.0), Vec3::Zero());
    EXPECT_NEAR(att.roll, M_PI / 4.0, 1e-12);
    EXPECT_NEAR(att.pitch, 0.0, 1e-12);
}

// Oracle: finite differences of R along jerk-control primitives with a yaw ramp.
TEST(Flatness, BodyRatesMatchFiniteDifferences)
{
    flatlattice::test::Random rng;
    for (int trial = 0; trial < 500; ++trial)
    {
        const flatlattice::Primitive p(rng.state(3, 3, 3.0), rng.vector(10.0, 3), 1.0, 3, 3);
        const double yaw0 = rng.uniform(-3.0, 3.0), yawRate = rng.uniform(-2.0, 2.0);
        const double t = rng.uniform(0.1, 0.9), h = 1e-6;
        auto R = [&](double s) { return Flatness::rotation(p.derivative(2, s), yaw0 + yawRate * s); };
        const Eigen::Matrix3d dR = (R(t + h) - R(t - h)) / (2.0 * h);
        const Eigen::Matrix3d Rt = R(t);
        const Eigen::Matrix3d W = Rt.transpose() * dR;
        const Vec3 fd(W(2, 1), W(0, 2), W(1, 0));
        const auto att = Flatness::attitude(p.derivative(2, t), p.derivative(3, t), yaw0 + yawRate * t, yawRate);
        EXPECT_LT((att.bodyRates - fd).norm(), 1e-6 * (1.0 + fd.norm())) << "trial " << trial;
        const Eigen::Matrix3d exact =
            Flatness::rotationRate(p.derivative(2, t), p.derivative(3, t), yaw0 + yawRate * t, yawRate);
        EXPECT_LT((exact - dR).norm(), 1e-6 * (1.0 + dR.norm()));
    }
}

TEST(Flatness, DegenerateCasesStayFinite)
{
    const auto freeFall = Flatness::attitude(Vec3(0, 0, -kGravity), Vec3(1, 2, 3));
    EXPECT_TRUE(freeFall.R.isApprox(Eigen::Matrix3d::Identity()));
    EXPECT_TRUE(freeFall.bodyRates.allFinite());
    // thrust along the heading (pitch 90 degrees)
    const auto sideways = Flatness::attitude(Vec3(5.0, 0, -kGravity), Vec3(0, 1, 0));
    EXPECT_TRUE(sideways.R.allFinite());
    EXPECT_NEAR(sideways.R.determinant(), 1.0, 1e-12);
    EXPECT_THROW(Flatness::rotation(Vec3(std::nan(""), 0, 0)), std::invalid_argument);
}

// Oracle in closed form (Mellinger and Kumar 2011): the thrust direction turns at
// h = (j - (j . z_B) z_B) / f = q x_B - p y_B, so the roll and pitch rates are p = -h . y_B and
// q = h . x_B, whatever the yaw and its rate.
TEST(Flatness, RollAndPitchRatesAreTheThrustDirectionsRate)
{
    flatlattice::test::Random rng;
    for (int trial = 0; trial < 2000; ++trial)
    {
        const Vec3 a = rng.vector(8.0, 3), j = rng.vector(60.0, 3);
        const double yaw = rng.uniform(-3.0, 3.0), yawRate = trial % 2 ? rng.uniform(-2.0, 2.0) : 0.0;
        const auto att = Flatness::attitude(a, j, yaw, yawRate);
        const Vec3 z = att.R.col(2);
        const Vec3 h = (j - z * z.dot(j)) / att.thrust;
        EXPECT_NEAR(att.bodyRates.x(), -h.dot(att.R.col(1)), 1e-12 * (1.0 + h.norm())) << "trial " << trial;
        EXPECT_NEAR(att.bodyRates.y(), h.dot(att.R.col(0)), 1e-12 * (1.0 + h.norm())) << "trial " << trial;
    }
}
