/// @file Body.h
/// @brief The vehicle's collision body: an ellipsoid whose attitude follows the thrust direction
/// (Liu et al., RA-L 2018, section IV), or a sphere, the baseline that cannot tilt.
#pragma once

#include "flatlattice/core/Types.h"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace flatlattice
{
    /// @brief Where the body is: the centre and the body z axis (thrust direction z_B, unit length).
    ///
    /// The body is symmetric about z_B (semi-axes r, r, h), so the set it occupies does not depend
    /// on yaw, and the pose needs only z_B (Flatness::thrustDirection of the acceleration).
    struct BodyPose
    {
        Vec3 position = Vec3::Zero();
        Vec3 zAxis = Vec3::UnitZ();
    };

    /// @brief The ellipsoid E = { p + R diag(r, r, h) x : |x| <= 1 } with R's third column z_B.
    ///
    /// A value type; every query is const and thread-safe.
    class EllipsoidBody
    {
    public:
        /// @param radius     semi-axis r along body x and y, metres, finite and > 0
        /// @param halfHeight semi-axis h along body z, metres, finite and > 0
        /// @throws std::invalid_argument naming the offending semi-axis
        EllipsoidBody(double radius, double halfHeight);

        double radius() const { return r_; }
        double halfHeight() const { return h_; }
        /// Largest distance from the centre to a point of the body, max(r, h).
        double reach() const { return r_ > h_ ? r_ : h_; }
        /// Smallest semi-axis, min(r, h).
        double minSemiAxis() const { return r_ < h_ ? r_ : h_; }
        bool isSphere() const { return r_ == h_; }

        /// Half extents of the body's axis-aligned bounding box at an attitude (z_B unit):
        /// sqrt(r^2 (1 - z_i^2) + h^2 z_i^2) per axis.
        Vec3 halfExtents(const Vec3 &zAxis) const;
        /// True when q lies in the closed body at the pose.
        bool contains(const BodyPose &pose, const Vec3 &q) const;
        /// Euclidean distance from q to the body at the pose (0 inside), exact to rounding.
        double distance(const BodyPose &pose, const Vec3 &q) const;
        /// True when q lies within `margin` (>= 0) of the body: contains() for margin 0.
        bool near(const BodyPose &pose, const Vec3 &q, double margin) const;

        /// The pose of a state: position, and z_B from the acceleration (hover, z_B = e3, when
        /// hasAcceleration is false, e.g. a state of order below 3).
        static BodyPose pose(const Vec3 &position, const Vec3 &acceleration, bool hasAcceleration = true);

    private:
        double r_, h_;
    };

    /// @brief The sphere of the given radius: the body model that the ellipsoid improves on.
    class SphereBody : public EllipsoidBody
    {
    public:
        explicit SphereBody(double radius) : EllipsoidBody(radius, radius) {}
    };

    /// @brief One part of a compound body: an ellipsoid (or sphere) with its axis along body z,
    /// centred at `offset` in the body frame (metres).
    struct BodyPart
    {
        EllipsoidBody shape;
        Vec3 offset = Vec3::Zero();
    };

    /// @brief A body of several parts fixed in the body frame R = [x_B y_B z_B] = Flatness::rotation(a,
    /// yaw) (z_B the thrust direction, x_B from the yaw): part i occupies
    /// { p + R (o_i + diag(r_i, r_i, h_i) x) : |x| <= 1 }, so its offset turns with the attitude. A
    /// quadrotor frame is four arm ellipsoids around a central sphere.
    ///
    /// One ellipsoid at the centre is the body of Liu et al. (EllipsoidBody converts to it); its set
    /// depends on z_B alone. A value type; every query is const and thread-safe.
    class CompoundBody
    {
    public:
        /// @throws std::invalid_argument for no parts, or an offset that is not finite (naming the part)
        explicit CompoundBody(std::vector<BodyPart> parts);
        /// One ellipsoid at the centre (implicit: every body that takes a compound takes an ellipsoid).
        CompoundBody(const EllipsoidBody &body);  // NOLINT(google-explicit-constructor)

        const std::vector<BodyPart> &parts() const { return parts_; }
        /// True for one part centred at the body's centre: the ellipsoid of Liu et al.
        bool isSingleEllipsoid() const { return single_; }
        /// Largest distance from the centre to a point of the body: max_i |o_i| + reach_i.
        double reach() const { return reach_; }
        /// Radius of the largest ball about the centre that lies in a part centred there (the
        /// smallest semi-axis of such a part), 0 when no part is centred there.
        double centralRadius() const { return centralRadius_; }
        /// The smallest semi-axis of any part.
        double minSemiAxis() const { return minSemiAxis_; }

        /// The pose of part i when the body is at `position` with rotation R.
        BodyPose partPose(std::size_t i, const Vec3 &position, const Eigen::Matrix3d &R) const
        {
            return {position + R * parts_[i].offset, R.col(2)};
        }
        /// True when q lies in the closed body at the position and rotation.
        bool contains(const Vec3 &position, const Eigen::Matrix3d &R, const Vec3 &q) const;

        /// A bound on the speed of every point of the body (on how fast the set it occupies moves)
        /// when its centre moves at most `speed`, z_B turns at most `zRate` rad/s, the yaw turns at
        /// most |yawRate| rad/s and the tilt stays at most `maxTilt` rad: a part centred on the
        /// body z axis moves at most speed + zRate (|o_z| + reach_i); another one at most
        /// speed + W |o_i| + zRate reach_i, the body's whole rate of turn being bounded by
        /// W = sqrt(zRate^2 + (zRate + |yawRate|)^2 / cos^2 tilt) (the frame turns about z_B at most
        /// zRate / cos(tilt) as z_B turns and |yawRate| / cos(tilt) as the yaw does; doc/collision.md).
        /// +infinity when an off-axis part meets a tilt of 90 degrees while the frame turns.
        /// `maxTilt` matters for off-axis parts only.
        double pointSpeedBound(double speed, double zRate, double maxTilt, double yawRate = 0.0) const;
        /// True when a part lies off the body z axis (its set then depends on the whole attitude).
        bool hasOffAxisParts() const { return offAxis_; }

        /// The body's rotation at an acceleration and yaw, or the yaw's rotation about the world z
        /// axis at hover (hasAcceleration false: a state of order below 3, or a velocity primitive).
        static Eigen::Matrix3d rotation(const Vec3 &acceleration, bool hasAcceleration = true, double yaw = 0.0);

    private:
        std::vector<BodyPart> parts_;
        bool single_ = false, offAxis_ = false;
        double reach_ = 0.0, centralRadius_ = 0.0, minSemiAxis_ = 0.0;
    };

    /// Distance from the point (x, y), x, y >= 0, to the ellipse x^2/e0^2 + y^2/e1^2 = 1 (any order
    /// of e0, e1 > 0); 0 inside. The root of Eberly's equation ("Distance from a point to an
    /// ellipse"), by safeguarded Newton steps, to within a few units in the last place.
    double distanceToEllipse(double e0, double e1, double x, double y);
}  // namespace flatlattice
