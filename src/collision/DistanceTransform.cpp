#include "collision/DistanceTransform.h"

#include <algorithm>
#include <limits>

namespace flatlattice::detail
{
    namespace
    {
        /// Squared distance transform of one row (Felzenszwalb and Huttenlocher): out[q] =
        /// min_p (q - p)^2 + f[p]. v, z are scratch of size n and n + 1.
        void transformRow(const double *f, std::size_t n, double *out, std::size_t *v, double *z)
        {
            std::size_t k = 0;
            v[0] = 0;
            z[0] = -std::numeric_limits<double>::infinity();
            z[1] = std::numeric_limits<double>::infinity();
            auto intersection = [&](std::size_t q, std::size_t p)
            {
                const double dq = static_cast<double>(q), dp = static_cast<double>(p);
                return ((f[q] + dq * dq) - (f[p] + dp * dp)) / (2.0 * dq - 2.0 * dp);
            };
            for (std::size_t q = 1; q < n; ++q)
            {
                double s = intersection(q, v[k]);
                while (s <= z[k])  // z[0] = -infinity ends the loop at k = 0
                {
                    --k;
                    s = intersection(q, v[k]);
                }
                ++k;
                v[k] = q;
                z[k] = s;
                z[k + 1] = std::numeric_limits<double>::infinity();
            }
            k = 0;
            for (std::size_t q = 0; q < n; ++q)
            {
                while (z[k + 1] < static_cast<double>(q))
                    ++k;
                const double d = static_cast<double>(q) - static_cast<double>(v[k]);
                out[q] = d * d + f[v[k]];
            }
        }
    }  // namespace

    void squaredBoxGapTransform(std::vector<double> &d, const std::array<std::size_t, 3> &n)
    {
        const std::size_t longest = std::max({n[0], n[1], n[2]});
        std::vector<double> f(longest), out(longest), z(longest + 1);
        std::vector<std::size_t> v(longest);
        const std::array<std::size_t, 3> stride{{1, n[0], n[0] * n[1]}};
        for (int axis = 0; axis < 3; ++axis)
        {
            const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            for (std::size_t i1 = 0; i1 < n[a1]; ++i1)
                for (std::size_t i2 = 0; i2 < n[a2]; ++i2)
                {
                    const std::size_t base = i1 * stride[a1] + i2 * stride[a2];
                    // dilate by one voxel first: min over |c - c'| <= 1 (the gap between voxel boxes
                    // c and c' along this axis is max(0, |c - c'| - 1))
                    for (std::size_t q = 0; q < n[axis]; ++q)
                    {
                        double m = d[base + q * stride[axis]];
                        if (q > 0)
                            m = std::min(m, d[base + (q - 1) * stride[axis]]);
                        if (q + 1 < n[axis])
                            m = std::min(m, d[base + (q + 1) * stride[axis]]);
                        f[q] = m;
                    }
                    transformRow(f.data(), n[axis], out.data(), v.data(), z.data());
                    for (std::size_t q = 0; q < n[axis]; ++q)
                        d[base + q * stride[axis]] = out[q];
                }
        }
    }
}  // namespace flatlattice::detail
