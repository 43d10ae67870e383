/// @file Polynomial.h
/// @brief Real polynomials in one variable: evaluation, derivatives, products and every real root
/// in an interval.
#pragma once

#include <cstddef>
#include <vector>

namespace flatlattice
{
    /// @brief A real polynomial c[0] + c[1] t + ... + c[n] t^n (coefficients in ascending order).
    ///
    /// Small and value-semantic; used for primitive extrema and the LQMT optimality condition.
    class Polynomial
    {
    public:
        Polynomial() = default;
        explicit Polynomial(std::vector<double> coefficients);

        /// Degree after dropping zero leading coefficients (-1 for the zero polynomial).
        int degree() const;
        const std::vector<double> &coefficients() const { return c_; }

        /// Value at t (Horner).
        double operator()(double t) const;
        Polynomial derivative() const;
        Polynomial operator*(const Polynomial &other) const;
        Polynomial operator+(const Polynomial &other) const;
        /// Integral over [a, b], exact.
        double integrate(double a, double b) const;

        /// @brief Every real root in the closed interval [lo, hi], sorted ascending.
        ///
        /// Roots are isolated by the roots of the derivative (found recursively): between two
        /// consecutive critical points the polynomial is monotone, so each such piece holds at most
        /// one root, which is found by safeguarded Newton-bisection to full double precision.
        /// Critical points where the polynomial touches zero (even multiplicity) are reported too.
        /// No root is skipped, whatever the order in which they arise. Degrees 1 and 2 are solved in
        /// closed form. The zero polynomial returns no roots.
        /// @throws std::invalid_argument when the degree (after dropping zero leading coefficients)
        /// exceeds 16
        std::vector<double> realRoots(double lo, double hi) const;

    private:
        std::vector<double> c_;
    };
}  // namespace flatlattice
