/// @file PrimitiveValidityChecker.h
/// @brief The optional interface a StateValidityChecker implements to validate a whole primitive.
#pragma once

#include "flatlattice/Primitive.h"

#include <optional>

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

        /// @name Shapes checked from many starts (optional)
        /// A lattice checks one shape, a primitive up to a translation of its start, from many
        /// starts. A checker whose work per shape can be done once implements both of these;
        /// LatticePlanner asks for a shape's token the first time it checks the shape and keeps it
        /// for the rest of its search.
        /// @{

        /// A token of `primitive`'s shape (its order, duration, input and start derivatives), valid
        /// as long as this checker; null when the checker has none (the default). It may do the
        /// shape's work now, so callers ask for it only for shapes they check again.
        virtual const void *shapeToken(const Primitive & /*primitive*/) const { return nullptr; }

        /// isPrimitiveValid() of the token's primitive moved to start at position `start`, or
        /// nothing when the token does not apply there (the caller then checks the primitive in
        /// full). Primitives whose derivatives differ from the token's by rounding only (their
        /// displacements by far less than a nanometre) share its answer.
        virtual std::optional<bool> isTranslatedValid(const void * /*token*/, const Vec3 & /*start*/) const
        {
            return std::nullopt;
        }
        /// @}
    };
}  // namespace flatlattice
