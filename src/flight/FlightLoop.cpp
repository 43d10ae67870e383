#include "flatlattice/flight/FlightLoop.h"

#include "collision/ShapeDistance.h"
#include "flatlattice/collision/EllipsoidValidityChecker.h"
#include "flatlattice/collision/FclObstacles.h"
#include "flatlattice/collision/PointCloudObstacles.h"
#include "flatlattice/core/Flatness.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/planner/LatticePlanner.h"
#include "ompl/OmplCompat.h"
#include "planner/LatticeSearch.h"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <unordered_map>

namespace ob = ompl::base;

namespace flatlattice
{
    namespace
    {
        /// Braking tails tried per commitment: durations of a piece from kBrakeFirst seconds,
        /// growing by kBrakeGrowth, up to kBrakeLast; the collision check runs for the first
        /// kBrakeChecked durations within the limits (a longer tail stops farther away).
        constexpr double kBrakeFirst = 0.02;
        constexpr double kBrakeGrowth = 1.1;
        constexpr double kBrakeLast = 30.0;
        constexpr int kBrakeChecked = 3;
        /// The share of a plan's time limit left after its setup that the search may use.
        constexpr double kSearchShare = 0.95;
        /// Seconds of the hover checked at the end of a braking tail (the body level at rest).
        constexpr double kHoverCheck = 0.01;
        /// Most cuts of one plan tried for a commitment (T, 2T, ...).
        constexpr unsigned int kMaxCuts = 50;
        /// Relative slack of the input bound, as the lattice's limits (rounding of the solve).
        constexpr double kInputSlack = 1e-9;
        /// Two times closer than this count as one instant (seconds).
        constexpr double kTimeTolerance = 1e-9;
        /// Resolution of the reported arrival in the goal region, seconds.
        constexpr double kGoalStep = 1e-3;

        /// Distance from p to the closed triangle abc.
        double triangleDistance(const Vec3 &p, const Vec3 *v)
        {
            return (p - detail::TriangleShape{v[0], v[1], v[2], Vec3::Zero()}.project(p)).norm();
        }

        /// Distance from p to a box, cylinder (vertical) or sphere entry of a scene (0 inside).
        double shapeDistance(const SceneObstacle &o, const Vec3 &p)
        {
            if (o.kind == "box")
                return (p - detail::BoxShape{o.center - o.size / 2.0, o.center + o.size / 2.0}.project(p)).norm();
            if (o.kind == "cylinder")
                return (p - detail::CylinderShape{o.center, o.size.x() / 2.0, o.size.z() / 2.0}.project(p)).norm();
            return (p - detail::BallShape{o.center, o.size.x() / 2.0}.project(p)).norm();  // sphere
        }

        /// The values, sorted, each once (the grids of the cubes' resolutions).
        std::vector<double> distinct(std::vector<double> values)
        {
            std::sort(values.begin(), values.end());
            values.erase(std::unique(values.begin(), values.end()), values.end());
            return values;
        }

        /// The distance from p to an axis-aligned cube (0 inside).
        double cubeDistance(const OccupiedCell &c, const Vec3 &p)
        {
            return ((p - c.centre).cwiseAbs().array() - 0.5 * c.edge).cwiseMax(0.0).matrix().norm();
        }

        bool isShape(const std::string &kind)
        {
            return kind == "box" || kind == "cylinder" || kind == "sphere";
        }

        /// The first part of `t` up to time `until`; held at rest (zero input) beyond its end.
        Trajectory prefixOf(const Trajectory &t, double until)
        {
            Trajectory out(t.dim(), t.order(), t.start());
            for (std::size_t i = 0; i < t.size(); ++i)
            {
                const double begin = t.startTime(i), end = t.startTime(i + 1);
                if (end <= until + kTimeTolerance)
                    out.append(t.primitives()[i]);
                else
                {
                    if (until - begin > kTimeTolerance)
                        out.append(t.primitives()[i].input(), until - begin, t.primitives()[i].yawRate());
                    return out;
                }
            }
            if (until - out.duration() > kTimeTolerance)
                out.append(Vec3::Zero(), until - out.duration());
            return out;
        }

        /// `t` with its yaw turned by the whole turns that bring its start's to `yaw` (a plan starts
        /// at its OMPL start state, whose yaw is wrapped into [-pi, pi]; the committed trajectory
        /// keeps the yaw continuous). The positions and their derivatives are t's, bit for bit.
        Trajectory withStartYaw(const Trajectory &t, double yaw)
        {
            if (t.start().yaw == yaw)
                return t;
            FlatState start = t.start();
            start.yaw = yaw;
            Trajectory out(t.dim(), t.order(), start);
            for (const Primitive &p : t.primitives())
                out.append(p.input(), p.duration(), p.yawRate());
            return out;
        }

        bool atRest(const FlatState &s, unsigned int order)
        {
            for (unsigned int m = 1; m < order; ++m)
                if (!s.d[m].isZero(0.0))
                    return false;
            return true;
        }

        /// "key=value" pairs for the planner: anytime off, the expansion budget, then the user's.
        std::vector<std::pair<std::string, std::string>> planOverrides(
            const FlightLoopSettings &s, const std::vector<std::pair<std::string, std::string>> &user)
        {
            std::vector<std::pair<std::string, std::string>> out{{"anytime", "false"}};
            if (s.planExpansions > 0)
                out.emplace_back("max_expansions", std::to_string(s.planExpansions));
            out.insert(out.end(), user.begin(), user.end());
            return out;
        }

        /// The flight's planner, its settings checked and set up: the scene's (without its
        /// obstacles: the goal may lie in one, which the flight finds out), `options` by name and
        /// reuse_solution as the settings say. The validity checker is replaced at every plan.
        ScenePlanning flightPlanner(const Scene &scene, const FlightLoopSettings &s,
                                    const std::vector<std::pair<std::string, std::string>> &options)
        {
            Scene empty = scene;
            empty.obstacles = std::make_shared<ObstacleGroup>();
            ScenePlanning planning = makeScenePlanning(empty, "LatticePlanner", options);
            auto &lattice = dynamic_cast<LatticePlanner &>(*planning.planner);
            lattice.setReuseSolution(s.reusePlans);
            lattice.setup();
            return planning;
        }

        void requireSettings(const FlightLoopSettings &s)
        {
            auto bad = [](const std::string &what) { throw std::invalid_argument("flight loop: " + what); };
            if (!(s.sensorRange > 0.0))
                bad("sensor range must be > 0 metres (+infinity: everything known)");
            if (!(s.replanPeriod > 0.0) || !std::isfinite(s.replanPeriod))
                bad("replan period must be a finite number of seconds > 0");
            if (!(s.sensorPeriod > 0.0) || !(s.sensorPeriod <= s.replanPeriod))
                bad("sensor period must be > 0 and at most the replan period (seconds)");
            if (!(s.planTimeLimit >= 0.0))
                bad("plan time limit must be >= 0 seconds (0: the replan period)");
            if (!(s.maxFlightTime > 0.0) || !std::isfinite(s.maxFlightTime))
                bad("max flight time must be a finite number of seconds > 0");
            if (s.maxStalls < 1)
                bad("max stalls must be at least 1");
        }

    }  // namespace

    std::string toString(FlightStatus status)
    {
        switch (status)
        {
            case FlightStatus::Reached:
                return "reached";
            case FlightStatus::GoalUnreachable:
                return "goal unreachable";
            case FlightStatus::Stuck:
                return "stuck";
            case FlightStatus::TimeUp:
                break;
        }
        return "time up";
    }

    // ---- UnknownSpace ---------------------------------------------------------------------

    UnknownSpace::UnknownSpace(std::vector<Vec3> scans, double range) : scans_(std::move(scans)), range_(range)
    {
        if (!(range > 0.0))
            throw std::invalid_argument("UnknownSpace: range must be > 0");
        for (std::size_t i = 0; i < scans_.size(); ++i)
            if (!scans_[i].allFinite())
                throw std::invalid_argument("UnknownSpace: scan position " + std::to_string(i) + " is not finite");
    }

    double UnknownSpace::depth(const Vec3 &q) const
    {
        double best = -std::numeric_limits<double>::infinity();
        for (const Vec3 &s : scans_)
            best = std::max(best, range_ - (q - s).norm());
        return best;
    }

    bool UnknownSpace::collides(const EllipsoidBody &body, const BodyPose &pose, double margin) const
    {
        const double need = body.reach() + margin;
        for (auto it = scans_.rbegin(); it != scans_.rend(); ++it)
            if ((pose.position - *it).norm() + need <= range_)
                return false;
        return true;
    }

    double UnknownSpace::clearanceBound(const Vec3 &q) const
    {
        return std::max(0.0, depth(q));
    }

    double UnknownSpace::distance(const EllipsoidBody &body, const BodyPose &pose) const
    {
        return std::max(0.0, depth(pose.position) - body.reach());
    }

    std::string UnknownSpace::describe() const
    {
        return "space beyond " + std::to_string(range_) + " m of " + std::to_string(scans_.size()) + " scans";
    }

    // ---- SensorModel ----------------------------------------------------------------------

    /// Points and triangles bucketed by cells of the range's size (at least 1 mm), so a scan
    /// visits only the cells within range instead of every element.
    struct SensorModel::Index
    {
        using Cell = std::array<long long, 3>;
        struct CellHash
        {
            std::size_t operator()(const Cell &c) const
            {
                return static_cast<std::size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
            }
        };
        /// An octomap's or occupancy map's cube, with the grid it lies on.
        struct Cube
        {
            OccupiedCell cube;
            double resolution;
        };
        double cell = 1.0;
        double triangleRadius = 0.0;  // the largest triangle's bounding radius about its centroid
        double cubeRadius = 0.0;      // the largest bucketed cube's half-diagonal (at most `cell`)
        std::unordered_map<Cell, std::vector<std::size_t>, CellHash> points, triangles, cubes;
        std::vector<Cube> allCubes;
        std::vector<std::size_t> largeCubes;  ///< cubes whose half-diagonal exceeds a bucket's edge
        std::vector<char> pointSeen, triangleSeen, shapeSeen, cubeSeen;

        /// f(id) for every id bucketed in a cell that a point within `reach` of one in cell c can
        /// lie in (the cells within ceil(reach / cell) of c on every axis).
        template <class F>
        void forEachNear(const std::unordered_map<Cell, std::vector<std::size_t>, CellHash> &buckets, const Cell &c,
                         double reach, F &&f) const
        {
            if (buckets.empty())
                return;
            const auto k = static_cast<long long>(std::ceil(reach / cell));
            for (long long dx = -k; dx <= k; ++dx)
                for (long long dy = -k; dy <= k; ++dy)
                    for (long long dz = -k; dz <= k; ++dz)
                    {
                        const auto it = buckets.find({c[0] + dx, c[1] + dy, c[2] + dz});
                        if (it != buckets.end())
                            for (const std::size_t id : it->second)
                                f(id);
                    }
        }

        Cell cellOf(const Vec3 &p) const
        {
            return {static_cast<long long>(std::floor(p.x() / cell)), static_cast<long long>(std::floor(p.y() / cell)),
                    static_cast<long long>(std::floor(p.z() / cell))};
        }
    };

    SensorModel::SensorModel(const Scene &scene, double range) : scene_(scene), range_(range)
    {
        if (!(range > 0.0))
            throw std::invalid_argument("SensorModel: the sensor range must be > 0 metres");
        if (!scene.hasBody || scene.grid)
            throw std::invalid_argument("SensorModel: scene '" + scene.path +
                                        "' plans a point robot in a 2-D occupancy map; the sensor reveals "
                                        "obstacles to a body");
        if (std::isinf(range))
            return;  // everything is known: obstacles() is the scene's own
        index_ = std::make_unique<Index>();
        Index &ix = *index_;
        ix.cell = std::max(range, 1e-3);
        for (std::size_t i = 0; i < scene.cloudPoints.size(); ++i)
            ix.points[ix.cellOf(scene.cloudPoints[i])].push_back(i);
        // the cubes: each map's, as Scene::load gives them; those of one resolution become one
        // OctoMap when revealed (FclObstacles::addOctomapCells), checked here so that no rebuild
        // can refuse them mid-flight
        std::vector<double> grids;
        for (const SceneObstacle &o : scene.obstacleEntries)
        {
            if ((o.kind == "octomap" || o.kind == "occupancy_map") && !(o.cellResolution > 0.0))
                throw std::invalid_argument("SensorModel: the " + o.kind + " '" + o.file + "' of scene '" + scene.path +
                                            "' has no cubes to reveal (Scene::load lists them; a scene built in code "
                                            "must fill SceneObstacle::cells and cellResolution)");
            if (o.cellResolution > 0.0)
                grids.push_back(o.cellResolution);
        }
        for (const double res : distinct(grids))
        {
            std::vector<OccupiedCell> onGrid;
            for (const SceneObstacle &o : scene.obstacleEntries)
                if (o.cellResolution == res)
                    onGrid.insert(onGrid.end(), o.cells.begin(), o.cells.end());
            try
            {
                FclObstacles::checkOctomapCells(onGrid, res);
            }
            catch (const std::invalid_argument &e)
            {
                throw std::invalid_argument("SensorModel: the occupied cubes of scene '" + scene.path + "' at " +
                                            std::to_string(res) + " m cannot be revealed: " + e.what());
            }
        }
        // cubes larger than a bucket are tried at every scan, the others through their bucket
        for (const SceneObstacle &o : scene.obstacleEntries)
            for (const OccupiedCell &c : o.cells)
            {
                const double halfDiagonal = 0.5 * std::sqrt(3.0) * c.edge;
                if (halfDiagonal > ix.cell)
                    ix.largeCubes.push_back(ix.allCubes.size());
                else
                {
                    ix.cubeRadius = std::max(ix.cubeRadius, halfDiagonal);
                    ix.cubes[ix.cellOf(c.centre)].push_back(ix.allCubes.size());
                }
                ix.allCubes.push_back({c, o.cellResolution});
            }
        ix.cubeSeen.assign(ix.allCubes.size(), 0);
        const std::size_t nt = scene.meshTriangles.size() / 3;
        for (std::size_t t = 0; t < nt; ++t)
        {
            const Vec3 &a = scene.meshTriangles[3 * t], &b = scene.meshTriangles[3 * t + 1],
                       &c = scene.meshTriangles[3 * t + 2];
            const Vec3 centroid = (a + b + c) / 3.0;
            ix.triangleRadius =
                std::max({ix.triangleRadius, (a - centroid).norm(), (b - centroid).norm(), (c - centroid).norm()});
            ix.triangles[ix.cellOf(centroid)].push_back(t);
        }
        ix.pointSeen.assign(scene.cloudPoints.size(), 0);
        ix.triangleSeen.assign(nt, 0);
        ix.shapeSeen.assign(scene.obstacleEntries.size(), 0);
    }

    SensorModel::~SensorModel() = default;

    bool SensorModel::scan(const Vec3 &position)
    {
        if (!position.allFinite())
            throw std::invalid_argument("SensorModel: a scan position is not finite");
        scans_.push_back(position);
        if (!index_)
            return false;
        Index &ix = *index_;
        const std::size_t before = revealedCount();
        const Index::Cell c = ix.cellOf(position);
        // points: within range means within one cell of the scan's cell
        for (long long dx = -1; dx <= 1; ++dx)
            for (long long dy = -1; dy <= 1; ++dy)
                for (long long dz = -1; dz <= 1; ++dz)
                {
                    const auto it = ix.points.find({c[0] + dx, c[1] + dy, c[2] + dz});
                    if (it == ix.points.end())
                        continue;
                    for (const std::size_t i : it->second)
                        if (!ix.pointSeen[i] && (scene_.cloudPoints[i] - position).norm() <= range_)
                        {
                            ix.pointSeen[i] = 1;
                            points_.push_back(scene_.cloudPoints[i]);
                        }
                }
        // triangles: a triangle within range has its centroid within range + its radius
        ix.forEachNear(ix.triangles, c, range_ + ix.triangleRadius,
                       [&](std::size_t t)
                       {
                           const Vec3 *v = &scene_.meshTriangles[3 * t];
                           if (!ix.triangleSeen[t] && triangleDistance(position, v) <= range_)
                           {
                               ix.triangleSeen[t] = 1;
                               triangles_.insert(triangles_.end(), v, v + 3);
                           }
                       });
        // cubes: a cube within range has its centre within range + its half-diagonal
        auto revealCube = [&](std::size_t i)
        {
            if (!ix.cubeSeen[i] && cubeDistance(ix.allCubes[i].cube, position) <= range_)
            {
                ix.cubeSeen[i] = 1;
                cubes_.push_back(ix.allCubes[i].cube);
                cubeResolutions_.push_back(ix.allCubes[i].resolution);
            }
        };
        ix.forEachNear(ix.cubes, c, range_ + ix.cubeRadius, revealCube);
        for (const std::size_t i : ix.largeCubes)
            revealCube(i);
        for (std::size_t i = 0; i < scene_.obstacleEntries.size(); ++i)
        {
            const SceneObstacle &o = scene_.obstacleEntries[i];
            if (!ix.shapeSeen[i] && isShape(o.kind) && shapeDistance(o, position) <= range_)
            {
                ix.shapeSeen[i] = 1;
                shapes_.push_back(i);
            }
        }
        const bool revealed = revealedCount() > before;
        dirty_ = dirty_ || revealed;
        return revealed;
    }

    std::size_t SensorModel::revealedCount() const
    {
        if (!index_)
        {
            std::size_t n = scene_.cloudPoints.size() + scene_.meshTriangles.size() / 3;
            for (const SceneObstacle &o : scene_.obstacleEntries)
                n += o.cells.size() + (isShape(o.kind) ? 1 : 0);
            return n;
        }
        return points_.size() + triangles_.size() / 3 + shapes_.size() + cubes_.size();
    }

    std::shared_ptr<ObstacleGroup> SensorModel::obstacles()
    {
        if (!index_)
            return scene_.obstacles;
        if (!dirty_ && built_)
            return built_;
        auto group = std::make_shared<ObstacleGroup>();
        if (!points_.empty())
            group->add(std::make_shared<PointCloudObstacles>(points_));
        auto fcl = std::make_shared<FclObstacles>();
        for (const std::size_t i : shapes_)
        {
            const SceneObstacle &o = scene_.obstacleEntries[i];
            if (o.kind == "box")
                fcl->addBox(o.center, o.size);
            else if (o.kind == "cylinder")
                fcl->addCylinder(o.center, o.size.x() / 2.0, o.size.z());
            else
                fcl->addSphere(o.center, o.size.x() / 2.0);
        }
        // the cubes as one OctoMap per grid they lie on
        for (const double res : distinct(cubeResolutions_))
        {
            std::vector<OccupiedCell> onGrid;
            for (std::size_t i = 0; i < cubes_.size(); ++i)
                if (cubeResolutions_[i] == res)
                    onGrid.push_back(cubes_[i]);
            fcl->addOctomapCells(onGrid, res);
        }
        if (!triangles_.empty())
        {
            TriangleMesh mesh;
            mesh.vertices = triangles_;
            for (unsigned int t = 0; t < triangles_.size() / 3; ++t)
                mesh.triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
            fcl->addMesh(mesh);
        }
        if (fcl->objectCount() > 0)
            group->add(fcl);
        built_ = group;
        dirty_ = false;
        return built_;
    }

    // ---- braking ----------------------------------------------------------------------------

    std::vector<Primitive> brakingPrimitives(const FlatState &start, double tau, unsigned int order, unsigned int dim)
    {
        if (!(tau > 0.0) || !std::isfinite(tau))
            throw std::invalid_argument("brakingPrimitives: tau must be finite and > 0");
        if (order < 1 || order > kMaxOrder)
            throw std::invalid_argument("brakingPrimitives: order must be in 1..4");
        std::vector<Primitive> out;
        const int n = static_cast<int>(order) - 1;  // derivatives to zero, and pieces
        if (n == 0)
            return out;
        // One piece maps the derivatives d_1..d_n (per axis) to A d + b u, A_{l,l+q} = tau^q / q!,
        // b_l = tau^(order - l) / (order - l)!. After n pieces: A^n d + sum_i A^(n-i) b u_i = 0.
        Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
        Eigen::VectorXd b(n);
        for (int l = 0; l < n; ++l)
        {
            double term = 1.0;
            for (int q = 0; l + q < n; ++q)
            {
                A(l, l + q) = term;
                term *= tau / (q + 1);
            }
            b(l) = term;  // tau^(n - l) / (n - l)!: the input is derivative n + 1
        }
        Eigen::MatrixXd M(n, n);
        Eigen::VectorXd column = b;
        for (int i = n - 1; i >= 0; --i)
        {
            M.col(i) = column;
            column = A * column;
        }
        Eigen::MatrixXd An = Eigen::MatrixXd::Identity(n, n);
        for (int i = 0; i < n; ++i)
            An = A * An;
        const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
        std::vector<Vec3> inputs(static_cast<std::size_t>(n), Vec3::Zero());
        for (unsigned int axis = 0; axis < dim; ++axis)
        {
            Eigen::VectorXd d(n);
            for (int l = 0; l < n; ++l)
                d(l) = start.d[static_cast<std::size_t>(l) + 1][axis];
            const Eigen::VectorXd u = lu.solve(-(An * d));
            for (int i = 0; i < n; ++i)
                inputs[static_cast<std::size_t>(i)][axis] = u(i);
        }
        FlatState s = start;
        for (const Vec3 &u : inputs)
        {
            out.emplace_back(s, u, tau, order, dim);
            s = out.back().end();
        }
        return out;
    }

    // ---- the dense check -------------------------------------------------------------------

    DenseClearance denseClearance(const Scene &scene, const Trajectory &trajectory, double dt)
    {
        if (!(dt > 0.0) || !std::isfinite(dt))
            throw std::invalid_argument("denseClearance: dt must be finite and > 0");
        if (!scene.hasBody)
            throw std::invalid_argument("denseClearance: the scene has no body (a point robot)");
        const CompoundBody body = scene.compoundBody();
        DenseClearance out;
        if (!scene.obstacles)
            return out;
        const double duration = trajectory.duration();
        const auto steps = static_cast<std::size_t>(std::floor(duration / dt));
        for (std::size_t i = 0; i <= steps + 1; ++i)
        {
            const double t = i <= steps ? static_cast<double>(i) * dt : duration;
            const FlatState s = trajectory.evaluate(t);
            const Eigen::Matrix3d R = CompoundBody::rotation(s.a(), trajectory.order() >= 2, s.yaw);
            for (std::size_t k = 0; k < body.parts().size(); ++k)
            {
                const BodyPose pose = body.partPose(k, s.p(), R);
                const EllipsoidBody &part = body.parts()[k].shape;
                if (out.firstContact < 0.0 && scene.obstacles->collides(part, pose))
                    out.firstContact = t;
                out.minClearance = std::min(out.minClearance, scene.obstacles->distance(part, pose));
            }
        }
        return out;
    }

    // ---- the loop ---------------------------------------------------------------------------

    namespace
    {
        /// The checks of a commitment: the planner's limits exactly, the input bound, the position
        /// bounds and the certified check against the revealed obstacles and UnknownSpace.
        class CommitChecks
        {
        public:
            CommitChecks(const LatticePlannerSettings &settings, const ob::SpaceInformationPtr &si, unsigned int dim)
              : checks_(settings, si, dim), inputBound_(inputBound(settings)), dim_(dim)
            {
                inputBoundZ_ = settings.uMaxZ ? *settings.uMaxZ : inputBound_;
            }

            bool withinLimits(const Primitive &p) const
            {
                for (unsigned int axis = 0; axis < dim_; ++axis)
                {
                    const double bound = axis == 2 ? inputBoundZ_ : inputBound_;
                    if (std::abs(p.input()[axis]) > bound * (1.0 + kInputSlack))
                        return false;
                }
                return checks_.withinLimits(p);
            }
            bool valid(const Primitive &p) const
            {
                return withinLimits(p) && checks_.check(p) == detail::Verdict::Valid;
            }

            /// The vehicle hovering at rest at `s`: the body level (the input 0), which below jerk
            /// control is not the attitude the last primitive was checked with.
            bool hoverValid(const FlatState &s, unsigned int order) const
            {
                return checks_.check(Primitive(s, Vec3::Zero(), kHoverCheck, order, dim_)) == detail::Verdict::Valid;
            }

            /// The first braking tail from `s` that passes, its hover at rest included, or none.
            std::optional<std::vector<Primitive>> brake(const FlatState &s, unsigned int order) const
            {
                if (atRest(s, order))
                    return hoverValid(s, order) ? std::optional<std::vector<Primitive>>(std::vector<Primitive>{})
                                                : std::nullopt;
                int checked = 0;
                for (double tau = kBrakeFirst; tau <= kBrakeLast && checked < kBrakeChecked; tau *= kBrakeGrowth)
                {
                    const std::vector<Primitive> tail = brakingPrimitives(s, tau, order, dim_);
                    if (!std::all_of(tail.begin(), tail.end(), [&](const Primitive &p) { return withinLimits(p); }))
                        continue;
                    ++checked;
                    if (std::all_of(tail.begin(), tail.end(),
                                    [&](const Primitive &p) { return checks_.check(p) == detail::Verdict::Valid; }) &&
                        hoverValid(tail.back().end(), order))
                        return tail;
                }
                return std::nullopt;
            }

        private:
            detail::PrimitiveChecks checks_;
            double inputBound_, inputBoundZ_;
            unsigned int dim_;
        };

        /// Whether a position lies in the scene's goal region, measured as the planner measures it
        /// (its goal_position_norm: the ball, or per axis the box).
        bool inGoal(const Scene &scene, const LatticePlannerSettings &planner, const Vec3 &p)
        {
            const Vec3 d = p - scene.goal;
            return (planner.goalPerAxis ? d.cwiseAbs().maxCoeff() : d.norm()) <= scene.goalTolerance * (1.0 + 1e-9);
        }

        /// Whether a yaw lies within the goal's yaw tolerance (always, when the goal gives none).
        bool yawInGoal(const Scene &scene, double yaw)
        {
            return std::abs(wrapAngle(yaw - scene.goalState.yaw)) <= scene.goalYawTolerance;
        }

        /// Whether a state at rest with yaw `yaw` meets the goal's velocity, acceleration and yaw
        /// tolerances.
        bool restSatisfiesGoal(const Scene &scene, double yaw)
        {
            return scene.goalState.v().norm() <= scene.goalVelocityTolerance &&
                   scene.goalState.a().norm() <= scene.goalAccelerationTolerance && yawInGoal(scene, yaw);
        }

        /// The first instant, to kGoalStep seconds, at which the trajectory's position and yaw are
        /// in the goal region.
        double goalArrival(const Scene &scene, const LatticePlannerSettings &planner, const Trajectory &t)
        {
            const double duration = t.duration();
            for (double s = 0.0;; s = std::min(duration, s + kGoalStep))
            {
                const FlatState at = t.evaluate(s);
                if (inGoal(scene, planner, at.p()) && yawInGoal(scene, at.yaw))
                    return s;
                if (s >= duration)
                    return std::numeric_limits<double>::quiet_NaN();
            }
        }
    }  // namespace

    namespace
    {
        /// The lattice plan the committed trajectory follows: it is flown from flight time `offset`
        /// up to `cutEnd`, where the committed braking tail (if any) begins. The next plan starts
        /// at one of its nodes where it can, so that the planner may reuse the plan's rest.
        struct Track
        {
            Trajectory plan;
            double offset;
            double cutEnd;
        };

        /// What one plan produced.
        struct Planned
        {
            std::optional<Trajectory> plan;
            bool reachesGoal = false;
            bool exhausted = false;
            /// when exhausted: successors the search pruned beyond the limits, outside the bounds
            /// and in collision (what made the lattice run out)
            std::string pruned;
        };

        double since(std::chrono::steady_clock::time_point t0)
        {
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }

        /// One flight of flyScene: the committed trajectory, the sensor and the records.
        class Flight
        {
        public:
            Flight(const Scene &scene, const FlightLoopSettings &settings,
                   const std::vector<std::pair<std::string, std::string>> &overrides);
            FlightResult run();

        private:
            void scanUntil(double t);
            /// A SpaceInformation whose checker is the scene's body against `obstacles`.
            ob::SpaceInformationPtr checkerOn(const std::shared_ptr<ObstacleGroup> &obstacles) const;
            /// The flight time a plan made at t starts from: the first node of the tracked plan at
            /// or after t + T inside its committed part (where the planner can reuse its rest),
            /// else t + T.
            double startTime(double t) const;
            /// The flight's planner from `from`, with the checker run() set (reusing the rest of its
            /// last solution when that holds, with reusePlans); its time and time limit count from
            /// `clock`.
            Planned plan(const FlatState &from, ReplanRecord &record, std::chrono::steady_clock::time_point clock);
            /// A fresh planner's search from `from` against `obstacles`, timed from `clock`.
            Planned search(const FlatState &from, const std::shared_ptr<ObstacleGroup> &obstacles, ReplanRecord &record,
                           std::chrono::steady_clock::time_point clock) const;
            /// Solves with `lattice` from what its start states say, within the time limit counted
            /// from `clock`, and fills the record.
            Planned solve(LatticePlanner &lattice, ReplanRecord &record,
                          std::chrono::steady_clock::time_point clock) const;
            /// The checks of a commitment: against `obstacles` and nothing outside the space the
            /// scans so far know.
            CommitChecks commitChecks(const std::shared_ptr<ObstacleGroup> &obstacles) const;
            /// Commits a cut of `plan` (flown from `start`) with a braking tail, if one passes the
            /// checks against `obstacles` and the unknown space.
            bool commit(const Trajectory &plan, bool reachesGoal, double t, double start,
                        const std::shared_ptr<ObstacleGroup> &obstacles, ReplanRecord &record);

            const Scene &scene_;
            const FlightLoopSettings &settings_;
            SensorModel sensor_;
            const std::vector<std::pair<std::string, std::string>> planOptions_;
            const double period_, planLimit_;
            Scene base_;
            LatticePlannerSettings latticeSettings_;
            ScenePlanning planning_;  // the flight's planner, its validity checker replaced at every plan
            Trajectory committed_;
            std::optional<Track> track_;
            bool toGoal_ = false;
            std::size_t scanned_ = 0;  // scans made: at times i * sensorPeriod, i < scanned_
            FlightResult result_;
        };

        Flight::Flight(const Scene &scene, const FlightLoopSettings &settings,
                       const std::vector<std::pair<std::string, std::string>> &overrides)
          : scene_(scene)
          , settings_(settings)
          , sensor_(scene, settings.sensorRange)
          , planOptions_(planOverrides(settings, overrides))
          , period_(settings.replanPeriod)
          , planLimit_(settings.planTimeLimit > 0.0 ? settings.planTimeLimit : settings.replanPeriod)
          , base_(scene)
          , committed_(scene.dim, scene.order, scene.start)
        {
            base_.cloudPoints.clear();  // the bulk the planner does not read
            base_.meshTriangles.clear();
            for (SceneObstacle &o : base_.obstacleEntries)
                o.cells = {};
            planning_ = flightPlanner(base_, settings, planOptions_);
            latticeSettings_ = dynamic_cast<const LatticePlanner &>(*planning_.planner).settings();
        }

        void Flight::scanUntil(double t)
        {
            while (static_cast<double>(scanned_) * settings_.sensorPeriod <= t + kTimeTolerance)
            {
                sensor_.scan(committed_.evaluate(static_cast<double>(scanned_) * settings_.sensorPeriod).p());
                ++scanned_;
            }
        }

        ob::SpaceInformationPtr Flight::checkerOn(const std::shared_ptr<ObstacleGroup> &obstacles) const
        {
            Scene s = base_;
            s.obstacles = obstacles;
            const auto si = std::make_shared<ob::SpaceInformation>(planning_.space);
            si->setStateValidityChecker(makeSceneValidityChecker(s, si));
            si->setup();
            return si;
        }

        double Flight::startTime(double t) const
        {
            const double ready = t + period_;
            if (!track_)
                return ready;
            const Trajectory &plan = track_->plan;
            for (std::size_t i = 0; i <= plan.size(); ++i)
            {
                const double at = track_->offset + (i < plan.size() ? plan.startTime(i) : plan.duration());
                if (at < ready - kTimeTolerance)
                    continue;
                if (at > track_->cutEnd + kTimeTolerance)
                    break;
                return at;
            }
            return ready;
        }

        Planned Flight::solve(LatticePlanner &lattice, ReplanRecord &record,
                              std::chrono::steady_clock::time_point clock) const
        {
            Planned out;
            lattice.setup();
            // the time limit counts the setup too, and the search stops early enough
            // (kSearchShare of what is left) for the planner's stopping latency to fit
            const double left = kSearchShare * (planLimit_ - since(clock));
            const ob::PlannerStatus status =
                lattice.solve(std::isinf(planLimit_) ? ob::plannerNonTerminatingCondition()
                                                     : ob::timedPlannerTerminationCondition(std::max(left, 1e-6)));
            record.expansions = lattice.expansions();
            record.reused = lattice.lastSolutionReused();
            out.exhausted = detail::isExhausted(status);
            if (out.exhausted)
                out.pruned = std::to_string(lattice.prunedBeyondLimits()) + " beyond the limits, " +
                             std::to_string(lattice.prunedOutOfBounds()) + " outside the bounds, " +
                             std::to_string(lattice.prunedInCollision()) + " in collision";
            record.status = record.reused ? "Reused" : out.exhausted ? "Search exhausted" : status.asString();
            if ((status == ob::PlannerStatus::EXACT_SOLUTION || status == ob::PlannerStatus::APPROXIMATE_SOLUTION) &&
                lattice.getTrajectory() && !lattice.getTrajectory()->empty())
            {
                out.plan = *lattice.getTrajectory();
                out.reachesGoal = status == ob::PlannerStatus::EXACT_SOLUTION;  // its end meets the planner's goal
                record.cost = out.plan->cost(timeWeight(lattice.settings()));
            }
            record.planningTime = since(clock);
            return out;
        }

        Planned Flight::plan(const FlatState &from, ReplanRecord &record, std::chrono::steady_clock::time_point clock)
        {
            ob::ScopedState<FlatStateSpace> start(planning_.space);
            planning_.space->setFlatState(start.get(), from);
            // a start the planner would refuse (a moving state of acceleration control, whose body
            // the state check poses level, in contact; a limit exceeded by rounding): no plan, and
            // no error in the log
            if (!planning_.si->satisfiesBounds(start.get()) || !planning_.si->isValid(start.get()))
            {
                record.status = "Invalid start";
                record.planningTime = since(clock);
                return {};
            }
            planning_.pdef->clearStartStates();
            planning_.pdef->addStartState(start);
            return solve(dynamic_cast<LatticePlanner &>(*planning_.planner), record, clock);
        }

        Planned Flight::search(const FlatState &from, const std::shared_ptr<ObstacleGroup> &obstacles,
                               ReplanRecord &record, std::chrono::steady_clock::time_point clock) const
        {
            Scene s = base_;
            s.start = from;
            s.obstacles = obstacles;
            std::optional<ScenePlanning> planning;
            try
            {
                planning = makeScenePlanning(s, "LatticePlanner", planOptions_);
            }
            catch (const SceneError &e)
            {
                record.status = e.what();  // the start refused (the settings were checked before)
                record.planningTime = since(clock);
                return {};
            }
            return solve(dynamic_cast<LatticePlanner &>(*planning->planner), record, clock);
        }

        CommitChecks Flight::commitChecks(const std::shared_ptr<ObstacleGroup> &obstacles) const
        {
            auto group = std::make_shared<ObstacleGroup>();
            group->add(obstacles);
            group->add(std::make_shared<UnknownSpace>(sensor_.scans(), settings_.sensorRange));
            return CommitChecks(latticeSettings_, checkerOn(group), scene_.dim);
        }

        bool Flight::commit(const Trajectory &plan, bool reachesGoal, double t, double start,
                            const std::shared_ptr<ObstacleGroup> &obstacles, ReplanRecord &record)
        {
            const CommitChecks checks = commitChecks(obstacles);
            // Cuts of the plan at its nodes from T on (the whole plan first when it reaches the
            // goal), then at its earlier nodes, each with a braking tail; the first that passes is
            // committed. A longer cut can
            // pass where a shorter fails: through a gap, a tail that brakes beyond it. The plan's
            // primitives are checked once each.
            std::vector<signed char> verdicts(plan.size(), -1);
            bool prefixFailed = false;
            auto candidate = [&](std::size_t nodes) -> std::optional<Trajectory>
            {
                Trajectory c(scene_.dim, scene_.order, plan.start());
                for (std::size_t i = 0; i < nodes; ++i)
                {
                    if (verdicts[i] < 0)
                        verdicts[i] = checks.valid(plan.primitives()[i]) ? 1 : 0;
                    if (verdicts[i] == 0)
                    {
                        prefixFailed = true;
                        return std::nullopt;
                    }
                    c.append(plan.primitives()[i]);
                }
                const auto tail = checks.brake(c.end(), scene_.order);
                if (!tail)
                    return std::nullopt;
                for (const Primitive &p : *tail)
                    c.append(p);
                return c;
            };
            std::optional<Trajectory> chosen;
            std::size_t nodes = 0;  // primitives of the plan the chosen cut keeps
            auto attempt = [&](std::size_t n)
            {
                chosen = candidate(n);
                nodes = n;
            };
            if (reachesGoal)
                attempt(plan.size());
            prefixFailed = false;   // the whole plan failing does not fail the shorter cuts
            std::size_t first = 1;  // the first node at least one period in
            while (first < plan.size() && plan.startTime(first) < period_ - kTimeTolerance)
                ++first;
            for (std::size_t n = first; !chosen && !prefixFailed && n <= plan.size() && n < first + kMaxCuts; ++n)
                if (!(reachesGoal && n == plan.size()))  // (tried first)
                    attempt(n);
            // then shorter cuts, which brake before the next plan starts (stop and go: a period
            // longer than the plan can keep inside what the sensor knows)
            for (std::size_t n = first - 1; !chosen && n >= 1; --n)
                attempt(n);
            if (!chosen)
                return false;
            const bool whole = reachesGoal && nodes == plan.size();
            committed_ = prefixOf(committed_, start);
            for (const Primitive &p : chosen->primitives())
                committed_.append(p);
            track_ = Track{plan, start, start + (nodes < plan.size() ? plan.startTime(nodes) : plan.duration())};
            record.committed = true;
            record.committedToGoal = whole;
            Commitment c;
            c.planStart = t;
            c.from = start;
            c.scans = sensor_.scans().size();
            c.primitives = chosen->primitives();
            c.toGoal = whole;
            result_.commitments.push_back(std::move(c));
            toGoal_ = whole;
            return true;
        }

        FlightResult Flight::run()
        {
            scanUntil(0.0);
            // a moving start: the flight begins on a braking tail checked against the first scan
            if (!atRest(scene_.start, scene_.order))
            {
                const auto tail = commitChecks(sensor_.obstacles()).brake(scene_.start, scene_.order);
                if (!tail)
                {
                    result_.status = FlightStatus::Stuck;
                    result_.reason =
                        "the start is moving and no braking tail from it passes inside what the first "
                        "scan knows";
                    result_.executed = committed_;
                    result_.scans = sensor_.scans();
                    return std::move(result_);
                }
                for (const Primitive &p : *tail)
                    committed_.append(p);
            }
            unsigned int stalls = 0;
            for (double t = 0.0;; t += period_, scanUntil(t))
            {
                const double start = startTime(t);
                const FlatState from = prefixOf(committed_, start).end();
                const bool restingThen = start >= committed_.duration() - kTimeTolerance;
                // done: the committed trajectory runs to the goal, or comes to rest inside it
                if (toGoal_ ||
                    (restingThen && inGoal(scene_, latticeSettings_, from.p()) && restSatisfiesGoal(scene_, from.yaw)))
                {
                    result_.status = FlightStatus::Reached;
                    break;
                }
                if (t >= settings_.maxFlightTime - kTimeTolerance)
                {
                    result_.status = FlightStatus::TimeUp;
                    result_.reason = "the maximum flight time passed before the goal was reached";
                    break;
                }
                const auto mapClock = std::chrono::steady_clock::now();
                const auto obstacles = sensor_.obstacles();
                ReplanRecord record;
                record.mapTime = since(mapClock);
                record.t = t;
                record.start = start;
                record.revealed = sensor_.revealedCount();
                const auto clock = std::chrono::steady_clock::now();
                // the planner's checker: the scene's body against what is revealed now
                Scene revealed = base_;
                revealed.obstacles = obstacles;
                planning_.si->setStateValidityChecker(makeSceneValidityChecker(revealed, planning_.si));
                planning_.si->setup();
                // the goal revealed in collision: no plan can reach it
                ob::ScopedState<FlatStateSpace> goal(planning_.space);
                planning_.space->setFlatState(goal.get(), scene_.goalState);
                if (!planning_.si->isValid(goal.get()))
                {
                    record.status = "goal in collision";
                    result_.replans.push_back(record);
                    result_.status = FlightStatus::GoalUnreachable;
                    result_.reason =
                        "the goal is in collision with the obstacles revealed by " + std::to_string(t) + " s";
                    break;
                }
                // the flight's planner: the rest of its last plan when that still holds (reusePlans),
                // else a search
                Planned planned = plan(from, record, clock);
                if (planned.plan)
                    planned.plan = withStartYaw(*planned.plan, from.yaw);
                if (record.reused && settings_.compareWithScratch)
                {
                    // what a plan without reuse does on the same map: a fresh planner's search
                    ReplanRecord scratch;
                    search(from, obstacles, scratch, std::chrono::steady_clock::now());
                    record.scratchTime = scratch.planningTime;
                    record.scratchCost = scratch.cost;
                }
                if (planned.plan)
                {
                    result_.plans.emplace_back(start, *planned.plan);
                    commit(*planned.plan, planned.reachesGoal, t, start, obstacles, record);
                }
                result_.replans.push_back(record);
                if (record.committed)
                    stalls = 0;
                else if (restingThen)
                {
                    if (planned.exhausted)
                    {
                        result_.status = FlightStatus::GoalUnreachable;
                        result_.reason = "no path to the goal exists on the lattice past the obstacles revealed by " +
                                         std::to_string(t) +
                                         " s (the search from rest ran out of states; successors "
                                         "pruned: " +
                                         planned.pruned + ")";
                        break;
                    }
                    if (++stalls >= settings_.maxStalls)
                    {
                        result_.status = FlightStatus::Stuck;
                        result_.reason = std::to_string(stalls) + " plans in a row at rest committed nothing";
                        break;
                    }
                }
            }
            // the vehicle flies what is committed: to the goal, or to rest along the last braking tail
            result_.executed = committed_;
            if (result_.status == FlightStatus::Reached)
            {
                result_.goalTime = goalArrival(scene_, latticeSettings_, committed_);
                result_.reason = "arrived in the goal region at " + std::to_string(result_.goalTime) + " s";
            }
            result_.scans = sensor_.scans();
            if (std::isinf(settings_.sensorRange))
            {
                result_.revealedPoints = scene_.cloudPoints;
                for (const SceneObstacle &o : scene_.obstacleEntries)
                    result_.revealedCells.insert(result_.revealedCells.end(), o.cells.begin(), o.cells.end());
                result_.revealedTriangles = scene_.meshTriangles;
                for (std::size_t i = 0; i < scene_.obstacleEntries.size(); ++i)
                    if (isShape(scene_.obstacleEntries[i].kind))
                        result_.revealedShapes.push_back(i);
            }
            else
            {
                result_.revealedPoints = sensor_.revealedPoints();
                result_.revealedTriangles = sensor_.revealedTriangles();
                result_.revealedShapes = sensor_.revealedShapes();
                result_.revealedCells = sensor_.revealedCells();
            }
            return std::move(result_);
        }
    }  // namespace

    void checkFlight(const Scene &scene, const FlightLoopSettings &settings,
                     const std::vector<std::pair<std::string, std::string>> &overrides)
    {
        requireSettings(settings);
        const SensorModel sensor(scene, settings.sensorRange);
        Scene slim = scene;  // the bulk the planner does not read
        slim.cloudPoints.clear();
        slim.meshTriangles.clear();
        for (SceneObstacle &o : slim.obstacleEntries)
            o.cells = {};
        flightPlanner(slim, settings, planOverrides(settings, overrides));
    }

    FlightResult flyScene(const Scene &scene, const FlightLoopSettings &settings,
                          const std::vector<std::pair<std::string, std::string>> &overrides)
    {
        requireSettings(settings);
        return Flight(scene, settings, overrides).run();
    }
}  // namespace flatlattice
