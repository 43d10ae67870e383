#include "flatlattice/io/Scene.h"

#include "core/Files.h"

#include "flatlattice/collision/EllipsoidValidityChecker.h"
#include "flatlattice/collision/FclObstacles.h"
#include "flatlattice/collision/GridValidityChecker.h"
#include "flatlattice/collision/PointCloudObstacles.h"
#include "flatlattice/io/PointCloudIO.h"
#include "flatlattice/planner/LatticePlanner.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/util/Console.h>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace flatlattice
{
    namespace
    {
        constexpr double kPi = 3.14159265358979323846;
        /// A scene is a small text; its data (clouds, meshes, maps) lives in the files it names.
        constexpr std::size_t kMaxSceneBytes = std::size_t{16} << 20;

        /// Reads one scene file; every error names the file and the node's position.
        class Reader
        {
        public:
            explicit Reader(std::string path) : path_(std::move(path))
            {
                const auto slash = path_.find_last_of('/');
                dir_ = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
            }

            [[noreturn]] void fail(const YAML::Node &node, const std::string &what) const
            {
                std::ostringstream s;
                s << "flatlattice: scene '" << path_ << "'";
                if (node.IsDefined() && node.Mark().line >= 0)
                    s << " line " << node.Mark().line + 1 << ", column " << node.Mark().column + 1;
                s << ": " << what;
                throw SceneError(s.str());
            }

            [[noreturn]] void fail(const std::string &what) const
            {
                throw SceneError("flatlattice: scene '" + path_ + "': " + what);
            }

            /// A map whose keys are all in `allowed`; `what` names it in messages.
            void requireMap(const YAML::Node &node, const std::string &what, const std::set<std::string> &allowed) const
            {
                if (!node.IsMap())
                    fail(node, what + " must be a map");
                requireUniqueKeys(node, what);
                for (const auto &kv : node)
                {
                    const std::string key = keyOf(kv.first, what);
                    if (allowed.count(key) == 0)
                    {
                        std::string list;
                        for (const auto &a : allowed)
                            list += (list.empty() ? "" : ", ") + a;
                        fail(kv.first,
                             "unknown key '" + detail::excerpt(key) + "' in " + what + " (known: " + list + ")");
                    }
                }
            }

            /// A map's key: a plain name (YAML also allows lists and maps as keys).
            std::string keyOf(const YAML::Node &key, const std::string &what) const
            {
                if (!key.IsScalar())
                    fail(key, "the keys of " + what + " must be plain names");
                return key.Scalar();
            }

            /// yaml-cpp keeps the first of two equal keys silently: a scene must not say a thing twice.
            void requireUniqueKeys(const YAML::Node &node, const std::string &what) const
            {
                std::set<std::string> seen;
                for (const auto &kv : node)
                {
                    const std::string key = keyOf(kv.first, what);
                    if (!seen.insert(key).second)
                        fail(kv.first, "key '" + detail::excerpt(key) + "' appears twice in " + what);
                }
            }

            YAML::Node required(const YAML::Node &map, const std::string &key, const std::string &what) const
            {
                const YAML::Node n = map[key];
                if (!n)
                    fail(map, what + " needs '" + key + "'");
                return n;
            }

            double number(const YAML::Node &n, const std::string &what) const
            {
                if (!n.IsScalar())
                    fail(n, what + " must be a number");
                double v = 0.0;
                try
                {
                    v = n.as<double>();
                }
                catch (const YAML::Exception &)
                {
                    fail(n, what + " must be a number (got '" + detail::excerpt(n.Scalar()) + "')");
                }
                if (!std::isfinite(v))
                    fail(n, what + " must be finite (got '" + detail::excerpt(n.Scalar()) + "')");
                return v;
            }

            double positive(const YAML::Node &n, const std::string &what) const
            {
                const double v = number(n, what);
                if (v <= 0.0)
                    fail(n, what + " must be > 0 (got " + detail::excerpt(n.Scalar()) + ")");
                return v;
            }

            Vec3 vector(const YAML::Node &n, const std::string &what, unsigned int size) const
            {
                if (!n.IsSequence() || n.size() != size)
                    fail(n, what + " must be a list of " + std::to_string(size) + " numbers");
                Vec3 v = Vec3::Zero();
                for (unsigned int i = 0; i < size; ++i)
                    v[static_cast<int>(i)] = number(n[i], what + "[" + std::to_string(i) + "]");
                return v;
            }

            std::string text(const YAML::Node &n, const std::string &what) const
            {
                if (!n.IsScalar())
                    fail(n, what + " must be a string");
                return n.Scalar();
            }

            std::string file(const YAML::Node &n, const std::string &what) const
            {
                const std::string f = text(n, what);
                if (f.empty())
                    fail(n, what + " must name a file");
                return f.front() == '/' ? f : dir_ + f;
            }

            const std::string &path() const { return path_; }

        private:
            std::string path_;
            std::string dir_;
        };

        /// Keeps the first warning or error OMPL logs while it lives (OMPL's parameter setter
        /// warns with the reason and then logs the unchanged value at debug level), and restores
        /// the previous handler.
        class CaptureLog : public ompl::msg::OutputHandler
        {
        public:
            CaptureLog() { ompl::msg::useOutputHandler(this); }
            ~CaptureLog() override { ompl::msg::restorePreviousOutputHandler(); }
            CaptureLog(const CaptureLog &) = delete;
            CaptureLog &operator=(const CaptureLog &) = delete;
            void log(const std::string &message, ompl::msg::LogLevel level, const char * /*filename*/,
                     int /*line*/) override
            {
                if (text.empty() && level >= ompl::msg::LOG_WARN)
                    text = message;
            }
            std::string text;
        };

        Eigen::Matrix3d rotationFromDegrees(const Vec3 &rpy)
        {
            const Vec3 r = rpy * (kPi / 180.0);
            return (Eigen::AngleAxisd(r.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(r.y(), Vec3::UnitY()) *
                    Eigen::AngleAxisd(r.x(), Vec3::UnitX()))
                .toRotationMatrix();
        }

        std::string scalarText(const YAML::Node &n)
        {
            if (n.IsScalar())
                return n.Scalar();
            return YAML::Dump(n);
        }

        /// Where an obstacle's reader puts what it reads: the scene (its entries, the points and
        /// triangles drawn, the obstacle group, a 2-D grid) and the FCL set of its shapes.
        struct ObstacleSink
        {
            Scene &scene;
            FclObstacles &fcl;
        };

        /// One kind of obstacle of a scene's `obstacles` list: the key that names it, the other keys
        /// its entry may hold, and its reader (`node` is the kind's value, `entry` is filled).
        struct ObstacleKind
        {
            const char *key;
            std::initializer_list<const char *> extraKeys;
            void (*read)(const Reader &r, const YAML::Node &entryNode, const YAML::Node &node, const std::string &what,
                         ObstacleSink &sink, SceneObstacle &entry);
        };

        void readPointCloudObstacle(const Reader &r, const YAML::Node &, const YAML::Node &node,
                                    const std::string &what, ObstacleSink &sink, SceneObstacle &entry)
        {
            entry.file = r.file(node, what + " point_cloud");
            auto pts = readPointCloud(entry.file);
            sink.scene.cloudPoints.insert(sink.scene.cloudPoints.end(), pts.begin(), pts.end());
            sink.scene.obstacles->add(std::make_shared<PointCloudObstacles>(std::move(pts)));
        }

        void readMeshObstacle(const Reader &r, const YAML::Node &o, const YAML::Node &node, const std::string &what,
                              ObstacleSink &sink, SceneObstacle &entry)
        {
            entry.file = r.file(node, what + " mesh");
            ModelPlacement placement;
            if (o["scale"])
                placement.scale = r.positive(o["scale"], what + " scale");
            if (o["translation"])
                placement.translation = r.vector(o["translation"], what + " translation", 3);
            if (o["rotation"])
                placement.rotation =
                    rotationFromDegrees(r.vector(o["rotation"], what + " rotation (roll, pitch, yaw in degrees)", 3));
            const TriangleMesh mesh = loadTriangleMesh(entry.file, placement);
            for (const auto &t : mesh.triangles)
                for (unsigned int v : t)
                    sink.scene.meshTriangles.push_back(mesh.vertices[v]);
            sink.fcl.addMesh(mesh);
        }

        void readOctomapObstacle(const Reader &r, const YAML::Node &, const YAML::Node &node, const std::string &what,
                                 ObstacleSink &sink, SceneObstacle &entry)
        {
            entry.file = r.file(node, what + " octomap");
            OctomapCells leaves = sink.fcl.addOctomapFile(entry.file);
            entry.cells = std::move(leaves.cells);
            entry.cellResolution = leaves.resolution;
        }

        void readOccupancyMapObstacle(const Reader &r, const YAML::Node &o, const YAML::Node &node,
                                      const std::string &what, ObstacleSink &sink, SceneObstacle &entry)
        {
            Scene &scene = sink.scene;
            entry.file = r.file(node, what + " occupancy_map");
            auto grid = std::make_shared<OccupancyGrid>(OccupancyGrid::load(entry.file));
            if (grid->dim() != scene.dim)
                r.fail(o, what + ": the occupancy map is " + std::to_string(grid->dim()) + "-D, the scene " +
                              std::to_string(scene.dim) + "-D");
            if (scene.dim == 3)
            {
                // the body against the occupied cells (an OctoMap of exact boxes)
                sink.fcl.addOccupancyGrid(*grid);
                entry.cellResolution = grid->resolution();
                std::size_t index = 0;  // the cells in addOccupancyGrid's order
                for (int z = 0; z < grid->cells().z(); ++z)
                    for (int y = 0; y < grid->cells().y(); ++y)
                        for (int x = 0; x < grid->cells().x(); ++x, ++index)
                            if (grid->occupiedAt(index))
                                entry.cells.push_back(
                                    {grid->origin() + (Vec3(x, y, z).array() + 0.5).matrix() * grid->resolution(),
                                     grid->resolution()});
            }
            else
            {
                if (scene.grid)
                    r.fail(o, what + ": a scene holds at most one occupancy map");
                scene.grid = grid;
            }
        }

        void readBoxObstacle(const Reader &r, const YAML::Node &, const YAML::Node &b, const std::string &what,
                             ObstacleSink &sink, SceneObstacle &entry)
        {
            r.requireMap(b, what + " box", {"center", "size"});
            entry.center = r.vector(r.required(b, "center", what + " box"), what + " box center", 3);
            entry.size = r.vector(r.required(b, "size", what + " box"), what + " box size", 3);
            for (int a = 0; a < 3; ++a)
                if (entry.size[a] <= 0.0)
                    r.fail(b["size"], what + " box size must be > 0 in every axis");
            sink.fcl.addBox(entry.center, entry.size);
        }

        void readCylinderObstacle(const Reader &r, const YAML::Node &, const YAML::Node &c, const std::string &what,
                                  ObstacleSink &sink, SceneObstacle &entry)
        {
            r.requireMap(c, what + " cylinder", {"center", "radius", "height"});
            entry.center = r.vector(r.required(c, "center", what + " cylinder"), what + " cylinder center", 3);
            const double radius = r.positive(r.required(c, "radius", what + " cylinder"), what + " cylinder radius");
            const double height = r.positive(r.required(c, "height", what + " cylinder"), what + " cylinder height");
            entry.size = Vec3(2 * radius, 2 * radius, height);
            sink.fcl.addCylinder(entry.center, radius, height);
        }

        void readSphereObstacle(const Reader &r, const YAML::Node &, const YAML::Node &s, const std::string &what,
                                ObstacleSink &sink, SceneObstacle &entry)
        {
            r.requireMap(s, what + " sphere", {"center", "radius"});
            entry.center = r.vector(r.required(s, "center", what + " sphere"), what + " sphere center", 3);
            const double radius = r.positive(r.required(s, "radius", what + " sphere"), what + " sphere radius");
            entry.size = Vec3::Constant(2 * radius);
            sink.fcl.addSphere(entry.center, radius);
        }

        /// The obstacle kinds a scene names, in the order an entry's keys are matched: a new kind is
        /// one row here and its reader above.
        const ObstacleKind kObstacleKinds[] = {
            {"point_cloud", {}, readPointCloudObstacle},
            {"mesh", {"scale", "translation", "rotation"}, readMeshObstacle},
            {"octomap", {}, readOctomapObstacle},
            {"occupancy_map", {}, readOccupancyMapObstacle},
            {"box", {}, readBoxObstacle},
            {"cylinder", {}, readCylinderObstacle},
            {"sphere", {}, readSphereObstacle},
        };

        void readObstacles(const Reader &r, const YAML::Node &list, Scene &scene, FclObstacles &fcl)
        {
            if (!list.IsSequence())
                r.fail(list, "'obstacles' must be a list");
            ObstacleSink sink{scene, fcl};
            for (std::size_t i = 0; i < list.size(); ++i)
            {
                const YAML::Node o = list[i];
                const std::string what = "obstacle " + std::to_string(i + 1);
                if (!o.IsMap())
                    r.fail(o, what + " must be a map");
                const ObstacleKind *kind = nullptr;
                for (const ObstacleKind &k : kObstacleKinds)
                    if (o[k.key])
                    {
                        kind = &k;
                        break;
                    }
                if (kind == nullptr)
                {
                    std::string names;
                    for (const ObstacleKind &k : kObstacleKinds)
                        names += (names.empty() ? "" : ", ") + std::string(k.key);
                    r.fail(o, what + " must be one of " + names);
                }
                std::set<std::string> allowed{kind->key};
                allowed.insert(kind->extraKeys.begin(), kind->extraKeys.end());
                r.requireMap(o, what, allowed);
                SceneObstacle entry;
                entry.kind = kind->key;
                try
                {
                    kind->read(r, o, o[kind->key], what, sink, entry);
                }
                catch (const SceneError &)
                {
                    throw;
                }
                catch (const std::exception &e)
                {
                    // the readers' messages name the file and what is wrong
                    r.fail(o, what + ": " + e.what());
                }
                scene.obstacleEntries.push_back(entry);
            }
        }

        /// An OMPL.app problem file's [problem] section: world mesh, start, goal, volume.
        struct OmplAppProblem
        {
            std::string world;
            Vec3 start = Vec3::Zero(), goal = Vec3::Zero(), low = Vec3::Zero(), high = Vec3::Zero();
            bool hasVolume = false;
        };

        OmplAppProblem readOmplAppProblem(const std::string &path, double scale)
        {
            auto bad = [&](const std::string &what)
            { throw SceneError("flatlattice: OMPL.app problem '" + path + "': " + what); };
            std::istringstream in;
            try
            {
                in.str(detail::readWholeFile(path));
            }
            catch (const std::runtime_error &e)
            {
                bad(e.what());
            }
            std::map<std::string, std::string> values;
            std::string line, section;
            for (int lineNo = 1; std::getline(in, line); ++lineNo)
            {
                const auto comment = line.find_first_of("#;");
                if (comment != std::string::npos)
                    line.erase(comment);
                const auto first = line.find_first_not_of(" \t\r");
                if (first == std::string::npos)
                    continue;
                line = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
                if (line.front() == '[')
                {
                    if (line.back() != ']')
                        bad("line " + std::to_string(lineNo) + ": a section needs ']'");
                    section = line.substr(1, line.size() - 2);
                    continue;
                }
                const auto eq = line.find('=');
                if (eq == std::string::npos)
                    bad("line " + std::to_string(lineNo) + ": expected key = value");
                auto trim = [](std::string t)
                {
                    const auto a = t.find_first_not_of(" \t");
                    const auto b = t.find_last_not_of(" \t");
                    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
                };
                if (section == "problem")
                    values[trim(line.substr(0, eq))] = trim(line.substr(eq + 1));
            }
            auto number = [&](const std::string &key, bool required, double fallback)
            {
                const auto it = values.find(key);
                if (it == values.end())
                {
                    if (required)
                        bad("[problem] needs '" + key + "'");
                    return fallback;
                }
                std::size_t used = 0;
                double v = 0.0;
                try
                {
                    v = std::stod(it->second, &used);
                }
                catch (const std::exception &)
                {
                    used = 0;
                }
                if (used != it->second.size() || !std::isfinite(v))
                    bad("'" + key + "' must be a finite number (got '" + detail::excerpt(it->second) + "')");
                return v;
            };
            OmplAppProblem p;
            const auto world = values.find("world");
            if (world == values.end() || world->second.empty())
                bad("[problem] needs 'world' (the environment mesh)");
            const auto slash = path.find_last_of('/');
            p.world = world->second.front() == '/' || slash == std::string::npos
                          ? world->second
                          : path.substr(0, slash + 1) + world->second;
            for (int a = 0; a < 3; ++a)
            {
                const std::string axis(1, "xyz"[a]);
                p.start[a] = scale * number("start." + axis, true, 0.0);
                p.goal[a] = scale * number("goal." + axis, true, 0.0);
            }
            p.hasVolume = values.count("volume.min.x") > 0;
            if (p.hasVolume)
                for (int a = 0; a < 3; ++a)
                {
                    const std::string axis(1, "xyz"[a]);
                    p.low[a] = scale * number("volume.min." + axis, true, 0.0);
                    p.high[a] = scale * number("volume.max." + axis, true, 0.0);
                }
            return p;
        }

        FlatState readState(const Reader &r, const YAML::Node &n, const std::string &what, unsigned int dim,
                            const Vec3 *defaultPosition = nullptr)
        {
            FlatState s;
            if (defaultPosition != nullptr && !n["position"])
                s.p() = *defaultPosition;
            else
                s.p() = r.vector(r.required(n, "position", what), what + " position", dim);
            if (n["velocity"])
                s.v() = r.vector(n["velocity"], what + " velocity", dim);
            if (n["acceleration"])
                s.a() = r.vector(n["acceleration"], what + " acceleration", dim);
            return s;
        }
    }  // namespace

    EllipsoidBody Scene::body() const
    {
        if (!hasBody)
            throw std::logic_error("flatlattice: this scene plans a point robot and has no body");
        if (!bodyParts.empty())
            throw std::logic_error("flatlattice: this scene's body is compound: use Scene::compoundBody()");
        return EllipsoidBody(bodyRadius, bodyHalfHeight);
    }

    CompoundBody Scene::compoundBody() const
    {
        if (!bodyParts.empty())
            return CompoundBody(bodyParts);
        return body();
    }

    namespace
    {
        /// The scene file's YAML, refused when unreadable, too large, malformed or empty.
        YAML::Node parseScene(const Reader &r)
        {
            std::string text;
            try
            {
                text = detail::readWholeFile(r.path());
            }
            catch (const std::runtime_error &e)
            {
                r.fail(e.what());
            }
            if (text.size() > kMaxSceneBytes)
                r.fail("is " + std::to_string(text.size()) + " bytes; a scene file holds at most " +
                       std::to_string(kMaxSceneBytes) + " (large data belongs in the files it names)");
            YAML::Node root;
            try
            {
                root = YAML::Load(text);
            }
            catch (const YAML::DeepRecursion &e)
            {
                // yaml-cpp bounds its recursion, but its message for it says "bad file"
                r.fail("nests collections deeper than the YAML reader allows (line " + std::to_string(e.mark.line + 1) +
                       ")");
            }
            catch (const YAML::ParserException &e)
            {
                r.fail("malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                       std::to_string(e.mark.column + 1) + ": " + e.msg);
            }
            catch (const YAML::Exception &e)
            {
                r.fail(std::string("cannot be read: ") + e.what());
            }
            if (!root || root.IsNull())
                r.fail("is empty");
            r.requireMap(root, "the scene",
                         {"bounds", "ompl_app", "obstacles", "body", "limits", "start", "goal", "planner"});
            return root;
        }

        /// `ompl_app`: an OMPL.app problem gives the environment mesh (added to `fcl`), the start,
        /// the goal and the volume.
        std::optional<OmplAppProblem> readOmplApp(const Reader &r, const YAML::Node &root, Scene &scene,
                                                  FclObstacles &fcl)
        {
            if (!root["ompl_app"])
                return std::nullopt;
            std::optional<OmplAppProblem> app;
            const YAML::Node a = root["ompl_app"];
            r.requireMap(a, "ompl_app", {"problem", "scale"});
            const double scale = a["scale"] ? r.positive(a["scale"], "ompl_app scale") : 1.0;
            try
            {
                app = readOmplAppProblem(r.file(r.required(a, "problem", "ompl_app"), "ompl_app problem"), scale);
            }
            catch (const SceneError &e)
            {
                if (std::string(e.what()).find(r.path()) != std::string::npos)
                    throw;
                r.fail(a, std::string("ompl_app: ") + e.what());
            }
            SceneObstacle entry;
            entry.kind = "mesh";
            entry.file = app->world;
            ModelPlacement placement;
            placement.scale = scale;
            try
            {
                const TriangleMesh mesh = loadTriangleMesh(app->world, placement);
                for (const auto &t : mesh.triangles)
                    for (unsigned int v : t)
                        scene.meshTriangles.push_back(mesh.vertices[v]);
                fcl.addMesh(mesh);
                if (!app->hasVolume)
                {
                    app->low = app->high = mesh.vertices.front();
                    for (const Vec3 &v : mesh.vertices)
                    {
                        app->low = app->low.cwiseMin(v);
                        app->high = app->high.cwiseMax(v);
                    }
                }
            }
            catch (const std::exception &e)
            {
                r.fail(a, std::string("ompl_app world: ") + e.what());
            }
            scene.obstacleEntries.push_back(entry);
            return app;
        }

        /// `bounds` (or the OMPL.app problem's volume); they fix the dimension: 2-vectors make a
        /// planar scene.
        void readBounds(const Reader &r, const YAML::Node &root, const std::optional<OmplAppProblem> &app, Scene &scene)
        {
            if (root["bounds"] || !app)
            {
                const YAML::Node bounds = r.required(root, "bounds", "the scene");
                r.requireMap(bounds, "bounds", {"min", "max"});
                const YAML::Node lo = r.required(bounds, "min", "bounds");
                if (!lo.IsSequence() || (lo.size() != 2 && lo.size() != 3))
                    r.fail(lo, "bounds min must be a list of 2 or 3 numbers");
                scene.dim = static_cast<unsigned int>(lo.size());
                if (app && scene.dim != 3)
                    r.fail(lo, "a scene with an OMPL.app problem is 3-D");
                scene.boundsLow = r.vector(lo, "bounds min", scene.dim);
                scene.boundsHigh = r.vector(r.required(bounds, "max", "bounds"), "bounds max", scene.dim);
            }
            else
            {
                scene.dim = 3;
                scene.boundsLow = app->low;
                scene.boundsHigh = app->high;
            }
            for (unsigned int i = 0; i < scene.dim; ++i)
                if (!(scene.boundsLow[static_cast<int>(i)] < scene.boundsHigh[static_cast<int>(i)]))
                    r.fail(root["bounds"],
                           "bounds min must be below max in every axis (axis " + std::to_string(i) + ")");
        }

        /// An ellipsoid (radius, half_height) or a sphere (radius) of a `body` or of one of its parts.
        EllipsoidBody readEllipsoid(const Reader &r, const YAML::Node &b, const std::string &what,
                                    const std::string &type)
        {
            const double radius = r.positive(r.required(b, "radius", what), what + " radius");
            if (type == "sphere")
            {
                if (b["half_height"])
                    r.fail(b["half_height"], "a sphere " + what + " has no half_height");
                return EllipsoidBody(radius, radius);
            }
            return EllipsoidBody(radius, r.positive(r.required(b, "half_height", what), what + " half_height"));
        }

        /// The most parts a compound body may have (every part is checked at every instant).
        constexpr std::size_t kMaxBodyParts = 64;

        /// `body`: an ellipsoid (radius, half_height), a sphere (radius), or a compound body
        /// (`parts`: ellipsoids and spheres with an `offset` in the body frame).
        void readBody(const Reader &r, const YAML::Node &root, Scene &scene)
        {
            if (!root["body"])
                return;
            const YAML::Node b = root["body"];
            if (!b.IsMap())
                r.fail(b, "body must be a map");
            const std::string type = b["type"] ? r.text(b["type"], "body type") : "ellipsoid";
            if (type != "ellipsoid" && type != "sphere" && type != "compound")
                r.fail(b["type"],
                       "body type must be ellipsoid, sphere or compound (got '" + detail::excerpt(type) + "')");
            scene.hasBody = true;
            if (type != "compound")
            {
                r.requireMap(b, "body", {"type", "radius", "half_height"});
                const EllipsoidBody body = readEllipsoid(r, b, "body", type);
                scene.sphereBody = type == "sphere";
                scene.bodyRadius = body.radius();
                scene.bodyHalfHeight = body.halfHeight();
                return;
            }
            r.requireMap(b, "compound body", {"type", "parts"});
            const YAML::Node list = r.required(b, "parts", "compound body");
            if (!list.IsSequence() || list.size() == 0 || list.size() > kMaxBodyParts)
                r.fail(list, "compound body parts must be a list of 1 to " + std::to_string(kMaxBodyParts) + " parts");
            for (std::size_t i = 0; i < list.size(); ++i)
            {
                const YAML::Node part = list[i];
                const std::string what = "body part " + std::to_string(i + 1);
                if (!part.IsMap())
                    r.fail(part, what + " must be a map");
                r.requireMap(part, what, {"type", "radius", "half_height", "offset"});
                const std::string partType = part["type"] ? r.text(part["type"], what + " type") : "ellipsoid";
                if (partType != "ellipsoid" && partType != "sphere")
                    r.fail(part["type"],
                           what + " type must be ellipsoid or sphere (got '" + detail::excerpt(partType) + "')");
                const EllipsoidBody shape = readEllipsoid(r, part, what, partType);
                const Vec3 offset = part["offset"] ? r.vector(part["offset"], what + " offset", 3) : Vec3::Zero();
                scene.bodyParts.push_back({shape, offset});
            }
            const CompoundBody body(scene.bodyParts);
            scene.bodyRadius = body.reach();  // (what a sphere around it would need)
            scene.bodyHalfHeight = body.reach();
        }

        /// `limits`: the derivatives' bounds and norm, the thrust range, the tilt and body-rate limits.
        void readLimits(const Reader &r, const YAML::Node &root, Scene &scene)
        {
            if (!root["limits"])
                return;
            const YAML::Node l = root["limits"];
            r.requireMap(l, "limits",
                         {"velocity", "acceleration", "jerk", "norm", "thrust_min", "thrust_max", "tilt_max",
                          "body_rate_max", "yaw_rate_max", "fov_half_angle", "fov_min_speed"});
            if (l["velocity"])
                scene.limits.velocity = r.positive(l["velocity"], "limits velocity");
            if (l["acceleration"])
                scene.limits.acceleration = r.positive(l["acceleration"], "limits acceleration");
            if (l["jerk"])
                scene.limits.jerk = r.positive(l["jerk"], "limits jerk");
            if (l["norm"])
            {
                const std::string norm = r.text(l["norm"], "limits norm");
                if (norm == "inf")
                    scene.limitNorm = LimitNorm::Infinity;
                else if (norm == "2")
                    scene.limitNorm = LimitNorm::Euclidean;
                else
                    r.fail(l["norm"], "limits norm must be inf or 2 (got '" + detail::excerpt(norm) + "')");
            }
            scene.limits.norm = scene.limitNorm;
            if (l["thrust_min"])
            {
                scene.thrustMin = r.number(l["thrust_min"], "limits thrust_min");
                if (scene.thrustMin < 0.0)
                    r.fail(l["thrust_min"],
                           "limits thrust_min must be >= 0 (got " + detail::excerpt(l["thrust_min"].Scalar()) + ")");
            }
            if (l["thrust_max"])
                scene.thrustMax = r.positive(l["thrust_max"], "limits thrust_max");
            if (scene.thrustMin > scene.thrustMax)
                r.fail(l["thrust_min"], "limits thrust_min must not exceed thrust_max (got " +
                                            detail::excerpt(l["thrust_min"].Scalar()) + " > " +
                                            detail::excerpt(l["thrust_max"].Scalar()) + ")");
            if (l["tilt_max"])
            {
                scene.tiltMax = r.positive(l["tilt_max"], "limits tilt_max");
                if (scene.tiltMax > 180.0)
                    r.fail(l["tilt_max"], "limits tilt_max must be in (0, 180] degrees (got " +
                                              detail::excerpt(l["tilt_max"].Scalar()) + ")");
            }
            if (l["body_rate_max"])
                scene.bodyRateMax = r.positive(l["body_rate_max"], "limits body_rate_max");
            if (l["yaw_rate_max"])
            {
                scene.yawRateMax = r.positive(l["yaw_rate_max"], "limits yaw_rate_max");
                scene.planYaw = true;
            }
            if (l["fov_half_angle"])
            {
                scene.fovHalfAngle = r.positive(l["fov_half_angle"], "limits fov_half_angle");
                if (scene.fovHalfAngle > 180.0)
                    r.fail(l["fov_half_angle"], "limits fov_half_angle must be in (0, 180] degrees (got " +
                                                    detail::excerpt(l["fov_half_angle"].Scalar()) + ")");
                if (!scene.planYaw)
                    r.fail(l["fov_half_angle"],
                           "limits fov_half_angle needs limits yaw_rate_max (the heading is the "
                           "planned yaw)");
            }
            if (l["fov_min_speed"])
            {
                if (!l["fov_half_angle"])
                    r.fail(l["fov_min_speed"], "limits fov_min_speed needs limits fov_half_angle");
                scene.fovMinSpeed = r.positive(l["fov_min_speed"], "limits fov_min_speed");
            }
        }

        /// `start`: a state (position from the OMPL.app problem when it has one and the scene none).
        YAML::Node readStart(const Reader &r, const YAML::Node &root, const std::optional<OmplAppProblem> &app,
                             Scene &scene)
        {
            const YAML::Node start =
                app && !root["start"] ? YAML::Node(YAML::NodeType::Map) : r.required(root, "start", "the scene");
            r.requireMap(start, "start", {"position", "velocity", "acceleration", "yaw"});
            scene.start = readState(r, start, "start", scene.dim, app ? &app->start : nullptr);
            if (start["yaw"])
                scene.start.yaw = r.number(start["yaw"], "start yaw");
            return start;
        }

        /// `goal`: a state and its tolerances.
        YAML::Node readGoal(const Reader &r, const YAML::Node &root, const std::optional<OmplAppProblem> &app,
                            Scene &scene)
        {
            const YAML::Node goal = r.required(root, "goal", "the scene");
            r.requireMap(goal, "goal",
                         {"position", "tolerance", "velocity", "velocity_tolerance", "acceleration",
                          "acceleration_tolerance", "yaw", "yaw_tolerance"});
            scene.goalState = readState(r, goal, "goal", scene.dim, app ? &app->goal : nullptr);
            if (goal["yaw"] && !goal["yaw_tolerance"])
                r.fail(goal["yaw"], "goal yaw needs goal yaw_tolerance (rad)");
            if (goal["yaw_tolerance"] && !goal["yaw"])
                r.fail(goal["yaw_tolerance"], "goal yaw_tolerance needs goal yaw (rad)");
            if (goal["yaw"])
            {
                scene.goalState.yaw = r.number(goal["yaw"], "goal yaw");
                scene.goalYawTolerance = r.number(goal["yaw_tolerance"], "goal yaw_tolerance");
                if (scene.goalYawTolerance < 0.0)
                    r.fail(goal["yaw_tolerance"], "goal yaw_tolerance must be >= 0");
            }
            scene.goal = scene.goalState.p();
            scene.goalTolerance = r.positive(r.required(goal, "tolerance", "goal"), "goal tolerance");
            if (goal["velocity_tolerance"])
            {
                scene.goalVelocityTolerance = r.number(goal["velocity_tolerance"], "goal velocity_tolerance");
                if (scene.goalVelocityTolerance < 0.0)
                    r.fail(goal["velocity_tolerance"], "goal velocity_tolerance must be >= 0");
            }
            if (goal["acceleration_tolerance"])
            {
                scene.goalAccelerationTolerance =
                    r.number(goal["acceleration_tolerance"], "goal acceleration_tolerance");
                if (scene.goalAccelerationTolerance < 0.0)
                    r.fail(goal["acceleration_tolerance"], "goal acceleration_tolerance must be >= 0");
            }
            return goal;
        }

        /// `planner`: its name and time limit; every other key is a planner parameter, kept as text.
        void readPlanner(const Reader &r, const YAML::Node &root, Scene &scene)
        {
            if (!root["planner"])
                return;
            const YAML::Node p = root["planner"];
            if (!p.IsMap())
                r.fail(p, "planner must be a map");
            r.requireUniqueKeys(p, "planner");
            for (const auto &kv : p)
            {
                const std::string key = r.keyOf(kv.first, "planner");
                if (key == "name")
                    scene.plannerName = r.text(kv.second, "planner name");
                else if (key == "time_limit")
                    scene.timeLimit = r.positive(kv.second, "planner time_limit");
                else
                {
                    if (!kv.second.IsScalar())
                        r.fail(kv.second, "planner " + detail::excerpt(key) + " must be a single value");
                    if (key == "order")
                    {
                        const double o = r.number(kv.second, "planner order");
                        if (o != std::floor(o) || o < 1 || o > kMaxOrder)
                            r.fail(kv.second, "planner order must be 1, 2, 3 or 4");
                        scene.order = static_cast<unsigned int>(o);
                    }
                    scene.plannerParams.emplace_back(key, scalarText(kv.second));
                }
            }
        }

        /// A state of order k holds position and k - 1 derivatives: what it cannot hold is refused,
        /// never ignored (a goal velocity at order 1 would be "reached" at any speed).
        void refuseBeyondTheOrder(const Reader &r, const YAML::Node &root, const YAML::Node &start,
                                  const YAML::Node &goal, const Scene &scene)
        {
            const auto refuse =
                [&](const YAML::Node &map, const std::string &where, const char *key, unsigned int least)
            {
                if (map[key] && scene.order < least)
                    r.fail(map[key], where + " " + key + " needs planner order >= " + std::to_string(least) +
                                         ": the states of order " + std::to_string(scene.order) + " hold " +
                                         (scene.order == 1 ? "position only" : "position and velocity only"));
            };
            refuse(start, "start", "velocity", 2);
            refuse(start, "start", "acceleration", 3);
            refuse(goal, "goal", "velocity", 2);
            refuse(goal, "goal", "velocity_tolerance", 2);
            refuse(goal, "goal", "acceleration", 3);
            refuse(goal, "goal", "acceleration_tolerance", 3);
            // a yaw is planned with yaw-rate inputs, bounded by yaw_rate_max
            for (const auto &[map, where] : {std::pair<const YAML::Node &, const char *>{start, "start"},
                                             std::pair<const YAML::Node &, const char *>{goal, "goal"}})
                if (map["yaw"] && !scene.planYaw)
                    r.fail(map["yaw"], std::string(where) +
                                           " yaw needs limits yaw_rate_max (rad/s): the yaw is planned with yaw-rate "
                                           "inputs within it");
            // body rates need jerk: below order 3 the attitude jumps between primitives
            if (root["limits"] && root["limits"]["body_rate_max"] && scene.order < 3)
                r.fail(root["limits"]["body_rate_max"],
                       "limits body_rate_max needs planner order >= 3 (got " + std::to_string(scene.order) +
                           "): below jerk control the attitude jumps between primitives");
        }

        /// The start and the goal inside the bounds.
        void requireQueryInBounds(const Reader &r, const YAML::Node &root, const Scene &scene)
        {
            for (const auto &[what, p] : {std::pair<const char *, Vec3>{"start", scene.start.p()},
                                          std::pair<const char *, Vec3>{"goal", scene.goal}})
                for (unsigned int i = 0; i < scene.dim; ++i)
                    if (!(p[i] >= scene.boundsLow[i] && p[i] <= scene.boundsHigh[i]))
                        r.fail(root[what],
                               std::string("the ") + what + " is outside the bounds (axis " + std::to_string(i) + ")");
        }

        /// What the obstacles and the body may be together: an occupancy map alone, for a point robot.
        void requireACollisionModel(const Reader &r, const YAML::Node &root, const Scene &scene)
        {
            if (scene.grid && !scene.obstacles->members().empty())
                r.fail(root["obstacles"], "an occupancy map cannot be combined with other obstacles (so far)");
            if (scene.grid && scene.hasBody)
                r.fail(root["body"],
                       "a scene with an occupancy map plans a point robot (inflate the map instead of a body)");
            if (!scene.grid && !scene.hasBody)
                r.fail(root, "the scene needs 'body' (or a 2-D occupancy map, for a point robot)");
        }
    }  // namespace

    Scene Scene::load(const std::string &path)
    {
        const Reader r(path);
        const YAML::Node root = parseScene(r);
        Scene scene;
        scene.path = path;
        scene.obstacles = std::make_shared<ObstacleGroup>();
        try
        {
            auto fcl = std::make_shared<FclObstacles>();
            const std::optional<OmplAppProblem> app = readOmplApp(r, root, scene, *fcl);
            readBounds(r, root, app, scene);
            readBody(r, root, scene);
            readLimits(r, root, scene);
            const YAML::Node start = readStart(r, root, app, scene);
            const YAML::Node goal = readGoal(r, root, app, scene);
            readPlanner(r, root, scene);
            refuseBeyondTheOrder(r, root, start, goal, scene);
            // The query is checked before the obstacles are read and their structures built (a
            // large cloud's field takes seconds): a start or goal outside the bounds fails first.
            requireQueryInBounds(r, root, scene);
            if (root["obstacles"])
                readObstacles(r, root["obstacles"], scene, *fcl);
            if (fcl->objectCount() > 0)
                scene.obstacles->add(fcl);
            requireACollisionModel(r, root, scene);
        }
        catch (const SceneError &)
        {
            throw;
        }
        catch (const YAML::Exception &e)
        {
            r.fail("line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1) + ": " +
                   e.msg);
        }
        return scene;
    }

    ompl::base::StateValidityCheckerPtr makeSceneValidityChecker(const Scene &scene,
                                                                 const ompl::base::SpaceInformationPtr &si,
                                                                 bool headingOnStates)
    {
        if (scene.grid)
            return std::make_shared<GridValidityChecker>(si, scene.grid);
        // OMPL's planners meet the scene's thrust and tilt limits (and, asked, its heading
        // constraint) at their states, as LatticePlanner does along its primitives
        EllipsoidCheckSettings settings;
        settings.thrustMin = scene.thrustMin;
        settings.thrustMax = scene.thrustMax;
        settings.tiltMaxDeg = scene.tiltMax;
        if (headingOnStates)
        {
            settings.headingHalfAngleDeg = scene.fovHalfAngle;
            settings.headingMinSpeed = scene.fovMinSpeed;
        }
        return std::make_shared<EllipsoidValidityChecker>(si, scene.compoundBody(), scene.obstacles, settings);
    }

    void configureLatticePlanner(const Scene &scene, LatticePlanner &planner,
                                 const std::vector<std::pair<std::string, std::string>> &overrides)
    {
        auto fail = [&](const std::string &what)
        { throw SceneError("flatlattice: scene '" + scene.path + "': " + what); };
        planner.setLimitNorm(scene.limitNorm == LimitNorm::Infinity ? 0 : 2);
        planner.setThrustMin(scene.thrustMin);
        planner.setThrustMax(scene.thrustMax);
        planner.setTiltMax(scene.tiltMax);
        planner.setBodyRateMax(scene.bodyRateMax);
        if (scene.planYaw)
        {
            planner.setYawRateMax(scene.yawRateMax);
            planner.setGoalYawTolerance(scene.goalYawTolerance);
        }
        planner.setFovHalfAngle(scene.fovHalfAngle);  // (the planner refuses it without the yaw planned)
        planner.setFovMinSpeed(scene.fovMinSpeed);
        planner.setGoalVelocityTolerance(scene.goalVelocityTolerance);
        planner.setGoalAccelerationTolerance(scene.goalAccelerationTolerance);
        auto set = [&](const std::string &key, const std::string &value)
        {
            if (!planner.params().hasParam(key))
                fail("the planner " + planner.getName() + " has no parameter '" + detail::excerpt(key) + "'");
            // OMPL's ParamSet logs why a value is rejected and returns false: keep that text for
            // the one error message instead of letting it reach the log
            CaptureLog capture;
            bool ok = false;
            try
            {
                ok = planner.params().setParam(key, value);
            }
            catch (const std::exception &e)
            {
                capture.text = e.what();
            }
            if (!ok)
                fail("planner parameter " + detail::excerpt(key) + " = " + detail::excerpt(value) + " was rejected" +
                     (capture.text.empty() ? "" : ": " + capture.text));
        };
        for (const auto &[key, value] : scene.plannerParams)
            set(key, value);
        for (const auto &[key, value] : overrides)
        {
            if (key == "order" && value != std::to_string(scene.order))
                fail("the order is the scene's (" + std::to_string(scene.order) + "); change it in the scene file");
            set(key, value);
        }
    }

    ScenePlanning makeScenePlanning(const Scene &scene, const std::string &plannerName,
                                    const std::vector<std::pair<std::string, std::string>> &overrides)
    {
        auto fail = [&](const std::string &what)
        { throw SceneError("flatlattice: scene '" + scene.path + "': " + what); };
        ScenePlanning out;
        out.space = std::make_shared<FlatStateSpace>(scene.dim, scene.order, scene.limits, scene.planYaw);
        out.space->setPositionBounds(scene.boundsLow, scene.boundsHigh);
        out.si = std::make_shared<ompl::base::SpaceInformation>(out.space);
        out.si->setStateValidityChecker(makeSceneValidityChecker(scene, out.si));
        out.si->setup();

        const std::string name = plannerName.empty() ? scene.plannerName : plannerName;
        if (name != "LatticePlanner")
            fail("unknown planner '" + detail::excerpt(name) + "' (known: LatticePlanner)");
        auto planner = std::make_shared<LatticePlanner>(out.si);
        configureLatticePlanner(scene, *planner, overrides);
        out.planner = planner;

        ompl::base::ScopedState<FlatStateSpace> start(out.space), goal(out.space);
        out.space->setFlatState(start.get(), scene.start);
        out.space->setFlatState(goal.get(), scene.goalState);
        if (!out.si->satisfiesBounds(start.get()))
            fail("the start is outside the bounds or beyond the limits");
        if (!out.si->isValid(start.get()))
            fail("the start is in collision");
        if (!out.si->satisfiesBounds(goal.get()))
            fail("the goal is outside the bounds or beyond the limits");
        if (!out.si->isValid(goal.get()))
            fail("the goal is in collision");
        out.pdef = makeProblemDefinition(out.si, scene.start, scene.goalState, scene.goalTolerance);
        planner->setProblemDefinition(out.pdef);
        return out;
    }
}  // namespace flatlattice
