/// @file EllipsoidCheckerProbe.h
/// @brief Internal: what EllipsoidValidityChecker's whole-primitive check samples, for the tests'
/// oracles (the instants and poses it checks).
#pragma once

#include "flatlattice/collision/EllipsoidValidityChecker.h"

namespace flatlattice::detail
{
    struct EllipsoidCheckerProbe
    {
        /// The instants (n + 1) and growth delta the whole-primitive check uses for a primitive.
        static void samplingFor(const EllipsoidValidityChecker &checker, const Primitive &primitive,
                                unsigned int &instants, double &delta)
        {
            checker.samplingFor(primitive, instants, delta);
        }
        /// The body's pose on the primitive at t (what isPrimitiveValid checks).
        static BodyPose poseAt(const EllipsoidValidityChecker &checker, const Primitive &primitive, double t)
        {
            return checker.poseAt(primitive, t);
        }
    };
}  // namespace flatlattice::detail
