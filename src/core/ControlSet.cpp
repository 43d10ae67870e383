#include "flatlattice/core/ControlSet.h"

#include "core/Validate.h"

#include <limits>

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

    Vec3 ControlSet::step() const
    {
        const double dn = static_cast<double>(n_);
        return {uMax_ / dn, uMax_ / dn, dim_ == 3 ? uMaxZ_ / dn : 0.0};
    }
}  // namespace flatlattice
