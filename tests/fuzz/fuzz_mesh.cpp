// Fuzz target: the mesh and OctoMap readers on arbitrary bytes. The first byte picks the file's
// extension: 'S' .stl, 'O' .obj, 'F' .off, 'P' .ply (loadTriangleMesh, then FclObstacles::addMesh),
// 'B' .bt, 'T' .ot (FclObstacles::addOctomapFile); any other byte by its value mod 6 in that order.
// The rest is the file. What reads is queried: collides() with and without a margin and distance()
// at a few poses, one of them touching the first vertex exactly along +x (where FCL's libccd GJK
// aborts). The scratch folder holds a FIFO named "fifo" for an input to name (an OBJ's mtllib).
// The contract: std::runtime_error naming the problem, never another exception, a crash, a hang
// (the FIFO included) or an allocation beyond the limit.
#include "FuzzFiles.h"

#include <flatlattice/collision/FclObstacles.h>

#include <sys/stat.h>

#include <stdexcept>

namespace
{
    void query(const flatlattice::FclObstacles &obstacles, const std::vector<flatlattice::Vec3> &at)
    {
        const flatlattice::EllipsoidBody bodies[] = {flatlattice::EllipsoidBody(0.3, 0.1),
                                                     flatlattice::EllipsoidBody(0.5, 0.5)};
        for (const flatlattice::Vec3 &p : at)
            for (const auto &body : bodies)
            {
                flatlattice::BodyPose pose;
                pose.position = p;
                (void)obstacles.collides(body, pose);
                (void)obstacles.collides(body, pose, 0.1);
                (void)obstacles.distance(body, pose);
                pose.position = p - flatlattice::Vec3(body.radius(), 0, 0);  // its +x end on p
                (void)obstacles.collides(body, pose, 0.05);
                (void)obstacles.distance(body, pose);
            }
    }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    static const bool fifo = [] { return ::mkfifo((flatlattice::fuzz::scratch() / "fifo").c_str(), 0600) == 0; }();
    (void)fifo;
    if (size == 0)
        return 0;
    static const char *const extensions[] = {"stl", "obj", "off", "ply", "bt", "ot"};
    const char *letters = "SOFPBT";
    const char *const which = std::char_traits<char>::find(letters, 6, static_cast<char>(data[0]));
    const std::size_t kind = which != nullptr ? static_cast<std::size_t>(which - letters) : data[0] % 6u;
    const std::string path =
        flatlattice::fuzz::writeInput(std::string("input.") + extensions[kind], data + 1, size - 1);
    flatlattice::FclObstacles obstacles;
    std::vector<flatlattice::Vec3> at = {flatlattice::Vec3(0, 0, 0), flatlattice::Vec3(1, 1, 1)};
    try
    {
        if (kind >= 4)
            obstacles.addOctomapFile(path);
        else
        {
            const flatlattice::TriangleMesh mesh = flatlattice::loadTriangleMesh(path);
            if (mesh.triangles.size() > 100000)
                return 0;  // valid and large: building its tree is not what this target tests
            obstacles.addMesh(mesh);
            const auto &v = mesh.vertices;
            const auto &t = mesh.triangles.front();
            at.push_back(v[t[0]]);
            at.push_back((v[t[0]] + v[t[1]] + v[t[2]]) / 3);
        }
    }
    catch (const std::runtime_error &)
    {
        return 0;
    }
    query(obstacles, at);
    return 0;
}
