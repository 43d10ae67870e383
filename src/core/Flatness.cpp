#include "flatlattice/core/Flatness.h"

#include "core/Validate.h"

#include <cmath>

namespace flatlattice
{
    namespace
    {
        /// Below this |z_B x x_C| the heading vector x_C is (nearly) parallel to z_B.
        constexpr double kParallelTolerance = 1e-9;

        struct Frame
        {
            Vec3 n;    // a + g e3
            double f;  // |n|
            Vec3 z, m, y, x;
            double mNorm;
            bool freeFall;
            bool useYc;  // heading built from y_C instead of x_C
        };

        Frame frame(const Vec3 &a, double yaw)
        {
            Frame F;
            F.n = a + Vec3(0.0, 0.0, kGravity);
            F.f = F.n.norm();
            F.freeFall = F.f < Flatness::kFreeFallThrust;
            F.z = F.freeFall ? Vec3::UnitZ() : Vec3(F.n / F.f);
            const Vec3 xc(std::cos(yaw), std::sin(yaw), 0.0);
            F.m = F.z.cross(xc);
            F.mNorm = F.m.norm();
            F.useYc = F.mNorm < kParallelTolerance;
            if (F.useYc)
            {
                const Vec3 yc(-std::sin(yaw), std::cos(yaw), 0.0);
                // x_B = y_C x z_B, y_B = z_B x x_B
                Vec3 xb = yc.cross(F.z);
                F.x = xb.normalized();
                F.y = F.z.cross(F.x);
            }
            else
            {
                F.y = F.m / F.mNorm;
                F.x = F.y.cross(F.z);
            }
            return F;
        }
    }  // namespace

    Vec3 Flatness::thrustDirection(const Vec3 &a)
    {
        detail::requireFiniteVector("acceleration", a);
        // the z of frame(a, yaw), without the heading (hot in collision checking)
        const Vec3 n = a + Vec3(0.0, 0.0, kGravity);
        const double f = n.norm();
        return f < kFreeFallThrust ? Vec3(Vec3::UnitZ()) : Vec3(n / f);
    }

    Eigen::Matrix3d Flatness::rotation(const Vec3 &a, double yaw)
    {
        detail::requireFiniteVector("acceleration", a);
        detail::requireFinite("yaw", yaw);
        const Frame F = frame(a, yaw);
        Eigen::Matrix3d R;
        R.col(0) = F.x;
        R.col(1) = F.y;
        R.col(2) = F.z;
        return R;
    }

    double Flatness::tilt(const Vec3 &a)
    {
        const Vec3 z = thrustDirection(a);
        // atan2 of the horizontal and vertical parts: accurate near 0 where acos is not.
        return std::atan2(z.head<2>().norm(), z.z());
    }

    Eigen::Matrix3d Flatness::rotationRate(const Vec3 &a, const Vec3 &jerk, double yaw, double yawRate)
    {
        detail::requireFiniteVector("acceleration", a);
        detail::requireFiniteVector("jerk", jerk);
        detail::requireFinite("yaw", yaw);
        detail::requireFinite("yaw rate", yawRate);
        const Frame F = frame(a, yaw);
        Vec3 dz = Vec3::Zero();
        if (!F.freeFall)
            dz = (jerk - F.z * F.z.dot(jerk)) / F.f;
        Vec3 dx, dy;
        if (F.useYc)
        {
            const Vec3 yc(-std::sin(yaw), std::cos(yaw), 0.0);
            const Vec3 dyc(-std::cos(yaw) * yawRate, -std::sin(yaw) * yawRate, 0.0);
            const Vec3 xb = yc.cross(F.z);
            const double nb = xb.norm();
            const Vec3 dxb = dyc.cross(F.z) + yc.cross(dz);
            dx = (dxb - F.x * F.x.dot(dxb)) / nb;
            dy = dz.cross(F.x) + F.z.cross(dx);
        }
        else
        {
            const Vec3 xc(std::cos(yaw), std::sin(yaw), 0.0);
            const Vec3 dxc(-std::sin(yaw) * yawRate, std::cos(yaw) * yawRate, 0.0);
            const Vec3 dm = dz.cross(xc) + F.z.cross(dxc);
            dy = (dm - F.y * F.y.dot(dm)) / F.mNorm;
            dx = dy.cross(F.z) + F.y.cross(dz);
        }
        Eigen::Matrix3d dR;
        dR.col(0) = dx;
        dR.col(1) = dy;
        dR.col(2) = dz;
        return dR;
    }

    Attitude Flatness::attitude(const Vec3 &a, const Vec3 &jerk, double yaw, double yawRate)
    {
        Attitude att;
        att.R = rotation(a, yaw);
        att.thrust = (a + Vec3(0.0, 0.0, kGravity)).norm();
        const Eigen::Matrix3d &R = att.R;
        // Z-X-Y Euler angles R = Rz(yaw) Rx(roll) Ry(pitch), the convention in which the heading
        // construction above keeps yaw equal to psi (Mellinger and Kumar 2011).
        att.roll = std::asin(std::max(-1.0, std::min(1.0, R(2, 1))));
        att.pitch = std::atan2(-R(2, 0), R(2, 2));
        att.yaw = std::atan2(-R(0, 1), R(1, 1));
        const Eigen::Matrix3d W = R.transpose() * rotationRate(a, jerk, yaw, yawRate);
        // W is skew-symmetric up to rounding; take its antisymmetric part's vee.
        att.bodyRates = Vec3(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
        att.tilt = tilt(a);
        return att;
    }
}  // namespace flatlattice
