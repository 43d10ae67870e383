#include "flatlattice/EllipsoidValidityChecker.h"

#include "flatlattice/FlatStateSpace.h"
#include "flatlattice/Flatness.h"

#include "Validate.h"

#include <ompl/base/SpaceInformation.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

namespace flatlattice
{
    namespace
    {
        /// Default certified margin as a fraction of the smallest semi-axis.
        constexpr double kDefaultMarginFraction = 0.25;
    }  // namespace

    EllipsoidValidityChecker::EllipsoidValidityChecker(const ompl::base::SpaceInformationPtr &si,
                                                       const EllipsoidBody &body, ObstaclesPtr obstacles,
                                                       const EllipsoidCheckSettings &settings)
      : ompl::base::StateValidityChecker(si), body_(body), obstacles_(std::move(obstacles)), settings_(settings)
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
        margin_ =
            settings.certifiedMargin > 0.0 ? settings.certifiedMargin : kDefaultMarginFraction * body_.minSemiAxis();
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

    bool EllipsoidValidityChecker::isValid(const ompl::base::State *state) const
    {
        if (!si_->satisfiesBounds(state))
            return false;
        const FlatState s = readFlatState(si_->getStateSpace().get(), state);
        for (const Vec3 &d : s.d)
            if (!d.allFinite())
                return false;
        return !obstacles_->collides(body_, poseOf(state));
    }

    double EllipsoidValidityChecker::clearance(const ompl::base::State *state) const
    {
        return obstacles_->distance(body_, poseOf(state));
    }

    double EllipsoidValidityChecker::attitudeRateBound(const Primitive &primitive)
    {
        if (primitive.order() < 3)
            return 0.0;
        // |dz_B/dt| = |(I - z z^T) j| / |a + g e3| <= |j| / |a + g e3|; min of |a + g e3|^2 over
        // [0, T] at the end points or a root of its derivative.
        Polynomial thrust2({0.0});
        for (unsigned int axis = 0; axis < 3; ++axis)
        {
            Polynomial f = axis < primitive.dim() ? primitive.axisPolynomial(axis, 2) : Polynomial({0.0});
            if (axis == 2)
                f = f + Polynomial({kGravity});
            thrust2 = thrust2 + f * f;
        }
        const double T = primitive.duration();
        double least = std::min(thrust2(0.0), thrust2(T));
        for (double t : thrust2.derivative().realRoots(0.0, T))
            least = std::min(least, thrust2(t));
        const double minThrust = std::sqrt(std::max(0.0, least));
        if (minThrust <= Flatness::kFreeFallThrust)
            return std::numeric_limits<double>::infinity();
        return primitive.maxNorm(3) / minThrust;
    }

    void EllipsoidValidityChecker::samplingFor(const Primitive &primitive, unsigned int &instants, double &delta) const
    {
        const double T = primitive.duration();
        const double speed = primitive.order() == 1 ? primitive.input().norm() : primitive.maxNorm(1);
        const double rate = attitudeRateBound(primitive);
        const double motion = (speed + rate * body_.reach()) * T;  // bound on any body point's path length
        if (!std::isfinite(motion))
        {
            instants = settings_.maxSamples + 1;
            delta = std::numeric_limits<double>::infinity();
            return;
        }
        double intervals;
        if (settings_.mode == PrimitiveCheck::Sampled)
            intervals = settings_.samples >= 2 ? settings_.samples - 1.0
                                               : std::max(1.0, std::ceil(motion / body_.minSemiAxis()));
        else
            intervals = std::max(1.0, std::ceil(motion / (2.0 * margin_)));
        if (intervals + 1.0 > settings_.maxSamples)
        {
            instants = settings_.maxSamples + 1;
            delta = std::numeric_limits<double>::infinity();
            return;
        }
        instants = static_cast<unsigned int>(intervals) + 1;
        delta = settings_.mode == PrimitiveCheck::Certified ? motion / (2.0 * intervals) : 0.0;
    }

    bool EllipsoidValidityChecker::isPrimitiveValid(const Primitive &primitive) const
    {
        unsigned int instants = 0;
        double delta = 0.0;
        samplingFor(primitive, instants, delta);
        if (instants > settings_.maxSamples)
        {
            static std::atomic<bool> logged{false};
            if (!logged.exchange(true))
                OMPL_WARN(
                    "EllipsoidValidityChecker: a primitive needs more than %u instants (maxSamples) or passes "
                    "through free fall; such primitives are invalid",
                    settings_.maxSamples);
            return false;
        }
        const double reach = body_.reach() + delta;
        const double T = primitive.duration();
        // The whole primitive at once: every body point stays within (path length + reach) of the start.
        const double speed = primitive.order() == 1 ? primitive.input().norm() : primitive.maxNorm(1);
        const Vec3 p0 = poseAt(primitive, 0.0).position;
        if (obstacles_->clearanceBound(p0) > speed * T + reach)
            return true;
        const unsigned int n = instants - 1;
        for (unsigned int i = 0; i <= n; ++i)
        {
            const BodyPose pose = poseAt(primitive, T * i / n);
            if (obstacles_->clearanceBound(pose.position) > reach)
                continue;
            if (obstacles_->collides(body_, pose, delta))
                return false;
        }
        return true;
    }
}  // namespace flatlattice
