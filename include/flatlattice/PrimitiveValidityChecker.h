/// @file PrimitiveValidityChecker.h
/// @brief The optional interface a StateValidityChecker implements to validate a whole primitive.
#pragma once

#include "flatlattice/Primitive.h"

namespace flatlattice
{
    /// @brief Validates a whole motion primitive at once.
    ///
    /// LatticePlanner looks for this interface on the SpaceInformation's StateValidityChecker
    /// (dynamic_cast); when it is there, it is called once per primitive instead of the checker's
    /// isValid() on states sampled along it. Implementations must be thread-safe for const calls.
    class PrimitiveValidityChecker
    {
    public:
        virtual ~PrimitiveValidityChecker() = default;
        /// True when the body never touches an obstacle over the whole primitive, [0, duration].
        /// Bounds and dynamic limits are the planner's; the checker judges collisions only.
        virtual bool isPrimitiveValid(const Primitive &primitive) const = 0;
    };
}  // namespace flatlattice
