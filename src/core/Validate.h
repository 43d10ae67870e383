/// @file Validate.h
/// @brief Argument checks shared by the constructors and setters (internal header).
///
/// Every check throws std::invalid_argument whose message names the parameter and the value,
/// e.g. "flatlattice: tau must be finite and > 0 (got -1)". Names are string_views, so a check
/// that passes costs no allocation (they sit on hot paths such as Primitive::derivative).
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace flatlattice::detail
{
    [[noreturn]] inline void fail(std::string_view name, const std::string &requirement, double value)
    {
        std::ostringstream msg;
        msg.precision(17);
        msg << "flatlattice: " << name << " must be " << requirement << " (got " << value << ")";
        throw std::invalid_argument(msg.str());
    }

    inline double requireFinite(std::string_view name, double value)
    {
        if (!std::isfinite(value))
            fail(name, "finite", value);
        return value;
    }

    inline double requirePositive(std::string_view name, double value)
    {
        if (!std::isfinite(value) || value <= 0.0)
            fail(name, "finite and > 0", value);
        return value;
    }

    inline double requireNonNegative(std::string_view name, double value)
    {
        if (!std::isfinite(value) || value < 0.0)
            fail(name, "finite and >= 0", value);
        return value;
    }

    inline unsigned int requireRange(std::string_view name, long long value, long long lo, long long hi)
    {
        if (value < lo || value > hi)
            fail(name, "in " + std::to_string(lo) + ".." + std::to_string(hi), static_cast<double>(value));
        return static_cast<unsigned int>(value);
    }

    /// Throws for the first coordinate of v that is not finite (the cold half of requireFiniteVector).
    template <class Vector>
    [[noreturn]] void failFiniteVector(std::string_view name, const Vector &v)
    {
        for (int i = 0; i < v.size(); ++i)
            if (!std::isfinite(v[i]))
                fail(std::string(name) + "[" + std::to_string(i) + "]", "finite", v[i]);
        throw std::logic_error("flatlattice: failFiniteVector called with a finite vector");
    }

    /// The test inline, the message out of line: the check sits on hot paths (a primitive's
    /// construction, the thrust direction of every sampled pose), where an out-of-line call per
    /// check is a measurable share of a solve.
    template <class Vector>
    inline void requireFiniteVector(std::string_view name, const Vector &v)
    {
        bool finite = true;
        for (int i = 0; i < v.size(); ++i)
            finite = finite && std::isfinite(v[i]);
        if (!finite)
            failFiniteVector(name, v);
    }
}  // namespace flatlattice::detail
