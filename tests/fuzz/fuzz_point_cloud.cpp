// Fuzz target: readPointCloud on arbitrary bytes, as .ply ('P' first), .pcd ('C') or .xyz (else).
// The contract: std::runtime_error naming the problem, never another exception, a crash or a hang;
// a cloud that reads is accepted or rejected (non-finite points) by PointCloudObstacles.
#include "FuzzFiles.h"

#include <flatlattice/collision/PointCloudObstacles.h>

#include <ompl/util/Console.h>

#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    static const bool quiet = (ompl::msg::setLogLevel(ompl::msg::LOG_NONE), true);
    (void)quiet;
    if (size == 0)
        return 0;
    const char *extension = data[0] == 'P' ? "ply" : data[0] == 'C' ? "pcd" : "xyz";
    const std::string path = flatlattice::fuzz::writeInput(std::string("input.") + extension, data + 1, size - 1);
    std::vector<flatlattice::Vec3> points;
    try
    {
        points = flatlattice::readPointCloud(path);
    }
    catch (const std::runtime_error &)
    {
        return 0;
    }
    if (points.size() > 100000)
        return 0;  // valid and large: building its structures is not what this target tests
    try
    {
        // a field of at most 2^16 voxels: the default 2^26 is right for a map, but a few points
        // spread over 1e10 m then cost 0.8 GB and seconds per input, which is not what this tests
        flatlattice::PointCloudSettings settings;
        settings.maxDistanceFieldVoxels = std::size_t{1} << 16;
        const flatlattice::PointCloudObstacles cloud(std::move(points), settings);
        (void)cloud.clearanceBound(flatlattice::Vec3(0, 0, 0));
    }
    catch (const std::invalid_argument &)
    {
    }
    return 0;
}
