#include "flatlattice/core/ControlSet.h"

#include "core/Validate.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace flatlattice
{
    namespace
    {
        /// Beyond this many values per axis a 3-D set exceeds a million inputs: surely a mistake.
        constexpr long long kMaxSamples = 50;
    }  // namespace

    ControlSet::ControlSet(unsigned int dim, double uMax, unsigned int samples, double uMaxZ)
      : dim_(dim), uMax_(uMax), uMaxZ_(uMaxZ), n_(samples)
    {
        detail::requireRange("dim", dim, 2, 3);
        detail::requirePositive("u_max", uMax);
        detail::requireRange("u_samples", samples, 1, kMaxSamples);
        if (uMaxZ == kSameAsXY)
            uMaxZ_ = uMax;
        else
            detail::requirePositive("u_max_z", uMaxZ);

        const int n = static_cast<int>(samples);
        const int nz = dim == 3 ? n : 0;
        const double dn = static_cast<double>(n);
        for (int ix = -n; ix <= n; ++ix)
            for (int iy = -n; iy <= n; ++iy)
                for (int iz = -nz; iz <= nz; ++iz)
                {
                    grid_.emplace_back(ix, iy, iz);
                    // coordinate * bound / n, computed so that the ends are exactly +-bound.
                    inputs_.emplace_back(uMax_ * ix / dn, uMax_ * iy / dn, dim == 3 ? uMaxZ_ * iz / dn : 0.0);
                }
    }

    ControlSet ControlSet::withYaw(double yawRateMax, unsigned int yawSamples, double tau) const
    {
        constexpr double kTwoPi = 6.283185307179586476925;
        if (hasYaw())
            throw std::invalid_argument("flatlattice: the control set has yaw-rate inputs already");
        detail::requirePositive("yaw_rate_max", yawRateMax);
        detail::requireRange("yaw_samples", yawSamples, 1, kMaxSamples);
        detail::requirePositive("tau", tau);
        const double perTurn = kTwoPi * yawSamples / (yawRateMax * tau);
        const double whole = std::round(perTurn);
        const double n = std::abs(perTurn - whole) <= 1e-9 * whole ? whole : std::ceil(perTurn);
        if (!(n > 2.0 * yawSamples) || !(n < 1e15))
            detail::fail("yaw_rate_max * tau", "below pi (a yaw-rate input turns less than half a turn per primitive)",
                         yawRateMax * tau);
        ControlSet out = *this;
        out.yawTurn_ = static_cast<long long>(n);
        out.yawStep_ = kTwoPi / (n * tau);
        out.yawRateMax_ = out.yawStep_ * yawSamples;
        out.yawSamples_ = yawSamples;
        out.inputs_.clear();
        out.grid_.clear();
        const int m = static_cast<int>(yawSamples);
        for (std::size_t i = 0; i < inputs_.size(); ++i)
            for (int iw = -m; iw <= m; ++iw)
            {
                out.inputs_.push_back(inputs_[i]);
                out.grid_.push_back(grid_[i]);
                out.yawGrid_.push_back(iw);
                out.yawRates_.push_back(out.yawStep_ * iw);
            }
        return out;
    }

    Vec3 ControlSet::step() const
    {
        const double dn = static_cast<double>(n_);
        return {uMax_ / dn, uMax_ / dn, dim_ == 3 ? uMaxZ_ / dn : 0.0};
    }
}  // namespace flatlattice
