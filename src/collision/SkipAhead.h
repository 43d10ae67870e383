/// @file SkipAhead.h
/// @brief The skip-ahead step shared by the whole-primitive checkers (internal header).
#pragma once

#include <algorithm>
#include <cmath>

namespace flatlattice::detail
{
    /// Shrinks a ratio by more than its rounding error, so a skip never reaches an instant exactly
    /// `clear` away.
    constexpr double kSkipRoundingGuard = 1.0 - 1e-12;

    /// @brief How many instants to advance from one whose distance bound exceeds what the check
    /// needs by `clear` > 0, when the centre moves at most `step` > 0 between instants.
    ///
    /// The distance to the obstacles is 1-Lipschitz, so every later instant j with
    /// (j - i) step < clear is free as well: the result is 1 + the number of those (at most
    /// `instants`, enough to leave the loop).
    inline unsigned int instantsToAdvance(double clear, double step, unsigned int instants)
    {
        const double ahead = std::ceil(clear / step * kSkipRoundingGuard) - 1.0;
        return 1 + static_cast<unsigned int>(std::min(std::max(ahead, 0.0), static_cast<double>(instants)));
    }
}  // namespace flatlattice::detail
