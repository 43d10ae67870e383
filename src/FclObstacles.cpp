#include "flatlattice/FclObstacles.h"

#include "Files.h"
#include "Validate.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcl/fcl.h>
#include <octomap/OcTree.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace flatlattice
{
    namespace
    {
        void collectTriangles(const aiScene *scene, const aiNode *node, const aiMatrix4x4 &parent, TriangleMesh &out)
        {
            const aiMatrix4x4 transform = parent * node->mTransformation;
            for (unsigned int m = 0; m < node->mNumMeshes; ++m)
            {
                const aiMesh *mesh = scene->mMeshes[node->mMeshes[m]];
                const auto base = static_cast<unsigned int>(out.vertices.size());
                for (unsigned int v = 0; v < mesh->mNumVertices; ++v)
                {
                    const aiVector3D p = transform * mesh->mVertices[v];
                    out.vertices.emplace_back(static_cast<double>(p.x), static_cast<double>(p.y),
                                              static_cast<double>(p.z));
                }
                for (unsigned int f = 0; f < mesh->mNumFaces; ++f)
                {
                    const aiFace &face = mesh->mFaces[f];
                    if (face.mNumIndices == 3)  // points and lines are not surfaces
                        out.triangles.push_back(
                            {{base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]}});
                }
            }
            for (unsigned int c = 0; c < node->mNumChildren; ++c)
                collectTriangles(scene, node->mChildren[c], transform, out);
        }

        void requireReadable(const std::string &path)
        {
            if (const std::string why = detail::unreadableFile(path); !why.empty())
                throw std::runtime_error("flatlattice: cannot open '" + path + "': it " + why);
            std::ifstream in(path, std::ios::binary);
            if (!in)
                throw std::runtime_error("flatlattice: cannot open '" + path + "'");
        }

        fcl::Transform3d bodyTransform(const BodyPose &pose)
        {
            // Any rotation whose third column is z_B: the body is symmetric about that axis.
            fcl::Transform3d tf = fcl::Transform3d::Identity();
            const Vec3 zb = pose.zAxis.normalized();
            const Vec3 helper = std::abs(zb.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
            const Vec3 yb = zb.cross(helper).normalized();
            tf.linear().col(0) = yb.cross(zb);
            tf.linear().col(1) = yb;
            tf.linear().col(2) = zb;
            tf.translation() = pose.position;
            return tf;
        }
    }  // namespace

    TriangleMesh loadTriangleMesh(const std::string &path, const ModelPlacement &placement)
    {
        detail::requirePositive("mesh scale", placement.scale);
        detail::requireFiniteVector("mesh translation", placement.translation);
        const Eigen::Matrix3d &R = placement.rotation;
        if (!R.allFinite() || !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-9) || R.determinant() < 0)
            throw std::invalid_argument("flatlattice: mesh rotation must be a rotation matrix");
        requireReadable(path);
        Assimp::Importer importer;
        const aiScene *scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
        if (scene == nullptr || scene->mRootNode == nullptr)
            throw std::runtime_error("flatlattice: cannot read mesh '" + path + "': " + importer.GetErrorString());
        TriangleMesh mesh;
        collectTriangles(scene, scene->mRootNode, aiMatrix4x4(), mesh);
        if (mesh.triangles.empty())
            throw std::runtime_error("flatlattice: mesh '" + path + "' has no triangles");
        for (Vec3 &v : mesh.vertices)
        {
            v = R * (placement.scale * v) + placement.translation;
            if (!v.allFinite())
                throw std::runtime_error("flatlattice: mesh '" + path + "' has a vertex that is not finite");
        }
        return mesh;
    }

    struct FclObstacles::Impl
    {
        struct Object
        {
            std::shared_ptr<fcl::CollisionObjectd> object;
            Vec3 lo, hi;  // world bounding box
            std::string what;
        };
        std::vector<Object> objects;

        void add(std::shared_ptr<fcl::CollisionGeometryd> geometry, const fcl::Transform3d &tf, std::string what)
        {
            auto object = std::make_shared<fcl::CollisionObjectd>(std::move(geometry), tf);
            object->computeAABB();
            const auto &box = object->getAABB();
            objects.push_back({std::move(object), box.min_, box.max_, std::move(what)});
        }
    };

    FclObstacles::FclObstacles() : impl_(std::make_unique<Impl>()) {}

    FclObstacles::~FclObstacles() = default;

    std::size_t FclObstacles::objectCount() const
    {
        return impl_->objects.size();
    }

    void FclObstacles::addBox(const Vec3 &center, const Vec3 &size)
    {
        detail::requireFiniteVector("box center", center);
        for (int i = 0; i < 3; ++i)
            detail::requirePositive("box size", size[i]);
        fcl::Transform3d tf = fcl::Transform3d::Identity();
        tf.translation() = center;
        impl_->add(std::make_shared<fcl::Boxd>(size), tf, "box");
    }

    void FclObstacles::addCylinder(const Vec3 &center, double radius, double height)
    {
        detail::requireFiniteVector("cylinder center", center);
        detail::requirePositive("cylinder radius", radius);
        detail::requirePositive("cylinder height", height);
        fcl::Transform3d tf = fcl::Transform3d::Identity();
        tf.translation() = center;
        impl_->add(std::make_shared<fcl::Cylinderd>(radius, height), tf, "cylinder");
    }

    void FclObstacles::addSphere(const Vec3 &center, double radius)
    {
        detail::requireFiniteVector("sphere center", center);
        detail::requirePositive("sphere radius", radius);
        fcl::Transform3d tf = fcl::Transform3d::Identity();
        tf.translation() = center;
        impl_->add(std::make_shared<fcl::Sphered>(radius), tf, "sphere");
    }

    void FclObstacles::addMesh(const TriangleMesh &mesh)
    {
        if (mesh.triangles.empty())
            throw std::invalid_argument("flatlattice: a mesh needs at least one triangle");
        std::vector<fcl::Triangle> triangles;
        triangles.reserve(mesh.triangles.size());
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
        {
            const auto &tri = mesh.triangles[t];
            for (unsigned int v : tri)
                if (v >= mesh.vertices.size())
                    throw std::invalid_argument("flatlattice: mesh triangle " + std::to_string(t) + " names vertex " +
                                                std::to_string(v) + " of " + std::to_string(mesh.vertices.size()));
            triangles.emplace_back(tri[0], tri[1], tri[2]);
        }
        for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
            if (!mesh.vertices[v].allFinite())
                throw std::invalid_argument("flatlattice: mesh vertex " + std::to_string(v) + " is not finite");
        auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
        model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(mesh.vertices.size()));
        model->addSubModel(mesh.vertices, triangles);
        model->endModel();
        impl_->add(model, fcl::Transform3d::Identity(), "mesh of " + std::to_string(triangles.size()) + " triangles");
    }

    void FclObstacles::addMeshFile(const std::string &path, const ModelPlacement &placement)
    {
        addMesh(loadTriangleMesh(path, placement));
    }

    void FclObstacles::addOctomapFile(const std::string &path)
    {
        requireReadable(path);
        std::shared_ptr<octomap::OcTree> tree;
        const bool binary = path.size() >= 3 && path.compare(path.size() - 3, 3, ".bt") == 0;
        if (binary)
        {
            tree = std::make_shared<octomap::OcTree>(0.1);
            if (!tree->readBinary(path))
                throw std::runtime_error("flatlattice: cannot read OctoMap binary '" + path + "'");
        }
        else
        {
            std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(path));
            auto *ocTree = dynamic_cast<octomap::OcTree *>(any.get());
            if (ocTree == nullptr)
                throw std::runtime_error("flatlattice: '" + path + "' is not an OctoMap OcTree (.bt or .ot)");
            any.release();
            tree.reset(ocTree);
        }
        if (tree->size() == 0)
            throw std::runtime_error("flatlattice: OctoMap '" + path + "' is empty");
        const auto leaves = tree->getNumLeafNodes();
        impl_->add(
            std::make_shared<fcl::OcTreed>(tree), fcl::Transform3d::Identity(),
            "OctoMap of " + std::to_string(leaves) + " leaves at " + std::to_string(tree->getResolution()) + " m");
    }

    void FclObstacles::addOccupancyGrid(const OccupancyGrid &grid)
    {
        if (grid.dim() != 3)
            throw std::invalid_argument("flatlattice: only a 3-D occupancy grid becomes an OctoMap");
        const double res = grid.resolution();
        for (int a = 0; a < 3; ++a)
        {
            const double k = grid.origin()[a] / res;
            if (std::abs(k - std::round(k)) > 1e-6)
                throw std::invalid_argument(
                    "flatlattice: the occupancy grid's origin must be a whole multiple of its "
                    "resolution to become an OctoMap (axis " +
                    std::to_string(a) + ")");
        }
        auto tree = std::make_shared<octomap::OcTree>(res);
        std::size_t occupied = 0;
        const auto &n = grid.cells();
        for (int z = 0; z < n.z(); ++z)
            for (int y = 0; y < n.y(); ++y)
                for (int x = 0; x < n.x(); ++x)
                {
                    const Vec3 c = grid.origin() + (Vec3(x, y, z).array() + 0.5).matrix() * res;
                    if (!grid.blocked(c))
                        continue;
                    tree->updateNode(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                                      static_cast<float>(c.z())),
                                     true);
                    ++occupied;
                }
        if (occupied == 0)
            return;  // nothing to hit
        tree->updateInnerOccupancy();
        impl_->add(
            std::make_shared<fcl::OcTreed>(tree), fcl::Transform3d::Identity(),
            "occupancy grid of " + std::to_string(occupied) + " occupied cells at " + std::to_string(res) + " m");
    }

    bool FclObstacles::collides(const EllipsoidBody &body, const BodyPose &pose, double margin) const
    {
        const double grow = margin > 0.0 ? margin + kDistanceSlack : 0.0;
        const Vec3 half = body.halfExtents(pose.zAxis).array() + grow;
        const Vec3 lo = pose.position - half, hi = pose.position + half;
        std::shared_ptr<fcl::CollisionObjectd> query, outer;
        for (const auto &o : impl_->objects)
        {
            if ((lo.array() > o.hi.array()).any() || (hi.array() < o.lo.array()).any())
                continue;
            if (margin > 0.0)
            {
                // The body scaled by s = 1 + grow / min(r, h) holds the body grown by `grow` (the
                // ball of radius grow lies in (grow / min(r, h)) E): when even it misses the object,
                // the object is farther than the margin and no distance is needed (GJK distances
                // against a mesh cost far more than a collision test).
                if (!outer)
                {
                    const double s = 1.0 + grow / body.minSemiAxis();
                    outer = std::make_shared<fcl::CollisionObjectd>(
                        std::make_shared<fcl::Ellipsoidd>(s * body.radius(), s * body.radius(), s * body.halfHeight()),
                        bodyTransform(pose));
                }
                fcl::CollisionRequestd request;
                fcl::CollisionResultd result;
                if (fcl::collide(outer.get(), o.object.get(), request, result) == 0)
                    continue;
            }
            if (!query)
                query = std::make_shared<fcl::CollisionObjectd>(
                    std::make_shared<fcl::Ellipsoidd>(body.radius(), body.radius(), body.halfHeight()),
                    bodyTransform(pose));
            fcl::CollisionRequestd request;
            fcl::CollisionResultd result;
            if (fcl::collide(query.get(), o.object.get(), request, result) > 0)
                return true;
            if (margin > 0.0)
            {
                fcl::DistanceRequestd dreq;
                fcl::DistanceResultd dres;
                fcl::distance(query.get(), o.object.get(), dreq, dres);
                if (dres.min_distance <= margin + kDistanceSlack)
                    return true;
            }
        }
        return false;
    }

    double FclObstacles::clearanceBound(const Vec3 &q) const
    {
        double bound = kInfiniteClearance;
        for (const auto &o : impl_->objects)
            bound = std::min(bound, (o.lo - q).cwiseMax(q - o.hi).cwiseMax(0.0).norm());
        return bound;
    }

    double FclObstacles::distance(const EllipsoidBody &body, const BodyPose &pose) const
    {
        double best = kInfiniteClearance;
        fcl::CollisionObjectd query(std::make_shared<fcl::Ellipsoidd>(body.radius(), body.radius(), body.halfHeight()),
                                    bodyTransform(pose));
        for (const auto &o : impl_->objects)
        {
            fcl::CollisionRequestd request;
            fcl::CollisionResultd result;
            if (fcl::collide(&query, o.object.get(), request, result) > 0)
                return 0.0;
            fcl::DistanceRequestd dreq;
            fcl::DistanceResultd dres;
            fcl::distance(&query, o.object.get(), dreq, dres);
            best = std::min(best, std::max(0.0, dres.min_distance - kDistanceSlack));
        }
        return best;
    }

    std::string FclObstacles::describe() const
    {
        std::ostringstream s;
        s << "FCL geometry of " << impl_->objects.size() << " objects";
        for (const auto &o : impl_->objects)
            s << "; " << o.what;
        return s.str();
    }
}  // namespace flatlattice
