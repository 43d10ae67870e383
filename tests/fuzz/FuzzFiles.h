/// @file FuzzFiles.h
/// @brief The fuzz targets' scratch directory: inputs are written to files there because the
/// readers under test take paths. It also holds a small valid cloud and occupancy map that scene
/// inputs may refer to (cloud.ply, grid.yaml).
#pragma once

#include <flatlattice/io/PointCloudIO.h>

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace flatlattice::fuzz
{
    inline const std::filesystem::path &scratch()
    {
        static const std::filesystem::path dir = []
        {
            static std::filesystem::path made =
                std::filesystem::temp_directory_path() / ("flatlattice-fuzz-" + std::to_string(::getpid()));
            const std::filesystem::path d = made;
            std::filesystem::create_directories(d);
            std::atexit(
                []
                {
                    std::error_code ec;
                    std::filesystem::remove_all(made, ec);
                });
            writePointCloudPly((d / "cloud.ply").string(), {Vec3(1, 1, 1), Vec3(2, 1, 1), Vec3(1, 2, 1.5)});
            std::ofstream grid(d / "grid.yaml");
            grid << "- start: [0.1, 0.1]\n- goal: [0.9, 0.9]\n- origin: [0, 0]\n- dim: [4, 4]\n"
                    "- resolution: 0.25\n- data: [0, 0, 0, 0, 0, 100, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n";
            return d;
        }();
        return dir;
    }

    /// Writes the input to scratch()/name and returns the path.
    inline std::string writeInput(const std::string &name, const std::uint8_t *data, std::size_t size)
    {
        const std::filesystem::path p = scratch() / name;
        std::ofstream out(p, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
        return p.string();
    }
}  // namespace flatlattice::fuzz
