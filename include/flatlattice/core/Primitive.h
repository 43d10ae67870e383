/// @file Primitive.h
/// @brief A motion primitive: a constant k-th derivative held for a duration (Liu et al. 2017,
/// Mueller et al. 2015).
#pragma once

#include "flatlattice/core/Polynomial.h"
#include "flatlattice/core/Types.h"

#include <array>
#include <type_traits>
#include <utility>

namespace flatlattice
{
    /// @brief The trajectory that holds the input u (the order-th derivative of position) for tau
    /// seconds from a start state.
    ///
    /// Per axis, p(t) = p + v t + a t^2/2 + j t^3/6 + u t^k/k!, with only the terms of order
    /// below k present (a state of order k holds position and its first k-1 derivatives). The yaw
    /// turns at a constant rate w: yaw(t) = yaw + w t (w = 0 where yaw is not planned).
    /// A value type: cheap to copy, no heap memory, all queries const and thread-safe.
    ///
    /// Extrema are exact: the maximum of |d^m p/dt^m| over [0, tau] is taken over the end points and
    /// every root of the next derivative inside the interval (closed form for a linear derivative,
    /// Polynomial::realRoots otherwise: per axis degree <= 3, for the Euclidean norm degree <= 7).
    class Primitive
    {
    public:
        /// @param start   state at t = 0; derivatives of order >= `order` are ignored (taken as 0)
        /// @param u       the constant input (velocity for order 1, ..., snap for order 4)
        /// @param tau     duration in seconds, finite and > 0
        /// @param order   control order k in 1..4
        /// @param dim     2 (planar: every z component must be 0) or 3
        /// @param yawRate the yaw's constant rate (rad/s), finite
        /// @throws std::invalid_argument naming the offending argument
        Primitive(const FlatState &start, const Vec3 &u, double tau, unsigned int order, unsigned int dim,
                  double yawRate = 0.0);

        unsigned int order() const { return order_; }
        unsigned int dim() const { return dim_; }
        double duration() const { return tau_; }
        const Vec3 &input() const { return u_; }
        /// The yaw's constant rate (rad/s), the yaw's input.
        double yawRate() const { return yawRate_; }
        /// The yaw at t: start().yaw + yawRate() t (not clamped, not wrapped).
        double yaw(double t) const { return start_.yaw + yawRate_ * t; }
        /// The start state truncated to the order (derivatives >= order are zero), with its yaw.
        const FlatState &start() const { return start_; }
        /// The end state truncated to the order, with its yaw: the start of the next primitive.
        FlatState end() const;

        /// The m-th derivative of position at t (m in 0..4; m = order gives u, m > order gives 0).
        /// t is not clamped: the polynomial extends beyond [0, tau].
        Vec3 derivative(unsigned int m, double t) const;
        /// Position and derivatives 1..3 at t, including the input itself when order < 4
        /// (e.g. the jerk of an order-3 primitive), unlike end().
        FlatState evaluate(double t) const;
        /// The state at t truncated to the order (what a state of the lattice holds); cheaper than
        /// evaluate() for collision sampling.
        FlatState stateAt(double t) const;

        /// Per axis, the exact maximum over [0, tau] of |d^m p/dt^m| (m in 0..4).
        Vec3 maxAbs(unsigned int m) const;
        /// Per axis, the exact minimum and maximum over [0, tau] of d^m p/dt^m (m in 0..4; planar
        /// primitives give 0 for z). E.g. m = 0 gives the primitive's bounding box.
        void range(unsigned int m, Vec3 &lo, Vec3 &hi) const;
        /// The exact maximum over [0, tau] of the Euclidean norm of d^m p/dt^m (m in 0..4).
        double maxNorm(unsigned int m) const;
        /// maxAbs(m).maxCoeff() or maxNorm(m), as the norm asks.
        double maxMagnitude(unsigned int m, LimitNorm norm) const;

        /// The m-th derivative along one axis as a polynomial in t.
        Polynomial axisPolynomial(unsigned int axis, unsigned int m) const;

        /// Control effort |u|^2 tau (the integral of |u|^2 over the primitive).
        double controlEffort() const { return u_.squaredNorm() * tau_; }
        /// The yaw's effort w^2 tau (the integral of the squared yaw rate).
        double yawEffort() const { return yawRate_ * yawRate_ * tau_; }
        /// Cost (|u|^2 + w^2 + rho) tau: both efforts plus time weighted by rho (the yaw rate's
        /// square counts as the input's does, in its own units: rad^2/s^2).
        double cost(double rho) const { return (u_.squaredNorm() + yawRate_ * yawRate_ + rho) * tau_; }

    private:
        /// Coefficient of t^i of the m-th derivative on one axis.
        double coefficient(unsigned int axis, unsigned int m, unsigned int i) const;
        double axisMaxAbs(unsigned int axis, unsigned int m) const;
        /// @throws std::invalid_argument naming the derivative order m (> kMaxOrder)
        [[noreturn]] static void badDerivativeOrder(unsigned int m);
        std::pair<double, double> axisRange(unsigned int axis, unsigned int m) const;

        FlatState start_;
        Vec3 u_;
        double tau_;
        double yawRate_;
        unsigned int order_;
        unsigned int dim_;
        /// coefficients of every derivative per axis: d^m p_axis / dt^m = sum_i c_[m][axis][i] t^i
        std::array<std::array<std::array<double, kMaxOrder + 1>, 3>, kMaxOrder + 1> c_{};
    };

    // inline: collision sampling evaluates primitives at every checked instant
    inline double Primitive::coefficient(unsigned int axis, unsigned int m, unsigned int i) const
    {
        return i + m > order_ ? 0.0 : c_[m][axis][i];
    }

    inline Vec3 Primitive::derivative(unsigned int m, double t) const
    {
        if (m > kMaxOrder)
            badDerivativeOrder(m);
        Vec3 r = Vec3::Zero();
        if (m > order_)
            return r;
        if (m == order_)
            return u_;  // exactly the input, not u / k! * k!
        // Horner's rule of the degree order - m, unrolled per degree
        const auto &c = c_[m];
        auto horner = [&](auto degree)
        {
            for (unsigned int axis = 0; axis < dim_; ++axis)
            {
                double v = c[axis][degree];
                for (unsigned int i = degree; i-- > 0;)
                    v = v * t + c[axis][i];
                r[axis] = v;
            }
        };
        switch (order_ - m)
        {
            case 1:
                horner(std::integral_constant<unsigned int, 1>());
                break;
            case 2:
                horner(std::integral_constant<unsigned int, 2>());
                break;
            case 3:
                horner(std::integral_constant<unsigned int, 3>());
                break;
            default:
                horner(std::integral_constant<unsigned int, 4>());
                break;
        }
        return r;
    }
}  // namespace flatlattice
