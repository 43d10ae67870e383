#include "flatlattice/collision/Body.h"

#include <Eigen/Geometry>

#include "flatlattice/core/Flatness.h"

#include "collision/NearTest.h"
#include "collision/ShapeDistance.h"
#include "core/Validate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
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

    CompoundBody::CompoundBody(const EllipsoidBody &body) : CompoundBody(std::vector<BodyPart>{BodyPart{body}}) {}

    CompoundBody::CompoundBody(std::vector<BodyPart> parts) : parts_(std::move(parts))
    {
        if (parts_.empty())
            throw std::invalid_argument("flatlattice: a compound body needs at least one part (got none)");
        minSemiAxis_ = parts_[0].shape.minSemiAxis();
        for (std::size_t i = 0; i < parts_.size(); ++i)
        {
            const BodyPart &part = parts_[i];
            detail::requireFiniteVector("body part " + std::to_string(i) + " offset", part.offset);
            reach_ = std::max(reach_, part.offset.norm() + part.shape.reach());
            minSemiAxis_ = std::min(minSemiAxis_, part.shape.minSemiAxis());
            if (part.offset.isZero(0.0))
                centralRadius_ = std::max(centralRadius_, part.shape.minSemiAxis());
            offAxis_ = offAxis_ || part.offset.x() != 0.0 || part.offset.y() != 0.0;
        }
        single_ = parts_.size() == 1 && parts_[0].offset.isZero(0.0);
    }

    bool CompoundBody::contains(const Vec3 &position, const Eigen::Matrix3d &R, const Vec3 &q) const
    {
        for (std::size_t i = 0; i < parts_.size(); ++i)
            if (parts_[i].shape.contains(partPose(i, position, R), q))
                return true;
        return false;
    }

    namespace
    {
        /// cos(tilt) at or below this is a tilt of 90 degrees (cos(pi/2) rounds to 6e-17).
        constexpr double kLevelCosine = 1e-12;
    }  // namespace

    double CompoundBody::pointSpeedBound(double speed, double zRate, double maxTilt, double yawRate) const
    {
        yawRate = std::abs(yawRate);
        if (zRate == 0.0 && (yawRate == 0.0 || !offAxis_))
            return speed;  // the parts' sets do not move but with the centre (a turn about z_B moves
                           // only the parts off the body z axis)
        // The frame turns about z_B at |x_B . (dz_B/dt x x_C)| / |z_B x x_C| <= zRate / cos(tilt),
        // since |z_B . x_C| <= sin(tilt), and with z_B fixed at |dpsi/dt| (z_B . e3) / |z_B x x_C|^2
        // <= |dpsi/dt| / cos(tilt) when the yaw turns; about the axes normal to z_B at |dz_B/dt|.
        const double c = std::cos(maxTilt);
        double turn = zRate;
        if (offAxis_)
        {
            const double about = zRate + yawRate;
            turn = c > kLevelCosine ? std::sqrt(zRate * zRate + about * about / (c * c))
                                    : std::numeric_limits<double>::infinity();
        }
        double bound = speed;
        for (const BodyPart &part : parts_)
        {
            const bool onAxis = part.offset.x() == 0.0 && part.offset.y() == 0.0;
            const double centre = onAxis ? zRate * std::abs(part.offset.z()) : turn * part.offset.norm();
            bound = std::max(bound, speed + centre + zRate * part.shape.reach());
        }
        return bound;
    }

    Eigen::Matrix3d CompoundBody::rotation(const Vec3 &acceleration, bool hasAcceleration, double yaw)
    {
        if (hasAcceleration)
            return Flatness::rotation(acceleration, yaw);
        if (yaw == 0.0)
            return Eigen::Matrix3d::Identity();
        return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
    }

    BodyPose EllipsoidBody::pose(const Vec3 &position, const Vec3 &acceleration, bool hasAcceleration)
    {
        BodyPose pose;
        pose.position = position;
        pose.zAxis = hasAcceleration ? Flatness::thrustDirection(acceleration) : Vec3::UnitZ();
        return pose;
    }
}  // namespace flatlattice
