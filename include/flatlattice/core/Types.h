/// @file Types.h
/// @brief Value types shared by the whole library: flat-output states and their constants.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>

namespace flatlattice
{
    /// A vector in the world frame. Planar (2-D) problems use x and y and keep z at zero.
    using Vec3 = Eigen::Vector3d;

    /// The highest control order: 1 velocity, 2 acceleration, 3 jerk, 4 snap.
    constexpr unsigned int kMaxOrder = 4;

    /// Standard gravity (m/s^2) used by the attitude of the flat outputs.
    constexpr double kGravity = 9.81;

    /// @brief Position and its derivatives at one instant, and the yaw (the flat outputs).
    ///
    /// `d[m]` is the m-th derivative of position: d[0] position, d[1] velocity, d[2] acceleration,
    /// d[3] jerk. A state of control order k uses d[0..k-1]; the higher entries are zero.
    /// Planar problems keep every z component zero. `yaw` is the heading (rad, about the world z
    /// axis, not wrapped): planned with yaw-rate inputs when the problem plans yaw, 0 otherwise.
    struct FlatState
    {
        std::array<Vec3, kMaxOrder> d{{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()}};
        double yaw = 0.0;

        const Vec3 &p() const { return d[0]; }
        const Vec3 &v() const { return d[1]; }
        const Vec3 &a() const { return d[2]; }
        const Vec3 &j() const { return d[3]; }
        Vec3 &p() { return d[0]; }
        Vec3 &v() { return d[1]; }
        Vec3 &a() { return d[2]; }
        Vec3 &j() { return d[3]; }

        /// Exact equality of the first `order` derivatives and of the yaw (no tolerance).
        bool equalTo(const FlatState &other, unsigned int order) const
        {
            if (yaw != other.yaw)
                return false;
            for (unsigned int m = 0; m < order && m < kMaxOrder; ++m)
                if (d[m] != other.d[m])
                    return false;
            return true;
        }
    };

    /// The angle in [-pi, pi] equal to `angle` modulo 2 pi (for yaw differences and OMPL states).
    inline double wrapAngle(double angle)
    {
        constexpr double kPi = 3.14159265358979323846;
        return angle >= -kPi && angle <= kPi ? angle : std::remainder(angle, 2.0 * kPi);  // in [-pi, pi]
    }

    /// How a dynamic limit bounds a vector: each axis separately (the paper) or its length.
    enum class LimitNorm
    {
        Infinity,  ///< |x_i| <= limit for every axis (L-infinity; as in Liu et al.)
        Euclidean  ///< |x|_2 <= limit
    };

    /// Dynamic limits, the bounds of the derivatives that a state of the space holds.
    struct FlatLimits
    {
        double velocity = 2.0;      ///< m/s; moderate indoor flight (the authors' skir demo uses 2)
        double acceleration = 2.0;  ///< m/s^2
        double jerk = 10.0;         ///< m/s^3
        /// How the limits bound velocity, acceleration and jerk: their length (Euclidean, the
        /// default: a speed limit of 3 m/s is 3 m/s in any direction) or each axis
        /// (LimitNorm::Infinity, the authors' setting: 3 m/s per axis is 5.2 m/s diagonally).
        LimitNorm norm = LimitNorm::Euclidean;
    };
}  // namespace flatlattice
