// A main() for the fuzz targets without libFuzzer: runs every file named on the command line, or
// every file in the directories named, through LLVMFuzzerTestOneInput once. Used by the gcc build to
// replay the seed corpus and the regressions (every crash a fuzzer found) as ordinary tests.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size);

namespace
{
    void run(const std::filesystem::path &file)
    {
        std::ifstream in(file, std::ios::binary);
        const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t *>(bytes.data()), bytes.size());
    }
}  // namespace

int main(int argc, char **argv)
{
    std::size_t count = 0;
    for (int i = 1; i < argc; ++i)
    {
        const std::filesystem::path p(argv[i]);
        if (std::filesystem::is_directory(p))
        {
            for (const auto &entry : std::filesystem::directory_iterator(p))
                if (entry.is_regular_file())
                {
                    run(entry.path());
                    ++count;
                }
        }
        else
        {
            run(p);
            ++count;
        }
    }
    std::cout << "replayed " << count << " inputs\n";
    return 0;
}
