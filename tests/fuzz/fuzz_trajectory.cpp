// Fuzz target: trajectoryFromJson on arbitrary text. The contract: std::runtime_error naming the
// problem, never another exception, a crash or a hang; a trajectory that reads writes back to JSON
// that reads again to the same primitives, bit for bit.
#include <flatlattice/io/TrajectoryIO.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const std::string text(reinterpret_cast<const char *>(data), size);
    try
    {
        const flatlattice::Trajectory t = flatlattice::trajectoryFromJson(text);
        const std::string again = flatlattice::trajectoryToJson(t);
        if (flatlattice::trajectoryToJson(flatlattice::trajectoryFromJson(again)) != again)
            std::abort();  // the round trip must be exact
    }
    catch (const std::runtime_error &)
    {
    }
    return 0;
}
