#include "flatlattice/collision/OccupancyGrid.h"

#include "collision/DistanceTransform.h"
#include "core/Files.h"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace flatlattice
{
    namespace
    {
        [[noreturn]] void fail(const std::string &path, const std::string &what)
        {
            throw std::runtime_error("flatlattice: occupancy map " + path + ": " + what);
        }

        Vec3 readVector(const YAML::Node &n, const std::string &path, const char *key, unsigned int dim)
        {
            if (!n.IsSequence() || n.size() != dim)
                fail(path, std::string("\"") + key + "\" must be a list of " + std::to_string(dim) + " numbers");
            Vec3 v = Vec3::Zero();
            for (unsigned int i = 0; i < dim; ++i)
            {
                v[i] = n[i].as<double>();
                if (!std::isfinite(v[i]))
                    fail(path, std::string("\"") + key + "\" must be finite");
            }
            return v;
        }
        /// Where the last entry's data list begins: its '[' after a "- data:" at the start of a line.
        std::size_t fastDataBegin(const std::string &text)
        {
            const std::size_t key = text.rfind("- data:");
            if (key == std::string::npos || (key > 0 && text[key - 1] != '\n'))
                return std::string::npos;
            const std::size_t open = text.find_first_not_of(" \t", key + 7);
            return open != std::string::npos && text[open] == '[' ? open : std::string::npos;
        }

        /// The integers of the last entry's data list when it is a flow list of plain decimal
        /// integers (as yaml-cpp reads them, within int) followed by nothing but blanks; else nothing.
        std::optional<std::vector<long long>> plainIntegerData(const std::string &text)
        {
            const std::size_t open = fastDataBegin(text);
            if (open == std::string::npos)
                return std::nullopt;
            const std::size_t close = text.find(']', open);
            if (close == std::string::npos || text.find_first_not_of(" \t\r\n", close + 1) != std::string::npos)
                return std::nullopt;
            std::vector<long long> values;
            values.reserve((close - open) / 2);
            std::size_t i = open + 1;
            auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
            while (true)
            {
                while (i < close && blank(text[i]))
                    ++i;
                if (i == close)
                    return values.empty() ? std::optional<std::vector<long long>>(values) : std::nullopt;
                bool negative = false;
                if (text[i] == '-')
                {
                    negative = true;
                    ++i;
                }
                const std::size_t first = i;
                long long v = 0;
                while (i < close && text[i] >= '0' && text[i] <= '9' && i - first < 10)
                    v = v * 10 + (text[i++] - '0');
                if (i == first || v > 2147483647LL || (i < close && text[i] >= '0' && text[i] <= '9'))
                    return std::nullopt;  // not a plain integer within int: yaml-cpp decides
                values.push_back(negative ? -v : v);
                while (i < close && blank(text[i]))
                    ++i;
                if (i == close)
                    return values;
                if (text[i] != ',')
                    return std::nullopt;
                ++i;
            }
        }
    }  // namespace

    OccupancyGrid OccupancyGrid::load(const std::string &path)
    {
        std::string text;
        try
        {
            text = detail::readWholeFile(path);
        }
        catch (const std::runtime_error &e)
        {
            fail(path, e.what());
        }
        // The data list is most of a map's bytes (159,001 cells in the corridor map): read a plain
        // flow list of decimal integers directly and give yaml-cpp the rest, with an empty list
        // in its place; anything else is left to yaml-cpp whole.
        std::optional<std::vector<long long>> fastData = plainIntegerData(text);
        YAML::Node root;
        try
        {
            root = YAML::Load(fastData ? text.substr(0, fastDataBegin(text)) + "[]" : text);
        }
        catch (const YAML::DeepRecursion &e)
        {
            // yaml-cpp bounds its recursion, but its message for it says "bad file"
            fail(path,
                 "nests collections deeper than the YAML reader allows (line " + std::to_string(e.mark.line + 1) + ")");
        }
        catch (const YAML::Exception &e)
        {
            fail(path, "malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                           std::to_string(e.mark.column + 1) + ": " + e.msg);
        }
        const char *keys[6] = {"start", "goal", "origin", "dim", "resolution", "data"};
        if (!root.IsSequence() || root.size() != 6)
            fail(path, "must be a sequence of six single-key maps (start, goal, origin, dim, resolution, data)");
        for (int i = 0; i < 6; ++i)
            if (!root[i].IsMap() || root[i].size() != 1 || !root[i][keys[i]])
                fail(path, "entry " + std::to_string(i) + " must be the single key \"" + keys[i] + "\"");
        OccupancyGrid g;
        try
        {
            const YAML::Node dimNode = root[3]["dim"];
            if (!dimNode.IsSequence() || (dimNode.size() != 2 && dimNode.size() != 3))
                fail(path, "\"dim\" must list 2 or 3 cell counts");
            g.dim_ = static_cast<unsigned int>(dimNode.size());
            for (unsigned int i = 0; i < g.dim_; ++i)
            {
                const long long c = dimNode[i].as<long long>();
                if (c < 1 || c > 100000)
                    fail(path, "\"dim\" entries must be in 1..100000");
                g.cells_[static_cast<int>(i)] = static_cast<int>(c);
            }
            g.start_ = readVector(root[0]["start"], path, "start", g.dim_);
            g.goal_ = readVector(root[1]["goal"], path, "goal", g.dim_);
            g.origin_ = readVector(root[2]["origin"], path, "origin", g.dim_);
            g.resolution_ = root[4]["resolution"].as<double>();
            if (!std::isfinite(g.resolution_) || g.resolution_ <= 0.0)
                fail(path, "\"resolution\" must be finite and > 0");
            const YAML::Node data = root[5]["data"];
            const std::size_t n = static_cast<std::size_t>(g.cells_.x()) * g.cells_.y() * g.cells_.z();
            if (fastData ? fastData->size() != n : !data.IsSequence() || data.size() != n)
                fail(path, "\"data\" must list " + std::to_string(n) + " cells");
            g.occupied_.resize(n);
            for (std::size_t i = 0; i < n; ++i)
                g.occupied_[i] = (fastData ? (*fastData)[i] : data[i].as<int>()) > 0 ? 1 : 0;
        }
        catch (const YAML::Exception &e)
        {
            fail(path, "wrong type at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
        }
        g.buildClearance();
        return g;
    }

    Vec3 OccupancyGrid::upper() const
    {
        Vec3 u = origin_;
        for (unsigned int i = 0; i < dim_; ++i)
            u[i] += cells_[static_cast<int>(i)] * resolution_;
        return u;
    }

    std::size_t OccupancyGrid::occupiedCount() const
    {
        std::size_t c = 0;
        for (unsigned char v : occupied_)
            c += v;
        return c;
    }

    long long OccupancyGrid::cellIndex(const Vec3 &p) const
    {
        std::size_t index = 0, stride = 1;
        for (unsigned int i = 0; i < dim_; ++i)
        {
            const double x = std::floor((p[i] - origin_[i]) / resolution_);
            if (!(x >= 0.0 && x < cells_[static_cast<int>(i)]))
                return -1;
            index += static_cast<std::size_t>(x) * stride;
            stride *= static_cast<std::size_t>(cells_[static_cast<int>(i)]);
        }
        return static_cast<long long>(index);
    }

    bool OccupancyGrid::blocked(const Vec3 &p) const
    {
        const long long index = cellIndex(p);
        return index < 0 || occupied_[static_cast<std::size_t>(index)] != 0;
    }

    double OccupancyGrid::clearanceBound(const Vec3 &p) const
    {
        const long long index = cellIndex(p);
        return index < 0 ? 0.0 : static_cast<double>(clearance_[static_cast<std::size_t>(index)]);
    }

    void OccupancyGrid::buildClearance()
    {
        const std::array<std::size_t, 3> n{{static_cast<std::size_t>(cells_.x()), static_cast<std::size_t>(cells_.y()),
                                            static_cast<std::size_t>(cells_.z())}};
        std::vector<double> d(occupied_.size(), detail::kFarCells);
        for (std::size_t i = 0; i < d.size(); ++i)
            if (occupied_[i] != 0)
                d[i] = 0.0;
        detail::squaredBoxGapTransform(d, n);
        clearance_.resize(d.size());
        for (std::size_t i = 0; i < d.size(); ++i)
        {
            // the outside of the grid is blocked too: the gap to the nearest edge, in cells
            std::size_t rest = i;
            double edge = detail::kFarCells;
            for (unsigned int a = 0; a < dim_; ++a)
            {
                const std::size_t c = rest % n[a];
                rest /= n[a];
                edge = std::min(edge, static_cast<double>(std::min(c, n[a] - 1 - c)));
            }
            const double cells = occupied_[i] != 0 ? 0.0 : std::min(std::sqrt(d[i]), edge);
            const double metres = cells * resolution_;
            float f = static_cast<float>(metres);
            if (static_cast<double>(f) > metres)
                f = std::nextafter(f, 0.0f);
            clearance_[i] = f;
        }
    }
}  // namespace flatlattice
