/// @file FlightLoop.h
/// @brief A simulated flight through a map that a sensor reveals as the vehicle flies: a
/// receding-horizon loop of LatticePlanner plans, each committed only with a braking tail inside
/// known free space (doc/flight.md).
#pragma once

#include "flatlattice/collision/Obstacles.h"
#include "flatlattice/core/Primitive.h"
#include "flatlattice/core/Trajectory.h"
#include "flatlattice/io/Scene.h"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace flatlattice
{
    /// Settings of flyScene (each with its unit and default).
    struct FlightLoopSettings
    {
        /// The sensor's range, metres, > 0: obstacles within this distance of a scan position are
        /// revealed. +infinity: the whole scene is known from the start (default 6).
        double sensorRange = 6.0;
        /// Seconds of flight between two scans, > 0 and at most replanPeriod (default 0.05).
        double sensorPeriod = 0.05;
        /// Seconds between two plans, > 0 (default 0.2). A plan made at t starts from where the
        /// vehicle will be at t + replanPeriod, when it is ready (or at the next node of the plan
        /// being flown), and is flown until the next plan's start, or brakes before it.
        double replanPeriod = 0.2;
        /// Wall-clock seconds a plan may take, > 0; 0 means replanPeriod (default 0). +infinity:
        /// no limit (plans end by planExpansions or the planner's own max_expansions).
        double planTimeLimit = 0.0;
        /// The planner's max_expansions per plan; 0 keeps the scene's (default 0).
        unsigned int planExpansions = 0;
        /// Seconds of flight after which the loop gives up, > 0 (default 120).
        double maxFlightTime = 120.0;
        /// Plans in a row that commit nothing while the vehicle is at rest before the loop gives
        /// up, >= 1 (default 25).
        unsigned int maxStalls = 25;
        /// Plan reuse: the flight's LatticePlanner has reuse_solution on (LatticePlanner::
        /// setReuseSolution), and plans start at a node of the plan being flown where they can:
        /// while the rest of the last plan holds against what is revealed, it is the new plan and no
        /// search runs (default true). The map only gains obstacles, so at epsilon 1 the rest of a
        /// lattice-optimal plan stays optimal from its node.
        bool reusePlans = true;
        /// With reusePlans: also search from scratch at every reused plan and record its time and
        /// cost (ReplanRecord::scratchTime, scratchCost), to measure the reuse (default false).
        bool compareWithScratch = false;
    };

    /// How a flight ended.
    enum class FlightStatus
    {
        /// the committed trajectory runs into the goal region, or comes to rest inside it
        Reached,
        /// the goal is revealed in collision, or a search from rest is exhausted (no path exists
        /// on the lattice past what is known)
        GoalUnreachable,
        /// FlightLoopSettings::maxStalls plans in a row at rest committed nothing, or a moving start
        /// has no braking tail inside what the first scan knows
        Stuck,
        /// FlightLoopSettings::maxFlightTime passed
        TimeUp
    };

    /// "reached", "goal unreachable", "stuck", "time up".
    std::string toString(FlightStatus status);

    /// One plan of the loop.
    struct ReplanRecord
    {
        double t = 0.0;  ///< flight time at which planning starts, seconds
        /// Flight time the plan starts from: t + T, or the first node at or after it of the plan
        /// being flown (so that the plan can be reused)
        double start = 0.0;
        double planningTime = 0.0;  ///< wall-clock seconds of the plan
        /// Wall-clock seconds to build the revealed obstacles' structures for the plan (0 when
        /// nothing new was revealed); not part of planningTime
        double mapTime = 0.0;
        std::uint64_t expansions = 0;
        /// the planner's status ("Exact solution", "Search exhausted", ...), "Reused", "Invalid start"
        /// (the start fails the planner's state check: no plan) or "goal in collision"
        std::string status;
        bool committed = false;        ///< part of the plan became the committed trajectory
        bool committedToGoal = false;  ///< all of it did (it arrives in the goal region)
        std::size_t revealed = 0;      ///< obstacle elements (points, triangles, shapes, cubes) known when planning
        bool reused = false;           ///< the plan being flown was kept (FlightLoopSettings::reusePlans)
        /// The plan's cost (|u|^2 + rho) tau; NaN when there is none
        double cost = std::numeric_limits<double>::quiet_NaN();
        /// A reused plan with FlightLoopSettings::compareWithScratch: the fresh search's
        /// wall-clock time and cost (NaN when it found no plan or did not run)
        double scratchTime = std::numeric_limits<double>::quiet_NaN();
        double scratchCost = std::numeric_limits<double>::quiet_NaN();
    };

    /// What was committed at one plan: from `from` on, the trajectory follows `primitives`,
    /// which end at rest (a braking tail) or at the goal. Verified at commit time against the
    /// obstacles revealed by the first `scans` scans and inside the space they make known.
    struct Commitment
    {
        double planStart = 0.0;  ///< flight time at which the plan started (what was known then)
        double from = 0.0;       ///< flight time at which the committed part starts (ReplanRecord::start)
        std::size_t scans = 0;   ///< scans known at planStart
        std::vector<Primitive> primitives;
        bool toGoal = false;
    };

    /// @brief Space the sensor has not proven free: everything farther than range from every scan
    /// position, as Obstacles.
    ///
    /// A body touches it unless it lies wholly inside one ball of radius `range` about a scan
    /// position (a conservative answer: a body inside the union of several balls but inside none
    /// counts as touching). So a body that touches no revealed obstacle and not this set touches
    /// no obstacle at all: every obstacle point near it is within range of a scan, hence revealed.
    class UnknownSpace : public Obstacles
    {
    public:
        /// @throws std::invalid_argument for a range not > 0 or a position that is not finite
        UnknownSpace(std::vector<Vec3> scans, double range);
        bool collides(const EllipsoidBody &body, const BodyPose &pose, double margin = 0.0) const override;
        double clearanceBound(const Vec3 &q) const override;
        /// A lower bound: the depth of the body inside its deepest ball.
        double distance(const EllipsoidBody &body, const BodyPose &pose) const override;
        bool hasExactDistance() const override { return false; }
        std::string describe() const override;
        const std::vector<Vec3> &scans() const { return scans_; }

    private:
        /// max over scans of (range - |q - s|): how deep q lies in its deepest ball
        double depth(const Vec3 &q) const;
        std::vector<Vec3> scans_;
        double range_;
    };

    /// @brief The sensor: reveals a scene's obstacles within range of scan positions, accumulated.
    ///
    /// A point cloud is revealed point by point, a mesh triangle by triangle, an octomap leaf by
    /// leaf and a 3-D occupancy map cell by cell (each as its cube), and a box, cylinder or sphere
    /// whole, each once its nearest point lies within range of a scan. The revealed cubes of one
    /// resolution form an OctoMap (FclObstacles::addOctomapCells) that a body touches exactly
    /// where it touches one of them. With an infinite range every obstacle is known from the start and
    /// obstacles() is the scene's own. The scene must outlive the model (it is read, not copied).
    class SensorModel
    {
    public:
        /// @throws std::invalid_argument for a range not > 0, a scene without a body (a point
        /// robot in a 2-D occupancy map), or, with a finite range, an octomap or occupancy map
        /// entry without cubes (a scene built in code that did not fill them) or cubes that
        /// FclObstacles::addOctomapCells would refuse (FclObstacles::checkOctomapCells: off their
        /// grid, or more than 2^24 grid cells at one resolution), naming it
        SensorModel(const Scene &scene, double range);
        ~SensorModel();
        SensorModel(const SensorModel &) = delete;
        SensorModel &operator=(const SensorModel &) = delete;

        /// A scan at `position`: reveals what lies within range. Returns true if anything new was.
        bool scan(const Vec3 &position);
        /// Every scan position so far, in order.
        const std::vector<Vec3> &scans() const { return scans_; }
        /// The revealed obstacles (rebuilt after a scan revealed something; an empty group when
        /// nothing is). Share it as const: the next call may build a new one.
        std::shared_ptr<ObstacleGroup> obstacles();
        /// Points, triangles, shapes and cubes revealed so far.
        std::size_t revealedCount() const;
        const std::vector<Vec3> &revealedPoints() const { return points_; }
        /// Revealed mesh triangles, three vertices each.
        const std::vector<Vec3> &revealedTriangles() const { return triangles_; }
        /// Indices into Scene::obstacleEntries of the revealed shapes.
        const std::vector<std::size_t> &revealedShapes() const { return shapes_; }
        /// Revealed octomap leaves and occupancy-map cells.
        const std::vector<OccupiedCell> &revealedCells() const { return cubes_; }
        double range() const { return range_; }

    private:
        struct Index;
        const Scene &scene_;
        double range_;
        std::vector<Vec3> scans_;
        std::vector<Vec3> points_, triangles_;
        std::vector<std::size_t> shapes_;
        std::vector<OccupiedCell> cubes_;
        std::vector<double> cubeResolutions_;  ///< the grid of each of cubes_
        std::unique_ptr<Index> index_;
        std::shared_ptr<ObstacleGroup> built_;
        bool dirty_ = true;
    };

    /// @brief The inputs that bring a state of order k to rest (derivatives 1..k-1 zero) in k - 1
    /// primitives of `tau` seconds each, the unique such choice; none for order 1.
    /// @throws std::invalid_argument as Primitive does, or for tau not finite and > 0
    std::vector<Primitive> brakingPrimitives(const FlatState &start, double tau, unsigned int order, unsigned int dim);

    /// The result of flyScene.
    struct FlightResult
    {
        FlightStatus status = FlightStatus::TimeUp;
        std::string reason;  ///< one sentence on how the flight ended
        /// Everything flown, from the start to rest (or to the goal and a braking tail)
        Trajectory executed{3, 3, FlatState{}};
        /// Flight time at which the executed trajectory first lies in the goal region, to 1 ms
        /// (Reached only; NaN otherwise).
        double goalTime = std::numeric_limits<double>::quiet_NaN();
        std::vector<ReplanRecord> replans;
        std::vector<Commitment> commitments;
        /// Each plan with the flight time it starts from (ReplanRecord::start), in order; a failed
        /// plan adds none.
        std::vector<std::pair<double, Trajectory>> plans;
        std::vector<Vec3> scans;  ///< scan positions
        std::vector<Vec3> revealedPoints, revealedTriangles;
        std::vector<std::size_t> revealedShapes;
        std::vector<OccupiedCell> revealedCells;  ///< octomap leaves and occupancy-map cells
    };

    /// A trajectory against a scene's obstacles at fixed steps.
    struct DenseClearance
    {
        /// The first sampled instant at which the body touches an obstacle; negative when none does.
        double firstContact = -1.0;
        /// The least distance from the body to the obstacles over the samples (a lower bound where
        /// the obstacles' distance is one; +infinity without obstacles).
        double minClearance = std::numeric_limits<double>::infinity();
        bool collisionFree() const { return firstContact < 0.0; }
    };

    /// @brief The body along `trajectory` at t = 0, dt, 2 dt, ... and its end, posed as the
    /// certified check poses it (z_B from the acceleration, the input's at order 2; hover at
    /// order 1), against every obstacle of the scene: its own collides() and distance().
    /// @throws std::invalid_argument for dt not finite and > 0 or a scene without a body
    DenseClearance denseClearance(const Scene &scene, const Trajectory &trajectory, double dt = 1e-3);

    /// @brief Flies a scene: one LatticePlanner plans every replanning period with the scene's
    /// settings (anytime off, reuse_solution as FlightLoopSettings::reusePlans, then `overrides` by
    /// name) against what the sensor has revealed, space not yet seen taken as free; each plan's
    /// first part (cut at a node at least one period in, or later), or the whole plan when it can
    /// be, is committed only with a braking tail, both checked (limits exactly, collisions
    /// certified) against the revealed obstacles and UnknownSpace. A plan that cannot be committed
    /// leaves the previous commitment, which ends at rest. The vehicle starts at the scene's start;
    /// a moving start is first committed to a braking tail checked against the first scan (none
    /// passing: Stuck, with nothing flown).
    /// @throws std::invalid_argument for settings out of range, and what
    /// SensorModel, makeScenePlanning and configureLatticePlanner throw for the scene and overrides
    /// (ompl::Exception for planner settings LatticePlanner::setup refuses)
    FlightResult flyScene(const Scene &scene, const FlightLoopSettings &settings = {},
                          const std::vector<std::pair<std::string, std::string>> &overrides = {});

    /// @brief Throws what flyScene would throw for these inputs before it flies (the settings, a
    /// scene the sensor cannot reveal, planner settings LatticePlanner refuses), without flying.
    void checkFlight(const Scene &scene, const FlightLoopSettings &settings = {},
                     const std::vector<std::pair<std::string, std::string>> &overrides = {});
}  // namespace flatlattice
