/// @file NearTest.h
/// @brief Internal: EllipsoidBody::near for many points against one body, pose and margin.
#pragma once

#include "flatlattice/collision/Body.h"

#include <algorithm>
#include <cmath>

namespace flatlattice
{
    /// @brief EllipsoidBody::near for many points against one body, pose and margin, with the
    /// constants of the test computed once (the hot loop of point-cloud checks).
    class NearTest
    {
    public:
        NearTest(const EllipsoidBody &body, const BodyPose &pose, double margin);
        /// The same answer as body.near(pose, q, margin).
        bool operator()(const Vec3 &q) const;

    private:
        const EllipsoidBody &body_;
        const BodyPose &pose_;
        double margin_, far2_, grownR2_, grownH2_, r2_, h2_, scale2_;
    };

    // inline: the innermost loop of the point-cloud checks calls it for every candidate point
    inline bool NearTest::operator()(const Vec3 &q) const
    {
        const Vec3 d = q - pose_.position;
        const double dist2 = d.squaredNorm();
        if (dist2 > far2_)
            return false;
        const double axial = d.dot(pose_.zAxis);
        const double axial2 = axial * axial;
        const double radial2 = std::max(0.0, dist2 - axial2);
        // Between the ellipsoid with semi-axes grown by the margin (inside E + B(margin): its support
        // function is at most E's plus the margin) and E scaled by 1 + margin / min(r, h) (which
        // holds E + B(margin), as B(margin) lies in (margin / min(r, h)) E), only the exact distance
        // decides.
        if (radial2 * grownR2_ + axial2 * grownH2_ <= 1.0)
            return true;
        if (margin_ == 0.0)
            return false;
        if (radial2 * r2_ + axial2 * h2_ > scale2_)
            return false;
        return distanceToEllipse(body_.radius(), body_.halfHeight(), std::sqrt(radial2), std::abs(axial)) <= margin_;
    }
}  // namespace flatlattice
