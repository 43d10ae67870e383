/// @file EllipsoidValidityChecker.h
/// @brief The SE(3) collision check of Liu et al. (RA-L 2018) as an OMPL StateValidityChecker
/// that also validates whole motion primitives, sampled as in the paper or certified.
#pragma once

#include "flatlattice/collision/Body.h"
#include "flatlattice/collision/Obstacles.h"
#include "flatlattice/core/PrimitiveValidityChecker.h"

#include <ompl/base/StateValidityChecker.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace flatlattice
{
    /// How a whole primitive is checked.
    enum class PrimitiveCheck
    {
        /// The body at sampled instants, as in the paper: contacts between samples can be missed.
        Sampled,
        /// Sampled bodies grown by the largest motion of any body point to the nearest sample:
        /// no contact at any instant is missed (doc/collision.md has the bound and its proof).
        Certified
    };

    /// Settings of EllipsoidValidityChecker (each with its unit and default).
    struct EllipsoidCheckSettings
    {
        /// Whole-primitive mode (default Certified).
        PrimitiveCheck mode = PrimitiveCheck::Certified;
        /// Sampled mode: instants checked per primitive, both ends included (>= 2); 0 derives it:
        /// consecutive samples at most min(r, h) of body motion apart (default 0).
        unsigned int samples = 0;
        /// Certified mode: the largest growth of the sampled bodies, metres; 0 means min(r, h)/4
        /// (default 0). Smaller margins need more samples and cost more time.
        double certifiedMargin = 0.0;
        /// More instants than this per primitive, and the primitive is reported invalid (logged
        /// once); guards against near free fall, where the attitude turns arbitrarily fast.
        unsigned int maxSamples = 10000;
        /// Height of the plane of a 2-D state space, metres (default 0).
        double planeHeight = 0.0;
        /// State flight limits: isValid(state) refuses a state of order >= 3 whose thrust
        /// |a + g e3| (m/s^2) lies outside [thrustMin, thrustMax] or whose tilt exceeds tiltMaxDeg
        /// (degrees), so that OMPL's planners meet the limits LatticePlanner holds along every
        /// primitive (its thrust_min, thrust_max, tilt_max). Defaults 0, infinity, infinity: unset.
        /// Below order 3 a state holds no acceleration and these do not apply; whole primitives
        /// (isPrimitiveValid) are not checked against them, LatticePlanner does that exactly.
        double thrustMin = 0.0;
        double thrustMax = std::numeric_limits<double>::infinity();
        double tiltMaxDeg = std::numeric_limits<double>::infinity();
        /// The heading constraint on states: isValid(state) refuses a state (of a FlatStateSpace
        /// with yaw, order >= 2) whose horizontal speed exceeds headingMinSpeed (m/s) while its
        /// heading (cos yaw, sin yaw) is more than headingHalfAngleDeg (degrees) off the horizontal
        /// velocity: LatticePlanner's fov_half_angle and fov_min_speed at OMPL's planners' states.
        /// Default infinity: unset.
        double headingHalfAngleDeg = std::numeric_limits<double>::infinity();
        double headingMinSpeed = 0.5;
    };

    namespace detail
    {
        struct EllipsoidCheckerProbe;
    }

    /// @brief Validity of flat-output states and primitives for an ellipsoid (or sphere) body, or a
    /// compound body of several (CompoundBody: parts fixed in the body frame, yaw 0).
    ///
    /// isValid(state): inside the space's bounds, within the settings' state flight limits, and the
    /// body at the state's pose does not touch an obstacle. The pose is the position with z_B from
    /// the acceleration; a state of order below 3 holds no acceleration, so its body is at hover
    /// attitude (z_B = e3). Works on a FlatStateSpace of any order and a 2-D/3-D
    /// RealVectorStateSpace (hover).
    ///
    /// isPrimitiveValid(primitive) (the LatticePlanner's whole-primitive interface): the body
    /// along the primitive, with the primitive's own acceleration (order 2: the constant input,
    /// so an acceleration-control lattice tilts; order 1: hover). Checked at n + 1 instants
    /// t_i = i T / n. With v the primitive's largest speed and w a bound on the rate of z_B
    /// (w = max|j| / min|a + g e3| for order >= 3, 0 below), no body point moves more than
    /// (v + w reach) |t - s| between instants t and s, so in Certified mode each sampled body is
    /// grown by delta = (v + w reach) T / (2 n) <= certifiedMargin. A compound body's parts are
    /// checked each at its own pose, grown by delta = s T / (2 n) with s
    /// CompoundBody::pointSpeedBound (w, and for parts off the body z axis the primitive's exact
    /// largest tilt); one whose off-axis parts meet a tilt of 90 degrees while turning cannot be
    /// certified and is invalid. A primitive along which |a + g e3| reaches 0 (free fall: attitude
    /// undefined) is invalid.
    ///
    /// Obstacles are shared (const); queries are thread-safe if the obstacles' are (all of
    /// flatlattice's are), so two planners may share one checker.
    class EllipsoidValidityChecker : public ompl::base::StateValidityChecker, public PrimitiveValidityChecker
    {
    public:
        /// @throws std::invalid_argument for null obstacles or settings out of range
        EllipsoidValidityChecker(const ompl::base::SpaceInformationPtr &si, const CompoundBody &body,
                                 ObstaclesPtr obstacles, const EllipsoidCheckSettings &settings = {});

        bool isValid(const ompl::base::State *state) const override;
        /// Distance from the body at the state's pose to the nearest obstacle (a lower bound when
        /// the obstacles' distance is not exact).
        double clearance(const ompl::base::State *state) const override;
        bool isPrimitiveValid(const Primitive &primitive) const override;
        /// Only parts off the body z axis move when the yaw turns (a yaw turns the body about z_B).
        bool dependsOnYaw() const override { return shape_.hasOffAxisParts(); }
        /// In Certified mode: every body holds the ball of radius m = CompoundBody::centralRadius()
        /// about its centre (an ellipsoid's smallest semi-axis), so a centre within `radius` of
        /// `centre` is invalid when a sphere of m - radius there touches an obstacle. The sampled
        /// mode certifies nothing between samples, and a body with no part at its centre holds no
        /// such ball: they answer false.
        double freeSpaceScale() const override
        {
            return settings_.mode == PrimitiveCheck::Certified ? shape_.centralRadius() : 0.0;
        }
        bool blocksCentre(const Vec3 &centre, double radius) const override;

        /// The body's pose at a state (what isValid checks).
        BodyPose poseOf(const ompl::base::State *state) const;

        /// Primitives refused so far because they could not be checked: more than maxSamples
        /// instants needed, or free fall on the way (logged once). A search that ends exhausted
        /// with this count above 0 may have missed paths the check could not certify.
        std::uint64_t uncheckedPrimitives() const { return unchecked_.load(std::memory_order_relaxed); }

        /// The body's first part (the whole body when shape().isSingleEllipsoid()).
        const EllipsoidBody &body() const { return body_; }
        const CompoundBody &shape() const { return shape_; }
        const Obstacles &obstacles() const { return *obstacles_; }
        const EllipsoidCheckSettings &settings() const { return settings_; }

        /// Bound on the rate of turn of z_B along the primitive, rad/s (0 below order 3; +infinity
        /// when |a + g e3| reaches 0).
        static double attitudeRateBound(const Primitive &primitive);

    private:
        friend struct detail::EllipsoidCheckerProbe;  // tests: src/collision/EllipsoidCheckerProbe.h

        /// The instants (n + 1) and growth delta the whole-primitive check uses for a primitive.
        void samplingFor(const Primitive &primitive, unsigned int &instants, double &delta) const;
        /// The body's pose on the primitive at t (what isPrimitiveValid checks).
        BodyPose poseAt(const Primitive &primitive, double t) const;

        struct Sampling
        {
            unsigned int instants = 0;  ///< maxSamples + 1 when the primitive cannot be checked
            double delta = 0.0;
            double speed = 0.0;  ///< largest speed along the primitive
        };
        Sampling sampling(const Primitive &primitive) const;
        /// True when an obstacle lies within `margin` of the body at the primitive's instant t,
        /// whose pose (centre, z_B) is `pose`.
        bool touches(const Primitive &primitive, double t, const BodyPose &pose, double margin) const;
        /// True when an obstacle lies within `margin` of a part of the body at the position and rotation.
        bool partsTouch(const Vec3 &position, const Eigen::Matrix3d &R, double margin) const;

        CompoundBody shape_;
        EllipsoidBody body_;
        ObstaclesPtr obstacles_;
        EllipsoidCheckSettings settings_;
        double margin_;                                    // certified margin actually used
        mutable std::atomic<std::uint64_t> unchecked_{0};  // primitives refused unchecked
        unsigned int order_;
        bool flightLimited_ = false;  // a state flight limit is set (and order_ >= 3)
        double tiltMax_;              // tiltMaxDeg in radians
        double headingMax_;           // headingHalfAngleDeg in radians (infinity: unset)
    };
}  // namespace flatlattice
