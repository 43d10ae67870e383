#include "flatlattice/collision/GridValidityChecker.h"

#include "flatlattice/core/Polynomial.h"
#include "flatlattice/ompl/FlatStateSpace.h"

#include "collision/SkipAhead.h"
#include "core/HashIndex.h"
#include "core/Roots.h"
#include "core/Validate.h"

#include <ompl/base/SpaceInformation.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <shared_mutex>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace flatlattice
{
    namespace
    {
        /// Default spacing of checked positions, in cells.
        constexpr double kDefaultSpacingCells = 0.5;
        /// Certified check: pieces are halved down to this radius (m); a path closer than this to a
        /// blocked cell counts as touching it (finer grazes cost many halvings and matter to nobody).
        constexpr double kSmallestPiece = 1e-6;
        constexpr int kMaxHalvings = 60;

        /// Footprint cache: the key's terms are rounded to displacements of this many metres over the
        /// primitive, so two primitives with one key differ by at most 5 of them per axis (the start's
        /// place in its cell and up to four derivative terms).
        constexpr double kFootprintQuantum = 1e-9;
        /// A footprint holds the cells within this distance of the path along every axis: the
        /// certified check's touching tolerance plus the key's rounding.
        constexpr double kFootprintDilation = kSmallestPiece + 10.0 * kFootprintQuantum;
        constexpr std::size_t kMaxFootprints = std::size_t{1} << 16;
        /// Key terms beyond this would not round exactly.
        constexpr double kMaxKeyTerm = 4.0e18;
        /// order, duration, the start's place in its cell (3), derivatives 1..k-1 and the input (4 x 3)
        using FootprintKey = std::array<long long, 2 + 3 + kMaxOrder * 3>;
        static_assert(std::tuple_size<FootprintKey>::value <= detail::kHashWeights, "a weight per word of the key");

        struct FootprintKeyHash
        {
            std::size_t operator()(const FootprintKey &k) const
            {
                return static_cast<std::size_t>(detail::hashWords(k.data(), k.size()));
            }
        };

        /// value / quantum rounded to the nearest integer; false when that is not representable.
        /// (Rounded inline: std::llround is a libm call, 17 per look-up; any deterministic rounding
        /// to the nearest integer makes a key.)
        bool keyTerm(double value, double quantum, long long &term)
        {
            const double x = value / quantum;
            if (!(std::abs(x) < kMaxKeyTerm))
                return false;
            term = x >= 0.0 ? static_cast<long long>(x + 0.5) : -static_cast<long long>(0.5 - x);
            return true;
        }

        /// The footprint key of `primitive` starting `place` above its cell's corner: each term
        /// rounded to kFootprintQuantum of displacement over the primitive. False when a term is
        /// not representable.
        bool footprintKey(const Primitive &primitive, const Vec3 &place, FootprintKey &key)
        {
            const unsigned int order = primitive.order();
            const double T = primitive.duration();
            key.fill(0);
            std::size_t k = 0;
            key[k++] = order;
            std::memcpy(&key[k++], &T, sizeof T);
            bool representable = true;
            for (unsigned int a = 0; a < 3; ++a)
                representable = keyTerm(place[a], kFootprintQuantum, key[k++]) && representable;
            double factorial = 1.0, power = 1.0;
            for (unsigned int m = 1; m <= order; ++m)
            {
                factorial *= m;
                power *= T;
                const Vec3 &value = m < order ? primitive.start().d[m] : primitive.input();
                for (unsigned int a = 0; a < 3; ++a)
                    representable = keyTerm(value[a], kFootprintQuantum * factorial / power, key[k++]) && representable;
            }
            return representable;
        }
    }  // namespace

    /// The cells a primitive meets, as offsets of the linear cell index from its start cell's.
    struct GridValidityChecker::Footprint : ShapeTokenData
    {
        std::vector<long long> offsets;  ///< linear index offsets of the cells, from the start cell's
        Eigen::Vector3i lo, hi;          ///< the cells' bounding box, in cell offsets
        double reach;                    ///< largest displacement of the path from its start, m
        /// the cell of the path's middle p(T/2), as an offset from the start cell (linear), and the
        /// largest displacement of the path from p(T/2), m
        long long middleOffset = 0;
        double middleReach = 0.0;
        std::array<long long, 3> place{};  ///< the key's terms of the start's place in its cell
    };

    /// The footprints (the cells a primitive meets, as offsets of the linear cell index from its
    /// start cell's), by shape and start place; and the keys seen once.
    struct GridValidityChecker::FootprintCache
    {
        using Footprint = GridValidityChecker::Footprint;

        explicit FootprintCache(const OccupancyGrid &grid)
          : strides{1, grid.cells().x(), static_cast<long long>(grid.cells().x()) * grid.cells().y()}
        {
        }

        /// The footprint of `primitive` whose start lies `place` (per axis, m) above its cell's lower
        /// corner, in cells of `res` m.
        std::unique_ptr<Footprint> compute(const Primitive &primitive, unsigned int dim, const Vec3 &place,
                                           double res) const;

        /// A cell offset (i, j, k) moves the grid's linear index by i + j nx + k nx ny.
        const std::array<long long, 3> strides;
        mutable std::shared_mutex mutex;
        /// The footprints and their keys, indexed by the keys' hashes: the planner's table
        /// (src/core/HashIndex.h) in place of std::unordered_map, so a look-up needs no division and
        /// follows no chained buckets
        struct Entry
        {
            FootprintKey key;
            std::unique_ptr<const Footprint> footprint;
        };
        std::vector<Entry> entries;
        detail::HashIndex index;
        const Footprint *find(const FootprintKey &key, std::uint64_t hash) const
        {
            const int id = index.find(hash, [&](int i) { return entries[static_cast<std::size_t>(i)].key == key; });
            return id < 0 ? nullptr : entries[static_cast<std::size_t>(id)].footprint.get();
        }
        /// The footprint of `key` (that of `primitive` at `place`), computed when it is not cached
        /// yet: at once, or when `onSecondSight`, only the second time the key is asked for (a shape
        /// seen once is checked uncached: lattices repeat theirs; other callers may not). Null when
        /// it is not (yet) computed. Entries are never removed, so a footprint outlives the lock.
        const Footprint *obtain(const FootprintKey &key, const Primitive &primitive, unsigned int dim,
                                const Vec3 &place, double res, bool onSecondSight);
        std::unordered_set<FootprintKey, FootprintKeyHash> seen;
    };

    const GridValidityChecker::FootprintCache::Footprint *GridValidityChecker::FootprintCache::obtain(
        const FootprintKey &key, const Primitive &primitive, unsigned int dim, const Vec3 &place, double res,
        bool onSecondSight)
    {
        const std::uint64_t hash = detail::hashWords(key.data(), key.size());
        {
            const std::shared_lock<std::shared_mutex> lock(mutex);
            if (const Footprint *footprint = find(key, hash))
                return footprint;
        }
        const std::unique_lock<std::shared_mutex> lock(mutex);
        if (const Footprint *footprint = find(key, hash))
            return footprint;
        if (entries.size() >= kMaxFootprints)
            return nullptr;
        if (onSecondSight)
        {
            if (seen.size() >= kMaxFootprints || seen.insert(key).second)
                return nullptr;
            seen.erase(key);
        }
        auto computed = compute(primitive, dim, place, res);
        for (unsigned int a = 0; a < 3; ++a)
            computed->place[a] = key[2 + a];
        const Footprint *footprint = computed.get();
        entries.push_back({key, std::move(computed)});
        index.insert(hash, static_cast<int>(entries.size() - 1));
        return footprint;
    }

    std::unique_ptr<GridValidityChecker::FootprintCache::Footprint> GridValidityChecker::FootprintCache::compute(
        const Primitive &primitive, unsigned int dim, const Vec3 &place, double res) const
    {
        const double T = primitive.duration(), d = kFootprintDilation;
        const Vec3 p0 = primitive.start().p();
        Vec3 lo, hi;
        primitive.range(0, lo, hi);
        // per axis: the path's height above the start cell's lower corner, y(t), of degree <= 4
        constexpr int kDegree = kMaxOrder;
        std::array<std::array<double, kDegree + 1>, 3> y{};
        auto height = [&](unsigned int a, double t)
        {
            double v = 0.0;
            for (int i = kDegree; i >= 0; --i)
                v = v * t + y[a][static_cast<std::size_t>(i)];
            return v;
        };
        std::vector<double> times{0.0, T};
        std::array<double, kDegree + 2> roots;  // room for degree + 2 (realRootsOf)
        double reach2 = 0.0;
        for (unsigned int a = 0; a < dim; ++a)
        {
            const std::vector<double> c = primitive.axisPolynomial(a, 0).coefficients();
            for (std::size_t i = 0; i < c.size() && i <= static_cast<std::size_t>(kDegree); ++i)
                y[a][i] = c[i];
            y[a][0] = place[a];
            const double ymin = lo[a] - p0[a] + place[a], ymax = hi[a] - p0[a] + place[a];
            reach2 += std::pow(std::max(p0[a] - lo[a], hi[a] - p0[a]), 2);
            // the extrema, then every crossing of a dilated cell face m res -/+ d
            std::array<double, kDegree> dy{};
            for (int i = 0; i < kDegree; ++i)
                dy[static_cast<std::size_t>(i)] = static_cast<double>(i + 1) * y[a][static_cast<std::size_t>(i) + 1];
            std::size_t n = realRootsOf(dy.data(), kDegree - 1, 0.0, T, roots.data());
            times.insert(times.end(), roots.begin(), roots.begin() + static_cast<std::ptrdiff_t>(n));
            const long long first = static_cast<long long>(std::floor((ymin - d) / res));
            const long long last = static_cast<long long>(std::floor((ymax + d) / res)) + 1;
            for (long long m = first; m <= last; ++m)
                for (double b : {static_cast<double>(m) * res - d, static_cast<double>(m) * res + d})
                {
                    if (b < ymin || b > ymax)
                        continue;
                    std::array<double, kDegree + 1> cb = y[a];
                    cb[0] -= b;
                    n = realRootsOf(cb.data(), kDegree, 0.0, T, roots.data());
                    times.insert(times.end(), roots.begin(), roots.begin() + static_cast<std::ptrdiff_t>(n));
                }
        }
        std::sort(times.begin(), times.end());
        times.erase(std::unique(times.begin(), times.end()), times.end());
        // Between consecutive times no axis crosses a dilated face, so the cells met are those at
        // the times and at the middles between them: each instant's cells as a box, then the union
        // of the boxes marked on a grid over their bounding box (in the order x, y, z).
        struct Box
        {
            Eigen::Vector3i from, to;
        };
        std::vector<Box> boxes;
        boxes.reserve(2 * times.size());
        auto addCellsAt = [&](double t)
        {
            Box box{Eigen::Vector3i::Zero(), Eigen::Vector3i::Zero()};
            for (unsigned int a = 0; a < dim; ++a)
            {
                const double v = height(a, t);
                // cell n (dilated) holds v when n res - d <= v <= (n + 1) res + d
                box.from[a] = static_cast<int>(std::ceil((v - d) / res - 1.0));
                box.to[a] = static_cast<int>(std::floor((v + d) / res));
            }
            boxes.push_back(box);
        };
        for (std::size_t i = 0; i < times.size(); ++i)
        {
            addCellsAt(times[i]);
            if (i + 1 < times.size())
                addCellsAt(0.5 * (times[i] + times[i + 1]));
        }
        Eigen::Vector3i from = boxes.front().from, to = boxes.front().to;
        for (const Box &box : boxes)
        {
            from = from.cwiseMin(box.from);
            to = to.cwiseMax(box.to);
        }
        const Eigen::Vector3i size = to - from + Eigen::Vector3i::Ones();
        std::vector<char> met(static_cast<std::size_t>(size.x()) * static_cast<std::size_t>(size.y()) *
                                  static_cast<std::size_t>(size.z()),
                              0);
        auto at = [&](int i, int j, int k)
        {
            return (static_cast<std::size_t>(i - from.x()) * static_cast<std::size_t>(size.y()) +
                    static_cast<std::size_t>(j - from.y())) *
                       static_cast<std::size_t>(size.z()) +
                   static_cast<std::size_t>(k - from.z());
        };
        for (const Box &box : boxes)
            for (int i = box.from.x(); i <= box.to.x(); ++i)
                for (int j = box.from.y(); j <= box.to.y(); ++j)
                    for (int k = box.from.z(); k <= box.to.z(); ++k)
                        met[at(i, j, k)] = 1;
        auto footprint = std::make_unique<Footprint>();
        footprint->lo = to;
        footprint->hi = from;
        for (int i = from.x(); i <= to.x(); ++i)
            for (int j = from.y(); j <= to.y(); ++j)
                for (int k = from.z(); k <= to.z(); ++k)
                    if (met[at(i, j, k)] != 0)
                    {
                        const Eigen::Vector3i cell(i, j, k);
                        footprint->lo = footprint->lo.cwiseMin(cell);
                        footprint->hi = footprint->hi.cwiseMax(cell);
                        footprint->offsets.push_back(cell.x() * strides[0] + cell.y() * strides[1] +
                                                     cell.z() * strides[2]);
                    }
        footprint->reach = std::sqrt(reach2);
        // the same from the middle, about half the reach: a second look-up that clears many
        // primitives the start's clearance does not
        double middle2 = 0.0;
        for (unsigned int a = 0; a < dim; ++a)
        {
            const double ym = height(a, 0.5 * T);  // the middle's height above the start cell's corner
            const double pm = p0[a] - place[a] + ym;
            middle2 += std::pow(std::max(pm - lo[a], hi[a] - pm), 2);
            footprint->middleOffset += static_cast<long long>(std::floor(ym / res)) * strides[a];
        }
        footprint->middleReach = std::sqrt(middle2);
        return footprint;
    }

    GridValidityChecker::GridValidityChecker(const ompl::base::SpaceInformationPtr &si,
                                             std::shared_ptr<const OccupancyGrid> grid,
                                             const GridCheckSettings &settings)
      : ompl::base::StateValidityChecker(si), grid_(std::move(grid))
    {
        if (!grid_)
            throw std::invalid_argument("flatlattice: GridValidityChecker needs a grid (got null)");
        detail::requireNonNegative("GridCheckSettings::spacing", settings.spacing);
        const unsigned int dim = flatDimensionOf(si->getStateSpace().get());
        if (dim != grid_->dim())
            throw std::invalid_argument(
                "flatlattice: GridValidityChecker needs a state space of the grid's dimension " +
                std::to_string(grid_->dim()) + " (got '" + si->getStateSpace()->getName() + "', spatial dimension " +
                std::to_string(dim) + ")");
        spacing_ = settings.spacing > 0.0 ? settings.spacing : kDefaultSpacingCells * grid_->resolution();
        certified_ = settings.certified;
        if (certified_ && settings.footprintCache)
            cache_ = std::make_unique<FootprintCache>(*grid_);
        specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::BOUNDED_APPROXIMATE;
    }

    GridValidityChecker::~GridValidityChecker() = default;

    std::size_t GridValidityChecker::footprintCount() const
    {
        if (!cache_)
            return 0;
        const std::shared_lock<std::shared_mutex> lock(cache_->mutex);
        return cache_->entries.size();
    }

    bool GridValidityChecker::locate(const Vec3 &p0, Start &start) const
    {
        const OccupancyGrid &g = *grid_;
        const double res = g.resolution();
        start = Start();
        for (unsigned int a = 0; a < g.dim(); ++a)
        {
            const double x = (p0[a] - g.origin()[a]) / res;
            const double c = std::floor(x);
            if (!(c >= 0.0 && c < g.cells()[static_cast<int>(a)]))
                return false;  // outside the grid (or not finite)
            start.cell[a] = static_cast<int>(c);
            start.place[a] = (x - c) * res;
            start.base += static_cast<std::size_t>(start.cell[a]) * static_cast<std::size_t>(cache_->strides[a]);
        }
        return true;
    }

    std::optional<bool> GridValidityChecker::cachedCheck(const Primitive &primitive) const
    {
        Start start;
        FootprintKey key;
        if (!locate(primitive.start().p(), start) || !footprintKey(primitive, start.place, key))
            return std::nullopt;  // the uncached check answers
        const Footprint *footprint =
            cache_->obtain(key, primitive, grid_->dim(), start.place, grid_->resolution(), true);
        if (footprint == nullptr)
            return std::nullopt;
        return footprintFree(*footprint, start);
    }

    bool GridValidityChecker::footprintFree(const Footprint &footprint, const Start &start) const
    {
        const OccupancyGrid &g = *grid_;
        if (g.clearanceAt(start.base) > footprint.reach + kFootprintDilation)
            return true;
        for (unsigned int a = 0; a < g.dim(); ++a)
            if (start.cell[a] + footprint.lo[a] < 0 ||
                start.cell[a] + footprint.hi[a] >= g.cells()[static_cast<int>(a)])
                return false;  // a cell of the footprint lies outside the grid
        // (the middle's cell is one of the footprint's, so within the grid)
        if (g.clearanceAt(static_cast<std::size_t>(static_cast<long long>(start.base) + footprint.middleOffset)) >
            footprint.middleReach + kFootprintDilation)
            return true;
        for (long long offset : footprint.offsets)
            if (g.occupiedAt(static_cast<std::size_t>(static_cast<long long>(start.base) + offset)))
                return false;
        return true;
    }

    ShapeToken GridValidityChecker::shapeToken(const Primitive &primitive) const
    {
        if (!cache_)
            return nullptr;
        Start start;
        FootprintKey key;
        if (!locate(primitive.start().p(), start) || !footprintKey(primitive, start.place, key))
            return nullptr;
        return cache_->obtain(key, primitive, grid_->dim(), start.place, grid_->resolution(), false);
    }

    std::optional<bool> GridValidityChecker::isTranslatedValid(ShapeToken token, const Vec3 &p0) const
    {
        if (token == nullptr || !cache_)
            return std::nullopt;
        const auto &footprint = *static_cast<const Footprint *>(token);
        Start start;
        if (!locate(p0, start))
            return std::nullopt;
        for (unsigned int a = 0; a < grid_->dim(); ++a)
        {
            long long term = 0;
            if (!keyTerm(start.place[a], kFootprintQuantum, term) || term != footprint.place[a])
                return std::nullopt;  // another place in the cell: another footprint
        }
        return footprintFree(footprint, start);
    }

    bool GridValidityChecker::isValid(const ompl::base::State *state) const
    {
        if (!si_->satisfiesBounds(state))
            return false;
        const Vec3 p = readFlatState(si_->getStateSpace().get(), state).p();
        return p.allFinite() && !grid_->blocked(p);
    }

    double GridValidityChecker::clearance(const ompl::base::State *state) const
    {
        return grid_->clearanceBound(readFlatState(si_->getStateSpace().get(), state).p());
    }

    double GridValidityChecker::distanceWithin(const Vec3 &p, double r) const
    {
        const OccupancyGrid &g = *grid_;
        const unsigned int dim = g.dim();
        const double res = g.resolution();
        const Vec3 lo = g.origin(), hi = g.upper();
        double best = std::numeric_limits<double>::infinity();
        for (unsigned int a = 0; a < dim; ++a)
        {
            if (!(p[a] >= lo[a] && p[a] <= hi[a]))
                return 0.0;  // outside (or not finite)
            best = std::min({best, p[a] - lo[a], hi[a] - p[a]});
        }
        // the cells that meet the box [p - r, p + r]: at most 2 per axis while r is below a cell
        Eigen::Vector3i first = Eigen::Vector3i::Zero(), last = Eigen::Vector3i::Zero();
        for (unsigned int a = 0; a < dim; ++a)
        {
            first[a] = static_cast<int>(std::floor((p[a] - r - lo[a]) / res));
            last[a] = static_cast<int>(std::floor((p[a] + r - lo[a]) / res));
        }
        double best2 = best * best;
        for (int i = first[0]; i <= last[0]; ++i)
            for (int j = first[1]; j <= last[1]; ++j)
                for (int k = first[2]; k <= last[2]; ++k)
                {
                    const Vec3 cell(i, j, k);
                    Vec3 centre = lo + (cell.array() + 0.5).matrix() * res;
                    if (dim == 2)
                        centre.z() = 0.0;
                    if (!g.blocked(centre))
                        continue;
                    double d2 = 0.0;  // squared distance from p to the cell's closed box
                    for (unsigned int a = 0; a < dim; ++a)
                    {
                        const double c0 = lo[a] + cell[a] * res, c1 = c0 + res;
                        const double gap = std::max({c0 - p[a], 0.0, p[a] - c1});
                        d2 += gap * gap;
                    }
                    best2 = std::min(best2, d2);
                }
        return std::sqrt(best2);
    }

    bool GridValidityChecker::pieceFree(const Primitive &primitive, double t0, double t1, double speed, int depth) const
    {
        const double tm = 0.5 * (t0 + t1);
        const Vec3 pm = primitive.derivative(0, tm);
        const double r = 0.5 * speed * (t1 - t0);  // every point of the piece is this close to pm
        if (grid_->clearanceBound(pm) > r + kSmallestPiece)
            return true;
        return pieceFreeNear(primitive, t0, t1, pm, r, speed, depth);
    }

    bool GridValidityChecker::pieceFreeNear(const Primitive &primitive, double t0, double t1, const Vec3 &pm, double r,
                                            double speed, int depth) const
    {
        const double tm = 0.5 * (t0 + t1);
        // free when every point is farther than 1 um from the blocked cells (the piece's ends are
        // exactly r from pm: a piece ending on a cell's face must not pass by rounding)
        const double d = distanceWithin(pm, r + kSmallestPiece);
        if (d > r + kSmallestPiece)
            return true;
        // in or on a blocked cell, or grazing one closer than 1 um (rounding puts lattice paths
        // along cell faces a few 1e-16 m off them: those touch)
        if (d <= kSmallestPiece || r < kSmallestPiece || depth >= kMaxHalvings)
            return false;
        return pieceFree(primitive, t0, tm, speed, depth + 1) && pieceFree(primitive, tm, t1, speed, depth + 1);
    }

    bool GridValidityChecker::isPrimitiveValid(const Primitive &primitive) const
    {
        if (cache_)
            if (const std::optional<bool> answer = cachedCheck(primitive))
                return *answer;
        const double T = primitive.duration();
        const double speed = primitive.order() == 1 ? primitive.input().norm() : primitive.maxNorm(1);
        const unsigned int n = std::max(1u, static_cast<unsigned int>(std::ceil(speed * T / spacing_)));
        const double step = speed * T / n;
        if (certified_)
        {
            if (!(speed > 0.0))  // at rest: a point, touching what lies within 1 um, as a moving piece
                return speed == 0.0 && distanceWithin(primitive.derivative(0, 0.0), kSmallestPiece) > kSmallestPiece;
            for (unsigned int i = 0; i < n;)
            {
                const double t0 = T * i / n, t1 = T * (i + 1) / n;
                const Vec3 pm = primitive.derivative(0, 0.5 * (t0 + t1));
                const double clear = grid_->clearanceBound(pm) - 0.5 * step - kSmallestPiece;
                if (clear > 0.0)
                {
                    // piece j's points lie within (j - i) step + step / 2 of pm: free while that is
                    // below the bound
                    i += detail::instantsToAdvance(clear, step, n);
                    continue;
                }
                // the bound at pm did not clear the piece: straight to the exact distance
                if (!pieceFreeNear(primitive, t0, t1, pm, 0.5 * step, speed, 0))
                    return false;
                ++i;
            }
            return true;
        }
        for (unsigned int i = 0; i <= n;)
        {
            const Vec3 p = primitive.derivative(0, T * i / n);
            const double clear = grid_->clearanceBound(p);
            if (clear <= 0.0)
            {
                // blocked, or a free cell that touches an occupied one
                if (grid_->blocked(p))
                    return false;
                ++i;
                continue;
            }
            if (step <= 0.0)
                break;
            i += detail::instantsToAdvance(clear, step, n);  // later instants nearer than clear are free too
        }
        return true;
    }
}  // namespace flatlattice
