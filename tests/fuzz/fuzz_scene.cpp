// Fuzz target: Scene::load and makeScenePlanning on arbitrary bytes. The contract: a SceneError
// naming the problem, never another exception, a crash or a hang. The first byte chooses the
// reader: 'G' an occupancy map (OccupancyGrid::load, std::runtime_error), anything else a scene.
#include "FuzzFiles.h"

#include <flatlattice/collision/OccupancyGrid.h>
#include <flatlattice/io/Scene.h>

#include <ompl/util/Console.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    static const bool quiet = (ompl::msg::setLogLevel(ompl::msg::LOG_NONE), true);
    (void)quiet;
    if (size == 0)
        return 0;
    if (data[0] == 'G')
    {
        const std::string path = flatlattice::fuzz::writeInput("input-grid.yaml", data + 1, size - 1);
        try
        {
            (void)flatlattice::OccupancyGrid::load(path);
        }
        catch (const std::runtime_error &)
        {
        }
        return 0;
    }
    const std::string path = flatlattice::fuzz::writeInput("input-scene.yaml", data + 1, size - 1);
    try
    {
        const flatlattice::Scene scene = flatlattice::Scene::load(path);
        (void)flatlattice::makeScenePlanning(scene);
    }
    catch (const flatlattice::SceneError &)
    {
    }
    return 0;
}
