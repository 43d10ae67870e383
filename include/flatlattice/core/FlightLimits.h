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
