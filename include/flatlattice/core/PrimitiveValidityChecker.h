/// @file PrimitiveValidityChecker.h
/// @brief The optional interface a StateValidityChecker implements to validate a whole primitive.
#pragma once

#include "flatlattice/core/Primitive.h"

#include <optional>

namespace flatlattice
{
    /// @brief The base of a checker's data for one primitive shape (see
    /// PrimitiveValidityChecker::shapeToken()). A checker derives its own type from it and casts
    /// back, with static_cast, the tokens it made: only its own tokens ever reach it.
    class ShapeTokenData
    {
    protected:
        ShapeTokenData() = default;
        ~ShapeTokenData() = default;
    };
    /// A checker's token of a primitive shape, or null.
    using ShapeToken = const ShapeTokenData *;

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
        /// as long as this checker; null when the checker has none (the default). It stands for the
        /// shape from any start yaw: where the yaw is planned LatticePlanner asks for tokens only of
        /// a checker that does not depend on it (dependsOnYaw() false). It may do the
        /// shape's work now, so callers ask for it only for shapes they check again.
        virtual ShapeToken shapeToken(const Primitive & /*primitive*/) const { return nullptr; }

        /// isPrimitiveValid() of the token's primitive moved to start at position `start`, or
        /// nothing when the token does not apply there (the caller then checks the primitive in
        /// full). Primitives whose derivatives differ from the token's by rounding only (their
        /// displacements by far less than a nanometre) share its answer.
        virtual std::optional<bool> isTranslatedValid(ShapeToken /*token*/, const Vec3 & /*start*/) const
        {
            return std::nullopt;
        }
        /// @}

        /// False only if no verdict of this checker depends on the yaw (a body symmetric about its
        /// thrust axis); the default, true, is always safe. LatticePlanner then holds a yaw the goal
        /// leaves free instead of planning it (turning could only add cost).
        virtual bool dependsOnYaw() const { return true; }

        /// @name Free space (optional)
        /// What the checker can certify about positions, for obstacle-aware lower bounds
        /// (LatticePlanner's `geodesic_bound`).
        /// @{

        /// 0 when blocksCentre() never answers true (the default); else the radius below which it
        /// may (e.g. the body's smallest semi-axis), a scale for the voxels asked about.
        virtual double freeSpaceScale() const { return 0.0; }

        /// True only if no position within `radius` of `centre` is a position of the body's centre
        /// in any state the checker calls valid, whatever the attitude and the derivatives; false
        /// when unsure (the default). A 2-D space's positions have z = 0 here.
        virtual bool blocksCentre(const Vec3 & /*centre*/, double /*radius*/) const { return false; }
        /// @}
    };
}  // namespace flatlattice
