/// @file OccupancyGrid.h
/// @brief The authors' occupancy-map format (motion_primitive_library's `data/*.yaml`), 2-D and 3-D.
#pragma once

#include "flatlattice/core/Types.h"

#include <string>
#include <vector>

namespace flatlattice
{
    /// @brief A uniform occupancy grid: cell i covers origin + [i, i+1) * resolution per axis.
    ///
    /// Reads the authors' YAML: a sequence of single-key maps read by position, `start`, `goal`,
    /// `origin`, `dim`, `resolution`, `data` (x fastest). A value > 0 is occupied; 0 and -1
    /// (unknown) are free, as in their reader. Immutable after loading; queries are thread-safe.
    /// Points of the plane (2-D grids) use x and y only.
    class OccupancyGrid
    {
    public:
        /// @throws std::runtime_error naming the file and what is wrong
        static OccupancyGrid load(const std::string &path);

        unsigned int dim() const { return dim_; }
        const Vec3 &origin() const { return origin_; }
        double resolution() const { return resolution_; }
        const Eigen::Vector3i &cells() const { return cells_; }
        /// The upper corner of the grid.
        Vec3 upper() const;
        /// The start and goal stored in the file.
        const Vec3 &start() const { return start_; }
        const Vec3 &goal() const { return goal_; }
        std::size_t occupiedCount() const;

        /// True when p lies in an occupied cell or outside the grid.
        bool blocked(const Vec3 &p) const;
        /// A lower bound on the distance from p to the blocked region (occupied cells and the
        /// outside of the grid), 0 when p is blocked: the gap between p's cell and the nearest
        /// occupied cell or the grid's edge (a box-gap distance transform built by load()).
        double clearanceBound(const Vec3 &p) const;
        /// By cell: `index` is x + cells.x (y + cells.y z), below cells.prod().
        bool occupiedAt(std::size_t index) const { return occupied_[index] != 0; }
        /// clearanceBound() of every point of the cell `index`.
        double clearanceAt(std::size_t index) const { return static_cast<double>(clearance_[index]); }

    private:
        unsigned int dim_ = 2;
        Vec3 origin_ = Vec3::Zero(), start_ = Vec3::Zero(), goal_ = Vec3::Zero();
        double resolution_ = 1.0;
        Eigen::Vector3i cells_ = Eigen::Vector3i::Ones();
        std::vector<unsigned char> occupied_;
        std::vector<float> clearance_;  // per cell, metres, rounded down

        void buildClearance();
        /// Index of p's cell, or -1 outside the grid.
        long long cellIndex(const Vec3 &p) const;
    };
}  // namespace flatlattice
