/// @file Body.h
/// @brief The vehicle's collision body: an ellipsoid whose attitude follows the thrust direction
/// (Liu et al., RA-L 2018, section IV), or a sphere, the baseline that cannot tilt.
#pragma once

#include "flatlattice/core/Types.h"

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

    /// Distance from the point (x, y), x, y >= 0, to the ellipse x^2/e0^2 + y^2/e1^2 = 1 (any order
    /// of e0, e1 > 0); 0 inside. Robust bisection (Eberly, "Distance from a point to an ellipse").
    double distanceToEllipse(double e0, double e1, double x, double y);
}  // namespace flatlattice
