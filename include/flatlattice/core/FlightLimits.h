/// @file FlightLimits.h
/// @brief Exact thrust, tilt and body-rate extrema of a motion primitive (the quadrotor's flat
/// map, Flatness.h), and checks of those against limits.
///
/// With n(t) = a(t) + g e3 (g = kGravity), a primitive's mass-normalised thrust is f = |n|, its
/// tilt the angle between n and e3, and its roll/pitch rate |omega_xy| = |j - (j . z_B) z_B| / f
/// (z_B = n / f; yaw rate does not enter it), as Flatness::attitude computes them with yaw rate 0.
/// Every quantity is a function of polynomials of t; each extremum over [0, tau] is taken over the
/// end points and every root in (0, tau) of the derivative of a polynomial whose critical points
/// contain the quantity's (polynomial roots, never sampling):
///  - thrust: F(t) = |n|^2 (degree <= 4), roots of F';
///  - tilt: cos(tilt) = n_z / sqrt(F), critical where Q = 2 n_z' F - n_z F' vanishes (degree <= 5);
///  - body rate: omega^2 = N / F^2 with N = |j|^2 F - (j . n)^2, critical where
///    R = N' F - 2 N F' vanishes (degree <= 9).
/// Through free fall (|n| below Flatness::kFreeFallThrust somewhere on [0, tau]) the thrust
/// direction may flip and the rate is unbounded in general: maxTilt() then returns pi and
/// maxBodyRate() infinity (conservative: such a primitive fails any tilt limit below 180 degrees
/// and any body-rate limit; no feasible flight comes near).
/// All functions are pure and thread-safe.
#pragma once

#include "flatlattice/core/Primitive.h"
#include "flatlattice/core/Trajectory.h"

namespace flatlattice
{
    /// The least and the greatest mass-normalised thrust |a + g e3| along a primitive (m/s^2).
    struct ThrustRange
    {
        double min;
        double max;
    };

    /// Exact extrema of |a(t) + g e3| over [0, tau].
    ThrustRange thrustRange(const Primitive &p);
    /// Exact maximum over [0, tau] of the tilt (rad, in [0, pi]).
    double maxTilt(const Primitive &p);
    /// Exact maximum over [0, tau] of the roll/pitch rate |omega_xy| (rad/s).
    /// @throws std::invalid_argument naming the order when the primitive's order is below 3 (its
    /// acceleration is piecewise constant: the attitude jumps between primitives, no rate exists)
    double maxBodyRate(const Primitive &p);

    /// Relative slack of the within-checks: an exact extremum may round an ulp beyond a limit it meets.
    constexpr double kFlightLimitSlack = 1e-12;

    /// thrustMin <= |a + g e3| <= thrustMax along the primitive (up to kFlightLimitSlack).
    /// @throws std::invalid_argument naming thrust_min (not finite or < 0), thrust_max (NaN or
    /// <= 0; infinity: no upper bound) or both (thrust_min > thrust_max)
    bool withinThrust(const Primitive &p, double thrustMin, double thrustMax);
    /// tilt <= tiltMax along the primitive; tiltMax in radians, in (0, pi] (up to kFlightLimitSlack).
    /// @throws std::invalid_argument naming tilt_max outside (0, pi]
    bool withinTilt(const Primitive &p, double tiltMax);
    /// |omega_xy| <= bodyRateMax (rad/s, > 0; infinity: no bound) along the primitive (up to
    /// kFlightLimitSlack).
    /// @throws std::invalid_argument naming body_rate_max (NaN or <= 0) or the order (below 3)
    bool withinBodyRate(const Primitive &p, double bodyRateMax);

    /// The angle (rad, in [0, pi]) between the heading (cos yaw, sin yaw) and the horizontal part of
    /// v; 0 where that part is 0.
    double headingAngle(double yaw, const Vec3 &v);

    /// @brief The heading constraint (the authors' field-of-view check): wherever the horizontal
    /// speed |v_xy| exceeds `minSpeed`, the heading h = (cos yaw, sin yaw) lies within `halfAngle`
    /// of the horizontal velocity. Certified, not exact (the yaw turns linearly, the velocity
    /// polynomially): never true for a primitive that breaks the constraint, and false too where
    /// its recursive bound cannot settle an interval within kHeadingDepth halvings.
    ///
    /// On an interval of half-width r about t_c, with A = |(max |a_x|, max |a_y|)| over the primitive
    /// (exact per axis) and s_c = |v_xy(t_c)|: no instant is constrained when s_c + A r <= minSpeed;
    /// the angle between h and v_xy moves at most |yaw rate| + A / s_min, s_min = s_c - A r > 0, so the
    /// interval holds when the angle at t_c plus that rate times r is at most halfAngle; an instant
    /// with s_c > minSpeed and an angle above halfAngle breaks it. Otherwise the interval is halved.
    /// A primitive through a standstill is certified only because the speed stays below minSpeed
    /// near it (the heading of a velocity near 0 is undefined): minSpeed must be > 0.
    /// @param halfAngle rad, in (0, pi]; @param minSpeed m/s, > 0
    /// @throws std::invalid_argument naming fov_half_angle or fov_min_speed
    bool withinHeading(const Primitive &p, double halfAngle, double minSpeed);
    /// The halvings withinHeading() makes at most before it calls an interval a violation.
    constexpr unsigned int kHeadingDepth = 12;

    /// The flight extrema of a whole trajectory, exact (the extrema of its primitives).
    struct FlightExtrema
    {
        /// Orders >= 3: the attitude is continuous and the body rate defined (below, the
        /// acceleration jumps between primitives and maxBodyRate is 0).
        bool attitudeContinuous = false;
        double minThrust = 0.0, maxThrust = 0.0;  ///< |a + g e3|, m/s^2
        double maxTilt = 0.0;                     ///< rad
        double maxBodyRate = 0.0;                 ///< |omega_xy|, rad/s (infinite through free fall)
    };
    /// Over every primitive; an empty trajectory gives those of its start state (hover below
    /// order 3, whose states hold no acceleration).
    FlightExtrema flightExtrema(const Trajectory &trajectory);
}  // namespace flatlattice
