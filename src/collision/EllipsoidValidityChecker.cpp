#include "flatlattice/collision/EllipsoidValidityChecker.h"

#include "flatlattice/core/Flatness.h"
#include "flatlattice/core/FlightLimits.h"
#include "flatlattice/ompl/FlatStateSpace.h"

#include "collision/SkipAhead.h"
#include "core/Roots.h"
#include "core/Validate.h"

#include <ompl/base/SpaceInformation.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <stdexcept>

namespace flatlattice
{
    namespace
    {
        /// Default certified margin as a fraction of the smallest semi-axis.
        constexpr double kDefaultMarginFraction = 0.25;
        /// Added to the exact largest tilt of a primitive for rounding (rad).
        constexpr double kTiltSlack = 1e-9;
        constexpr double kUnset = std::numeric_limits<double>::infinity();
        constexpr double kPi = 3.14159265358979323846;
    }  // namespace

    EllipsoidValidityChecker::EllipsoidValidityChecker(const ompl::base::SpaceInformationPtr &si,
                                                       const CompoundBody &body, ObstaclesPtr obstacles,
                                                       const EllipsoidCheckSettings &settings)
      : ompl::base::StateValidityChecker(si)
      , shape_(body)
      , body_(body.parts().front().shape)
      , obstacles_(std::move(obstacles))
      , settings_(settings)
    {
        if (!obstacles_)
            throw std::invalid_argument("flatlattice: EllipsoidValidityChecker needs obstacles (got null)");
        if (settings.samples == 1)
            throw std::invalid_argument("flatlattice: EllipsoidCheckSettings::samples must be 0 or >= 2 (got 1)");
        detail::requireNonNegative("EllipsoidCheckSettings::certifiedMargin", settings.certifiedMargin);
        detail::requireFinite("EllipsoidCheckSettings::planeHeight", settings.planeHeight);
        if (settings.maxSamples < 2)
            throw std::invalid_argument("flatlattice: EllipsoidCheckSettings::maxSamples must be >= 2");
        const auto *space = si->getStateSpace().get();
        if (flatDimensionOf(space) == 0)
            throw std::invalid_argument(
                "flatlattice: EllipsoidValidityChecker needs a FlatStateSpace or a 2-D/3-D "
                "RealVectorStateSpace (got '" +
                space->getName() + "')");
        const auto *flat = dynamic_cast<const FlatStateSpace *>(space);
        order_ = flat != nullptr ? flat->getOrder() : 1;
        detail::requireNonNegative("EllipsoidCheckSettings::thrustMin", settings.thrustMin);
        if (std::isnan(settings.thrustMax) || settings.thrustMax <= 0.0)
            detail::fail("EllipsoidCheckSettings::thrustMax", "> 0 (infinity: unset)", settings.thrustMax);
        if (settings.thrustMin > settings.thrustMax)
            detail::fail("EllipsoidCheckSettings::thrustMin", "at most thrustMax", settings.thrustMin);
        if (!(settings.tiltMaxDeg > 0.0 && (settings.tiltMaxDeg <= 180.0 || std::isinf(settings.tiltMaxDeg))))
            detail::fail("EllipsoidCheckSettings::tiltMaxDeg", "in (0, 180] (infinity: unset)", settings.tiltMaxDeg);
        flightLimited_ =
            order_ >= 3 && (settings.thrustMin > 0.0 || settings.thrustMax < kUnset || settings.tiltMaxDeg < kUnset);
        tiltMax_ = settings.tiltMaxDeg * kPi / 180.0;
        if (!(settings.headingHalfAngleDeg > 0.0 &&
              (settings.headingHalfAngleDeg <= 180.0 || std::isinf(settings.headingHalfAngleDeg))))
            detail::fail("EllipsoidCheckSettings::headingHalfAngleDeg", "in (0, 180] (infinity: unset)",
                         settings.headingHalfAngleDeg);
        if (!(settings.headingMinSpeed >= 0.0) || !std::isfinite(settings.headingMinSpeed))
            detail::fail("EllipsoidCheckSettings::headingMinSpeed", "finite and >= 0", settings.headingMinSpeed);
        headingMax_ = flat != nullptr && flat->hasYaw() && order_ >= 2 ? settings.headingHalfAngleDeg * kPi / 180.0
                                                                       : std::numeric_limits<double>::infinity();
        margin_ =
            settings.certifiedMargin > 0.0 ? settings.certifiedMargin : kDefaultMarginFraction * shape_.minSemiAxis();
        specs_.clearanceComputationType = obstacles_->hasExactDistance()
                                              ? ompl::base::StateValidityCheckerSpecs::EXACT
                                              : ompl::base::StateValidityCheckerSpecs::BOUNDED_APPROXIMATE;
    }

    BodyPose EllipsoidValidityChecker::poseOf(const ompl::base::State *state) const
    {
        const auto *space = si_->getStateSpace().get();
        const FlatState s = readFlatState(space, state);
        Vec3 p = s.p();
        if (flatDimensionOf(space) == 2)
            p.z() = settings_.planeHeight;
        return EllipsoidBody::pose(p, s.a(), order_ >= 3);
    }

    BodyPose EllipsoidValidityChecker::poseAt(const Primitive &primitive, double t) const
    {
        Vec3 p = primitive.derivative(0, t);
        if (primitive.dim() == 2)
            p.z() = settings_.planeHeight;
        const bool tilted = primitive.order() >= 2;
        return EllipsoidBody::pose(p, tilted ? primitive.derivative(2, t) : Vec3::Zero(), tilted);
    }

    bool EllipsoidValidityChecker::blocksCentre(const Vec3 &centre, double radius) const
    {
        const double reach = shape_.centralRadius() - radius;
        if (freeSpaceScale() == 0.0 || !(reach > 0.0))
            return false;
        Vec3 c = centre;
        if (flatDimensionOf(si_->getStateSpace().get()) == 2)
            c.z() = settings_.planeHeight;
        return obstacles_->collides(EllipsoidBody(reach, reach), BodyPose{c, Vec3::UnitZ()});
    }

    bool EllipsoidValidityChecker::isValid(const ompl::base::State *state) const
    {
        if (!si_->satisfiesBounds(state))
            return false;
        const FlatState s = readFlatState(si_->getStateSpace().get(), state);
        for (const Vec3 &d : s.d)
            if (!d.allFinite())
                return false;
        if (!std::isfinite(s.yaw))
            return false;
        if (flightLimited_)
        {
            // as LatticePlanner's checks (FlightLimits.h), with their rounding slack
            const double f = (s.a() + Vec3(0.0, 0.0, kGravity)).norm();
            if (f < settings_.thrustMin * (1.0 - kFlightLimitSlack) ||
                f > settings_.thrustMax * (1.0 + kFlightLimitSlack))
                return false;
            if (Flatness::tilt(s.a()) > tiltMax_ * (1.0 + kFlightLimitSlack))
                return false;
        }
        if (headingMax_ < kUnset && std::hypot(s.v().x(), s.v().y()) > settings_.headingMinSpeed &&
            headingAngle(s.yaw, s.v()) > headingMax_ * (1.0 + kFlightLimitSlack))
            return false;
        const BodyPose pose = poseOf(state);
        return shape_.isSingleEllipsoid()
                   ? !obstacles_->collides(body_, pose)
                   : !partsTouch(pose.position, CompoundBody::rotation(s.a(), order_ >= 3, s.yaw), 0.0);
    }

    double EllipsoidValidityChecker::clearance(const ompl::base::State *state) const
    {
        const BodyPose pose = poseOf(state);
        if (shape_.isSingleEllipsoid())
            return obstacles_->distance(body_, pose);
        const FlatState s = readFlatState(si_->getStateSpace().get(), state);
        const Eigen::Matrix3d R = CompoundBody::rotation(s.a(), order_ >= 3, s.yaw);
        double least = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < shape_.parts().size(); ++i)
            least =
                std::min(least, obstacles_->distance(shape_.parts()[i].shape, shape_.partPose(i, pose.position, R)));
        return least;
    }

    bool EllipsoidValidityChecker::partsTouch(const Vec3 &position, const Eigen::Matrix3d &R, double margin) const
    {
        for (std::size_t i = 0; i < shape_.parts().size(); ++i)
            if (obstacles_->collides(shape_.parts()[i].shape, shape_.partPose(i, position, R), margin))
                return true;
        return false;
    }

    bool EllipsoidValidityChecker::touches(const Primitive &primitive, double t, const BodyPose &pose,
                                           double margin) const
    {
        if (shape_.isSingleEllipsoid())
            return obstacles_->collides(body_, pose, margin);
        const bool tilted = primitive.order() >= 2;
        return partsTouch(
            pose.position,
            CompoundBody::rotation(tilted ? primitive.derivative(2, t) : Vec3::Zero(), tilted, primitive.yaw(t)),
            margin);
    }

    double EllipsoidValidityChecker::attitudeRateBound(const Primitive &primitive)
    {
        if (primitive.order() < 3)
            return 0.0;
        // |dz_B/dt| = |(I - z z^T) j| / |a + g e3| <= |j| / |a + g e3|; min of |a + g e3|^2 over
        // [0, T] at the end points or a root of its derivative.
        // a(t) + g e3 = c0 + c1 t + c2 t^2 (order <= 4), so |a + g e3|^2 has degree <= 4
        const unsigned int deg = primitive.order() - 2;
        const Vec3 c0 = primitive.derivative(2, 0.0) + Vec3(0.0, 0.0, kGravity);
        const Vec3 c1 = primitive.derivative(3, 0.0);
        const Vec3 c2 = 0.5 * primitive.derivative(4, 0.0);
        const std::array<double, 5> thrust2{c0.dot(c0), 2.0 * c0.dot(c1), c1.dot(c1) + 2.0 * c0.dot(c2),
                                            2.0 * c1.dot(c2), c2.dot(c2)};
        const int d2 = static_cast<int>(2 * deg);
        auto value = [&](double t)
        {
            double v = 0.0;
            for (int i = d2; i >= 0; --i)
                v = v * t + thrust2[static_cast<std::size_t>(i)];
            return v;
        };
        std::array<double, 4> derivative{};
        for (int i = 1; i <= d2; ++i)
            derivative[static_cast<std::size_t>(i - 1)] = i * thrust2[static_cast<std::size_t>(i)];
        const double T = primitive.duration();
        double least = std::min(value(0.0), value(T));
        std::array<double, 6> roots;
        const std::size_t n = realRootsOf(derivative.data(), d2 - 1, 0.0, T, roots.data());
        for (std::size_t i = 0; i < n; ++i)
            least = std::min(least, value(roots[i]));
        const double minThrust = std::sqrt(std::max(0.0, least));
        if (minThrust <= Flatness::kFreeFallThrust)
            return std::numeric_limits<double>::infinity();
        return primitive.maxNorm(3) / minThrust;
    }

    EllipsoidValidityChecker::Sampling EllipsoidValidityChecker::sampling(const Primitive &primitive) const
    {
        Sampling out;
        const double T = primitive.duration();
        out.speed = primitive.order() == 1 ? primitive.input().norm() : primitive.maxNorm(1);
        const double rate = attitudeRateBound(primitive);
        // a bound on any body point's path length
        const double motion =
            shape_.isSingleEllipsoid()
                ? (out.speed + rate * body_.reach()) * T
                : shape_.pointSpeedBound(out.speed, rate,
                                         shape_.hasOffAxisParts() && (rate > 0.0 || primitive.yawRate() != 0.0)
                                             ? maxTilt(primitive) + kTiltSlack
                                             : 0.0,
                                         primitive.yawRate()) *
                      T;
        const unsigned int tooMany = settings_.maxSamples + 1;
        if (!std::isfinite(motion))
        {
            out.instants = tooMany;
            return out;
        }
        double intervals;
        if (settings_.mode == PrimitiveCheck::Sampled)
            intervals = settings_.samples >= 2 ? settings_.samples - 1.0
                                               : std::max(1.0, std::ceil(motion / shape_.minSemiAxis()));
        else
            intervals = std::max(1.0, std::ceil(motion / (2.0 * margin_)));
        if (intervals + 1.0 > settings_.maxSamples)
        {
            out.instants = tooMany;
            return out;
        }
        out.instants = static_cast<unsigned int>(intervals) + 1;
        out.delta = settings_.mode == PrimitiveCheck::Certified ? motion / (2.0 * intervals) : 0.0;
        return out;
    }

    void EllipsoidValidityChecker::samplingFor(const Primitive &primitive, unsigned int &instants, double &delta) const
    {
        const Sampling s = sampling(primitive);
        instants = s.instants;
        delta = s.delta;
    }

    bool EllipsoidValidityChecker::isPrimitiveValid(const Primitive &primitive) const
    {
        const Sampling sampled = sampling(primitive);
        if (sampled.instants > settings_.maxSamples)
        {
            if (unchecked_.fetch_add(1, std::memory_order_relaxed) == 0)
                OMPL_WARN(
                    "EllipsoidValidityChecker: a primitive needs more than %u instants (maxSamples) or passes "
                    "through free fall; such primitives are invalid",
                    settings_.maxSamples);
            return false;
        }
        const double delta = sampled.delta;
        const double T = primitive.duration();
        const unsigned int n = sampled.instants - 1;
        const double dt = T / n;
        const double step = sampled.speed * dt;  // the centre moves at most this far between instants
        const double reach = shape_.reach() + delta;
        // Once the walk cannot clear the rest of the primitive at once, its end is tried: a
        // primitive that ends in an obstacle (most of those a search tries next to one) then fails
        // in one query instead of a walk up to it. The verdict is the walk's either way.
        bool endTried = false;
        auto endCollides = [&]
        {
            endTried = true;
            const BodyPose pose = poseAt(primitive, T);
            return obstacles_->clearanceBound(pose.position) - reach <= 0.0 && touches(primitive, T, pose, delta);
        };
        for (unsigned int i = 0; i <= n;)
        {
            const BodyPose pose = poseAt(primitive, T * i / n);
            const double clear = obstacles_->clearanceBound(pose.position) - reach;
            if (clear > 0.0)
            {
                // The distance to the obstacles is 1-Lipschitz and the centre moves at most `step`
                // per instant, so every later instant j with (j - i) step < clear is free too (at
                // i = 0 with clear > speed T: the whole primitive at once).
                if (step <= 0.0)
                    break;
                i += detail::instantsToAdvance(clear, step, n);
                if (!endTried && i < n && endCollides())
                    return false;
                continue;
            }
            if (!endTried && i < n && endCollides())
                return false;
            if (touches(primitive, T * i / n, pose, delta))
                return false;
            ++i;
        }
        return true;
    }
}  // namespace flatlattice
