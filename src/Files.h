/// @file Files.h
/// @brief The check every file reader makes first (internal header).
#pragma once

#include <filesystem>
#include <string>

namespace flatlattice::detail
{
    /// Why `path` cannot be read as an input file, or "" when it can: it must exist and be a
    /// regular file (after following links). Devices, FIFOs and directories are refused, so a
    /// reader never blocks on a pipe or reads /dev/zero for ever.
    inline std::string unreadableFile(const std::string &path)
    {
        std::error_code ec;
        const auto status = std::filesystem::status(path, ec);
        if (ec || !std::filesystem::exists(status))
            return "does not exist";
        if (std::filesystem::is_directory(status))
            return "is a directory";
        if (!std::filesystem::is_regular_file(status))
            return "is not a regular file";
        return "";
    }
}  // namespace flatlattice::detail
