/// @file Validate.h
/// @brief Argument checks shared by the constructors and setters (internal header).
///
/// Every check throws std::invalid_argument whose message names the parameter and the value,
/// e.g. "flatlattice: tau must be finite and > 0 (got -1)".
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace flatlattice::detail
{
    [[noreturn]] inline void fail(const std::string &name, const std::string &requirement, double value)
    {
        std::ostringstream msg;
        msg.precision(17);
        msg << "flatlattice: " << name << " must be " << requirement << " (got " << value << ")";
        throw std::invalid_argument(msg.str());
    }

    inline double requireFinite(const std::string &name, double value)
    {
        if (!std::isfinite(value))
            fail(name, "finite", value);
        return value;
    }

    inline double requirePositive(const std::string &name, double value)
    {
        if (!std::isfinite(value) || value <= 0.0)
            fail(name, "finite and > 0", value);
        return value;
    }

    inline double requireNonNegative(const std::string &name, double value)
    {
        if (!std::isfinite(value) || value < 0.0)
            fail(name, "finite and >= 0", value);
        return value;
    }

    inline unsigned int requireRange(const std::string &name, long long value, long long lo, long long hi)
    {
        if (value < lo || value > hi)
            fail(name, "in " + std::to_string(lo) + ".." + std::to_string(hi), static_cast<double>(value));
        return static_cast<unsigned int>(value);
    }

    template <class Vector>
    void requireFiniteVector(const std::string &name, const Vector &v)
    {
        for (int i = 0; i < v.size(); ++i)
            if (!std::isfinite(v[i]))
                fail(name + "[" + std::to_string(i) + "]", "finite", v[i]);
    }
}  // namespace flatlattice::detail
