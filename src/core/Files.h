/// @file Files.h
/// @brief The checks every file reader makes, the whole-file read they share, and how they quote
/// input in messages (internal header).
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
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

    /// The whole content of the regular file `path`. Every failure, an I/O error midway included
    /// (a stream would take it for the end of the file), throws std::runtime_error with a reason
    /// that the caller prefixes with the file's name: "does not exist", "is not a regular file",
    /// "cannot be opened (...)", "read error (...)".
    inline std::string readWholeFile(const std::string &path)
    {
        if (const std::string why = unreadableFile(path); !why.empty())
            throw std::runtime_error(why);
        // O_NONBLOCK: a file replaced by a FIFO between the check and the open does not block
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
        if (fd < 0)
            throw std::runtime_error(std::string("cannot be opened (") + std::strerror(errno) + ")");
        struct Closer
        {
            int fd;
            ~Closer() { ::close(fd); }
        } closer{fd};
        struct stat st
        {
        };
        if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
            throw std::runtime_error("is not a regular file");
        std::string text;
        if (st.st_size > 0)
            text.reserve(static_cast<std::size_t>(st.st_size));
        char buffer[1 << 16];
        for (;;)
        {
            const ssize_t n = ::read(fd, buffer, sizeof buffer);
            if (n == 0)
                break;
            if (n < 0)
            {
                if (errno == EINTR)
                    continue;
                throw std::runtime_error(std::string("read error (") + std::strerror(errno) + ")");
            }
            text.append(buffer, static_cast<std::size_t>(n));
        }
        return text;
    }

    /// Input quoted in a message: at most `limit` bytes of it, control bytes shown as '?', and a
    /// note of the full length when it is cut, so a 100 MB token never reaches a terminal whole.
    inline std::string excerpt(const std::string &text, std::size_t limit = 60)
    {
        std::string out;
        for (std::size_t i = 0; i < text.size() && i < limit; ++i)
        {
            const auto c = static_cast<unsigned char>(text[i]);
            out.push_back(c < 0x20 || c == 0x7f ? '?' : text[i]);
        }
        if (text.size() > limit)
            out += "... (" + std::to_string(text.size()) + " bytes)";
        return out;
    }
}  // namespace flatlattice::detail
