/// @file Flatness.h
/// @brief Attitude, thrust and body rates of a quadrotor from its flat outputs (position, yaw).
///
/// z_B = (a + g e3) / |a + g e3|; with yaw psi, x_C = (cos psi, sin psi, 0),
/// y_B = z_B x x_C / |z_B x x_C|, x_B = y_B x z_B, R = [x_B y_B z_B] (Mellinger and Kumar 2011;
/// Liu et al. RA-L 2018 eq. 3). All functions are pure and thread-safe.
#pragma once

#include "flatlattice/core/Types.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace flatlattice
{
    /// The attitude and its derivative at one instant.
    struct Attitude
    {
        Eigen::Matrix3d R;  ///< body-to-world rotation, columns x_B, y_B, z_B
        double thrust;      ///< collective thrust per unit mass |a + g e3| (m/s^2)
        double roll;        ///< Z-X-Y Euler angles of R (rad): R = Rz(yaw) Rx(roll) Ry(pitch)
        double pitch;
        double yaw;
        Vec3 bodyRates;  ///< angular velocity in the body frame (rad/s), from jerk and yaw rate
        double tilt;     ///< angle between z_B and the world's z axis (rad)
    };

    /// @brief Flat-output to attitude map.
    ///
    /// Degenerate cases, which no feasible trajectory with |a| < g meets: when |a + g e3| is below
    /// kFreeFallThrust the thrust direction is undefined and z_B = e3 is used with zero body rates
    /// from jerk; when z_B is parallel to x_C (pitch of 90 degrees) y_B is built from
    /// y_C = (-sin psi, cos psi, 0) instead.
    class Flatness
    {
    public:
        /// Below this collective thrust (m/s^2) the vehicle is treated as in free fall.
        static constexpr double kFreeFallThrust = 1e-9;

        /// Thrust direction z_B = (a + g e3) / |a + g e3|.
        static Vec3 thrustDirection(const Vec3 &a);
        /// Rotation R = [x_B y_B z_B] from acceleration and yaw.
        static Eigen::Matrix3d rotation(const Vec3 &a, double yaw = 0.0);
        /// Tilt angle acos(z_B . e3), equal to atan(|a_xy| / (a_z + g)) when a_z + g > 0.
        static double tilt(const Vec3 &a);
        /// Everything at once; jerk and yawRate give the body rates (omega^ = R^T dR/dt, exact).
        static Attitude attitude(const Vec3 &a, const Vec3 &jerk, double yaw = 0.0, double yawRate = 0.0);
        /// dR/dt for the given acceleration, jerk, yaw and yaw rate (exact chain rule).
        static Eigen::Matrix3d rotationRate(const Vec3 &a, const Vec3 &jerk, double yaw, double yawRate);
    };
}  // namespace flatlattice
