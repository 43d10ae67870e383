#include "flatlattice/PointCloudIO.h"

#include "Files.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace flatlattice
{
    namespace
    {
        [[noreturn]] void bad(const std::string &path, const std::string &what)
        {
            throw std::runtime_error("flatlattice: point cloud '" + path + "': " + what);
        }

        std::string lower(std::string s)
        {
            std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
            return s;
        }

        std::string extension(const std::string &path)
        {
            const auto dot = path.find_last_of('.');
            const auto slash = path.find_last_of('/');
            if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
                return "";
            return lower(path.substr(dot + 1));
        }

        /// A scalar type of a binary record: size in bytes and how to read it.
        enum class Scalar
        {
            I8,
            U8,
            I16,
            U16,
            I32,
            U32,
            F32,
            F64
        };

        std::size_t sizeOf(Scalar s)
        {
            switch (s)
            {
                case Scalar::I8:
                case Scalar::U8:
                    return 1;
                case Scalar::I16:
                case Scalar::U16:
                    return 2;
                case Scalar::I32:
                case Scalar::U32:
                case Scalar::F32:
                    return 4;
                case Scalar::F64:
                    return 8;
            }
            return 0;
        }

        bool hostIsLittleEndian()
        {
            const std::uint16_t one = 1;
            unsigned char first;
            std::memcpy(&first, &one, 1);
            return first == 1;
        }

        double readScalar(const unsigned char *bytes, Scalar s, bool swap)
        {
            unsigned char b[8];
            const std::size_t n = sizeOf(s);
            for (std::size_t i = 0; i < n; ++i)
                b[i] = swap ? bytes[n - 1 - i] : bytes[i];
            switch (s)
            {
                case Scalar::I8:
                {
                    std::int8_t v;
                    std::memcpy(&v, b, 1);
                    return v;
                }
                case Scalar::U8:
                    return b[0];
                case Scalar::I16:
                {
                    std::int16_t v;
                    std::memcpy(&v, b, 2);
                    return v;
                }
                case Scalar::U16:
                {
                    std::uint16_t v;
                    std::memcpy(&v, b, 2);
                    return v;
                }
                case Scalar::I32:
                {
                    std::int32_t v;
                    std::memcpy(&v, b, 4);
                    return v;
                }
                case Scalar::U32:
                {
                    std::uint32_t v;
                    std::memcpy(&v, b, 4);
                    return v;
                }
                case Scalar::F32:
                {
                    float v;
                    std::memcpy(&v, b, 4);
                    return static_cast<double>(v);
                }
                case Scalar::F64:
                {
                    double v;
                    std::memcpy(&v, b, 8);
                    return v;
                }
            }
            return 0.0;
        }

        /// Fields of one record: byte offset and type of x, y, z, and the record size.
        struct Layout
        {
            std::size_t offset[3] = {0, 0, 0};
            Scalar type[3] = {Scalar::F32, Scalar::F32, Scalar::F32};
            int column[3] = {-1, -1, -1};  // index among the ascii columns
            std::size_t recordSize = 0;
            int columns = 0;

            void add(const std::string &path, const std::string &name, Scalar type_, std::size_t count)
            {
                const int axis = name == "x" ? 0 : name == "y" ? 1 : name == "z" ? 2 : -1;
                if (axis >= 0)
                {
                    if (column[axis] >= 0)
                        bad(path, "property '" + name + "' appears twice");
                    if (count != 1)
                        bad(path, "property '" + name + "' has " + std::to_string(count) + " values, expected 1");
                    offset[axis] = recordSize;
                    type[axis] = type_;
                    column[axis] = columns;
                }
                recordSize += sizeOf(type_) * count;
                columns += static_cast<int>(count);
            }

            void requireXyz(const std::string &path) const
            {
                for (int axis = 0; axis < 3; ++axis)
                    if (column[axis] < 0)
                        bad(path, std::string("no '") + "xyz"[axis] + "' property");
            }
        };

        std::size_t parseCount(const std::string &path, const std::string &word, const std::string &what)
        {
            std::size_t pos = 0;
            unsigned long long v = 0;
            try
            {
                v = std::stoull(word, &pos);
            }
            catch (const std::exception &)
            {
                pos = 0;
            }
            if (pos != word.size() || word.empty() || word[0] == '-')
                bad(path, what + " '" + word + "' is not a count");
            return static_cast<std::size_t>(v);
        }

        void readBinaryRecords(std::istream &in, const std::string &path, const Layout &layout, std::size_t count,
                               bool bigEndian, std::vector<Vec3> &out)
        {
            if (layout.recordSize == 0)
                bad(path, "records have no bytes");
            const bool swap = bigEndian == hostIsLittleEndian();
            std::vector<unsigned char> record(layout.recordSize);
            out.reserve(std::min<std::size_t>(count, std::size_t{1} << 24));
            for (std::size_t i = 0; i < count; ++i)
            {
                if (!in.read(reinterpret_cast<char *>(record.data()), static_cast<std::streamsize>(record.size())))
                    bad(path, "truncated: " + std::to_string(i) + " of " + std::to_string(count) + " points read");
                Vec3 p;
                for (int a = 0; a < 3; ++a)
                    p[a] = readScalar(record.data() + layout.offset[a], layout.type[a], swap);
                out.push_back(p);
            }
        }

        void readAsciiRecords(std::istream &in, const std::string &path, const Layout &layout, std::size_t count,
                              std::vector<Vec3> &out, std::size_t firstLine)
        {
            std::string line;
            std::size_t lineNo = firstLine;
            while (out.size() < count)
            {
                if (!std::getline(in, line))
                    bad(path,
                        "truncated: " + std::to_string(out.size()) + " of " + std::to_string(count) + " points read");
                ++lineNo;
                std::istringstream words(line);
                std::vector<double> values;
                std::string w;
                while (words >> w)
                {
                    try
                    {
                        std::size_t pos = 0;
                        values.push_back(std::stod(w, &pos));
                        if (pos != w.size())
                            throw std::invalid_argument(w);
                    }
                    catch (const std::exception &)
                    {
                        if (lower(w) == "nan")
                            values.push_back(std::numeric_limits<double>::quiet_NaN());
                        else
                            bad(path, "line " + std::to_string(lineNo) + ": '" + w + "' is not a number");
                    }
                }
                if (values.empty())
                    continue;
                if (static_cast<int>(values.size()) < layout.columns)
                    bad(path, "line " + std::to_string(lineNo) + ": " + std::to_string(values.size()) +
                                  " values, expected " + std::to_string(layout.columns));
                out.emplace_back(values[layout.column[0]], values[layout.column[1]], values[layout.column[2]]);
            }
        }

        Scalar plyType(const std::string &path, const std::string &t)
        {
            if (t == "char" || t == "int8")
                return Scalar::I8;
            if (t == "uchar" || t == "uint8")
                return Scalar::U8;
            if (t == "short" || t == "int16")
                return Scalar::I16;
            if (t == "ushort" || t == "uint16")
                return Scalar::U16;
            if (t == "int" || t == "int32")
                return Scalar::I32;
            if (t == "uint" || t == "uint32")
                return Scalar::U32;
            if (t == "float" || t == "float32")
                return Scalar::F32;
            if (t == "double" || t == "float64")
                return Scalar::F64;
            bad(path, "unknown PLY property type '" + t + "'");
        }

        std::vector<Vec3> readPly(std::istream &in, const std::string &path)
        {
            std::string line;
            if (!std::getline(in, line) || line.substr(0, 3) != "ply")
                bad(path, "not a PLY file (no 'ply' magic line)");
            std::string format;
            std::size_t vertices = 0, lineNo = 1;
            bool inVertex = false, seenVertex = false, ended = false;
            Layout layout;
            while (std::getline(in, line))
            {
                ++lineNo;
                if (!line.empty() && line.back() == '\r')
                    line.pop_back();
                std::istringstream words(line);
                std::string key;
                words >> key;
                if (key == "end_header")
                {
                    ended = true;
                    break;
                }
                if (key == "format")
                    words >> format;
                else if (key == "element")
                {
                    std::string name, n;
                    words >> name >> n;
                    if (seenVertex && inVertex)
                        inVertex = false;
                    if (name == "vertex")
                    {
                        if (seenVertex)
                            bad(path, "two vertex elements");
                        vertices = parseCount(path, n, "vertex count");
                        inVertex = seenVertex = true;
                    }
                    else if (!seenVertex && format != "ascii")
                        bad(path, "element '" + name + "' before the vertices is not supported in binary PLY");
                    else
                        inVertex = false;
                }
                else if (key == "property" && inVertex)
                {
                    std::string type, name;
                    words >> type;
                    if (type == "list")
                        bad(path, "list properties of vertices are not supported");
                    words >> name;
                    layout.add(path, name, plyType(path, type), 1);
                }
            }
            if (!ended)
                bad(path, "header has no end_header");
            if (!seenVertex)
                bad(path, "no vertex element");
            layout.requireXyz(path);
            std::vector<Vec3> points;
            if (format == "ascii")
                readAsciiRecords(in, path, layout, vertices, points, lineNo);
            else if (format == "binary_little_endian" || format == "binary_big_endian")
                readBinaryRecords(in, path, layout, vertices, format == "binary_big_endian", points);
            else
                bad(path, "unknown PLY format '" + format + "'");
            return points;
        }

        std::vector<Vec3> readPcd(std::istream &in, const std::string &path)
        {
            std::vector<std::string> fields;
            std::vector<std::size_t> sizes, counts;
            std::vector<char> types;
            std::size_t points = 0, lineNo = 0;
            bool havePoints = false;
            std::string data, line;
            while (data.empty() && std::getline(in, line))
            {
                ++lineNo;
                if (!line.empty() && line.back() == '\r')
                    line.pop_back();
                if (line.empty() || line[0] == '#')
                    continue;
                std::istringstream words(line);
                std::string key, w;
                words >> key;
                if (key == "FIELDS")
                    while (words >> w)
                        fields.push_back(w);
                else if (key == "SIZE")
                    while (words >> w)
                        sizes.push_back(parseCount(path, w, "SIZE"));
                else if (key == "TYPE")
                    while (words >> w)
                        types.push_back(w.size() == 1 ? w[0] : '?');
                else if (key == "COUNT")
                    while (words >> w)
                        counts.push_back(parseCount(path, w, "COUNT"));
                else if (key == "POINTS")
                {
                    words >> w;
                    points = parseCount(path, w, "POINTS");
                    havePoints = true;
                }
                else if (key == "DATA")
                    words >> data;
                else if (key != "VERSION" && key != "WIDTH" && key != "HEIGHT" && key != "VIEWPOINT")
                    bad(path, "line " + std::to_string(lineNo) + ": unknown PCD header key '" + key + "'");
            }
            if (data.empty())
                bad(path, "header has no DATA line");
            if (!havePoints)
                bad(path, "header has no POINTS line");
            if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size())
                bad(path, "FIELDS, SIZE and TYPE must list the same number of entries");
            if (counts.empty())
                counts.assign(fields.size(), 1);
            if (counts.size() != fields.size())
                bad(path, "COUNT must list as many entries as FIELDS");
            Layout layout;
            for (std::size_t f = 0; f < fields.size(); ++f)
            {
                Scalar s;
                const char t = types[f];
                const std::size_t n = sizes[f];
                if (t == 'F' && n == 4)
                    s = Scalar::F32;
                else if (t == 'F' && n == 8)
                    s = Scalar::F64;
                else if (t == 'I' && (n == 1 || n == 2 || n == 4))
                    s = n == 1 ? Scalar::I8 : n == 2 ? Scalar::I16 : Scalar::I32;
                else if (t == 'U' && (n == 1 || n == 2 || n == 4))
                    s = n == 1 ? Scalar::U8 : n == 2 ? Scalar::U16 : Scalar::U32;
                else
                    bad(path, "field '" + fields[f] + "' has unsupported TYPE " + std::string(1, t) + " SIZE " +
                                  std::to_string(n));
                layout.add(path, fields[f], s, counts[f]);
            }
            layout.requireXyz(path);
            std::vector<Vec3> out;
            if (data == "ascii")
                readAsciiRecords(in, path, layout, points, out, lineNo);
            else if (data == "binary")
                readBinaryRecords(in, path, layout, points, false, out);
            else if (data == "binary_compressed")
                bad(path, "DATA binary_compressed is not supported; convert with pcl_convert_pcd_ascii_binary");
            else
                bad(path, "unknown DATA encoding '" + data + "'");
            return out;
        }

        std::vector<Vec3> readXyz(std::istream &in, const std::string &path)
        {
            std::vector<Vec3> out;
            std::string line;
            std::size_t lineNo = 0;
            while (std::getline(in, line))
            {
                ++lineNo;
                const auto hash = line.find('#');
                if (hash != std::string::npos)
                    line.erase(hash);
                std::replace(line.begin(), line.end(), ',', ' ');
                std::istringstream words(line);
                std::string w;
                std::vector<double> values;
                while (words >> w)
                {
                    std::size_t pos = 0;
                    double v = 0.0;
                    try
                    {
                        v = std::stod(w, &pos);
                    }
                    catch (const std::exception &)
                    {
                        pos = 0;
                    }
                    if (pos != w.size() || w.empty())
                        bad(path, "line " + std::to_string(lineNo) + ": '" + w + "' is not a number");
                    values.push_back(v);
                }
                if (values.empty())
                    continue;
                if (values.size() < 3)
                    bad(path, "line " + std::to_string(lineNo) + ": " + std::to_string(values.size()) +
                                  " values, expected at least 3 (x y z)");
                out.emplace_back(values[0], values[1], values[2]);
            }
            return out;
        }
    }  // namespace

    std::vector<Vec3> readPointCloud(const std::string &path)
    {
        const std::string ext = extension(path);
        if (ext != "ply" && ext != "pcd" && ext != "xyz" && ext != "txt")
            bad(path, "unknown extension '" + ext + "' (expected .ply, .pcd, .xyz or .txt)");
        if (const std::string why = detail::unreadableFile(path); !why.empty())
            bad(path, why);
        std::ifstream in(path, std::ios::binary);
        if (!in)
            bad(path, "cannot open");
        if (ext == "ply")
            return readPly(in, path);
        if (ext == "pcd")
            return readPcd(in, path);
        return readXyz(in, path);
    }

    void writePointCloudPly(const std::string &path, const std::vector<Vec3> &points)
    {
        std::ostringstream body;
        body << "ply\nformat binary_little_endian 1.0\nelement vertex " << points.size()
             << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
        std::string bytes = body.str();
        const bool swap = !hostIsLittleEndian();
        for (const Vec3 &p : points)
            for (int a = 0; a < 3; ++a)
            {
                const auto f = static_cast<float>(p[a]);
                char b[4];
                std::memcpy(b, &f, 4);
                if (swap)
                    std::reverse(b, b + 4);
                bytes.append(b, 4);
            }
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        if (!out || !out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())))
            throw std::runtime_error("flatlattice: cannot write '" + path + "'");
    }
}  // namespace flatlattice
