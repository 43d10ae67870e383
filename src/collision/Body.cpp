#include "flatlattice/collision/Body.h"

#include "flatlattice/core/Flatness.h"

#include "collision/NearTest.h"
#include "collision/ShapeDistance.h"
#include "core/Validate.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace flatlattice
{
    double distanceToEllipse(double e0, double e1, double y0, double y1)
    {
        if (e0 < e1)
        {
            std::swap(e0, e1);
            std::swap(y0, y1);
        }
        const double z0 = y0 / e0;
        const double z1 = y1 / e1;
        const double g = z0 * z0 + z1 * z1 - 1.0;
        if (g <= 0.0)
            return 0.0;  // inside or on the ellipse
        if (y1 > 0.0)
        {
            if (y0 > 0.0)
            {
                const double r0 = (e0 / e1) * (e0 / e1);
                const double s = detail::shapeEllipseRoot(r0, z0, z1, g);
                const double x0 = r0 * y0 / (s + r0);
                const double x1 = y1 / (s + 1.0);
                return std::sqrt((x0 - y0) * (x0 - y0) + (x1 - y1) * (x1 - y1));
            }
            return std::abs(y1 - e1);
        }
        const double numer0 = e0 * y0;
        const double denom0 = e0 * e0 - e1 * e1;
        if (numer0 < denom0)
        {
            const double xde0 = numer0 / denom0;
            return std::hypot(e0 * xde0 - y0, e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0)));
        }
        return std::abs(y0 - e0);
    }

    EllipsoidBody::EllipsoidBody(double radius, double halfHeight)
      : r_(detail::requirePositive("body radius r", radius))
      , h_(detail::requirePositive("body half height h", halfHeight))
    {
    }

    Vec3 EllipsoidBody::halfExtents(const Vec3 &z) const
    {
        Vec3 e;
        for (int i = 0; i < 3; ++i)
            e[i] = std::sqrt(std::max(0.0, r_ * r_ * (1.0 - z[i] * z[i]) + h_ * h_ * z[i] * z[i]));
        return e;
    }

    bool EllipsoidBody::contains(const BodyPose &pose, const Vec3 &q) const
    {
        const Vec3 d = q - pose.position;
        const double axial = d.dot(pose.zAxis);
        const double radial2 = std::max(0.0, d.squaredNorm() - axial * axial);
        return radial2 / (r_ * r_) + axial * axial / (h_ * h_) <= 1.0;
    }

    double EllipsoidBody::distance(const BodyPose &pose, const Vec3 &q) const
    {
        const Vec3 d = q - pose.position;
        const double axial = d.dot(pose.zAxis);
        const double radial = std::sqrt(std::max(0.0, d.squaredNorm() - axial * axial));
        // The body is a solid of revolution about z_B: the nearest point lies in the plane that
        // holds the axis and q, so the distance is the 2-D one to the ellipse of semi-axes r, h.
        return distanceToEllipse(r_, h_, radial, std::abs(axial));
    }

    bool EllipsoidBody::near(const BodyPose &pose, const Vec3 &q, double margin) const
    {
        return NearTest(*this, pose, margin)(q);
    }

    NearTest::NearTest(const EllipsoidBody &body, const BodyPose &pose, double margin)
      : body_(body), pose_(pose), margin_(margin)
    {
        const double far = body.reach() + margin;
        far2_ = far * far;
        const double rg = body.radius() + margin, hg = body.halfHeight() + margin;
        grownR2_ = 1.0 / (rg * rg);
        grownH2_ = 1.0 / (hg * hg);
        r2_ = 1.0 / (body.radius() * body.radius());
        h2_ = 1.0 / (body.halfHeight() * body.halfHeight());
        const double scale = 1.0 + margin / body.minSemiAxis();
        scale2_ = scale * scale;
    }

    BodyPose EllipsoidBody::pose(const Vec3 &position, const Vec3 &acceleration, bool hasAcceleration)
    {
        BodyPose pose;
        pose.position = position;
        pose.zAxis = hasAcceleration ? Flatness::thrustDirection(acceleration) : Vec3::UnitZ();
        return pose;
    }
}  // namespace flatlattice
