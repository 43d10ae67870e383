#include "flatlattice/io/PointCloudIO.h"

#include "core/Files.h"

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

        /// A read-only stream over bytes already in memory (the whole file, read with its errors
        /// checked), so the parsers below never meet an I/O error.
        class MemoryBuffer : public std::streambuf
        {
        public:
            explicit MemoryBuffer(std::string &bytes)
            {
                char *b = bytes.data();
                setg(b, b, b + bytes.size());
            }

        protected:
            pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override
            {
                if (which != std::ios_base::in)
                    return pos_type(off_type(-1));
                char *target = (dir == std::ios_base::beg   ? eback()
                                : dir == std::ios_base::cur ? gptr()
                                                            : egptr()) +
                               off;
                if (target < eback() || target > egptr())
                    return pos_type(off_type(-1));
                setg(eback(), target, egptr());
                return pos_type(target - eback());
            }
            pos_type seekpos(pos_type pos, std::ios_base::openmode which) override
            {
                return seekoff(off_type(pos), std::ios_base::beg, which);
            }
        };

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

        /// Bounds that keep a lying header from sizing buffers or wrapping offsets: no point cloud
        /// format in use comes near them (PCL's largest descriptors have a few hundred values).
        constexpr std::size_t kMaxValuesPerField = std::size_t{1} << 16;
        constexpr std::size_t kMaxRecordBytes = std::size_t{1} << 20;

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
                if (count == 0 || count > kMaxValuesPerField)
                    bad(path, "field '" + detail::excerpt(name) + "' has " + std::to_string(count) + " values (1 to " +
                                  std::to_string(kMaxValuesPerField) + " allowed)");
                if (recordSize + sizeOf(type_) * count > kMaxRecordBytes)
                    bad(path, "a record of more than " + std::to_string(kMaxRecordBytes) + " bytes");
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
                bad(path, what + " '" + detail::excerpt(word) + "' is not a count");
            return static_cast<std::size_t>(v);
        }

        void readBinaryRecords(std::istream &in, const std::string &path, const Layout &layout, std::size_t count,
                               bool bigEndian, std::vector<Vec3> &out)
        {
            if (layout.recordSize == 0)
                bad(path, "records have no bytes");
            const auto here = in.tellg();
            in.seekg(0, std::ios::end);
            const auto end = in.tellg();
            in.seekg(here);
            const auto left = static_cast<std::size_t>(end - here);
            if (count > left / layout.recordSize)
                bad(path, "truncated: the header promises " + std::to_string(count) + " points of " +
                              std::to_string(layout.recordSize) + " bytes, the file holds " +
                              std::to_string(left / layout.recordSize));
            const bool swap = bigEndian == hostIsLittleEndian();
            std::vector<unsigned char> record(layout.recordSize);
            out.reserve(count);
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
                            bad(path,
                                "line " + std::to_string(lineNo) + ": '" + detail::excerpt(w) + "' is not a number");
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
            bad(path, "unknown PLY property type '" + detail::excerpt(t) + "'");
        }

        /// A PLY element of the header: its rows' properties (a list property has a count type
        /// and an item type; a scalar one only the item type).
        struct PlyElement
        {
            struct Property
            {
                bool list = false;
                Scalar countType = Scalar::U8, itemType = Scalar::F32;
            };
            std::string name;
            std::size_t count = 0;
            std::vector<Property> properties;
        };

        /// Skips the rows of an element that comes before the vertices (faces, edges, a
        /// producer's own): one non-empty line each in ASCII, their bytes in binary.
        void skipPlyElement(std::istream &in, const std::string &path, const PlyElement &e, const std::string &format,
                            std::size_t &lineNo)
        {
            const bool swap = (format == "binary_big_endian") == hostIsLittleEndian();
            std::string line;
            for (std::size_t row = 0; row < e.count; ++row)
            {
                if (format == "ascii")
                {
                    do
                    {
                        if (!std::getline(in, line))
                            bad(path, "truncated: element '" + detail::excerpt(e.name) + "' has " +
                                          std::to_string(row) + " of " + std::to_string(e.count) + " rows");
                        ++lineNo;
                    } while (line.find_first_not_of(" \t\r") == std::string::npos);
                    continue;
                }
                for (const auto &p : e.properties)
                {
                    std::size_t items = 1;
                    if (p.list)
                    {
                        unsigned char bytes[8];
                        if (!in.read(reinterpret_cast<char *>(bytes),
                                     static_cast<std::streamsize>(sizeOf(p.countType))))
                            bad(path, "truncated in element '" + detail::excerpt(e.name) + "'");
                        const double n = readScalar(bytes, p.countType, swap);
                        if (!(n >= 0.0) || n > static_cast<double>(kMaxValuesPerField))
                            bad(path, "a list of element '" + detail::excerpt(e.name) + "' has a bad length");
                        items = static_cast<std::size_t>(n);
                    }
                    if (!in.ignore(static_cast<std::streamsize>(items * sizeOf(p.itemType))) ||
                        in.gcount() != static_cast<std::streamsize>(items * sizeOf(p.itemType)))
                        bad(path, "truncated in element '" + detail::excerpt(e.name) + "'");
                }
            }
        }

        std::vector<Vec3> readPly(std::istream &in, const std::string &path)
        {
            std::string line;
            if (!std::getline(in, line) || line.substr(0, 3) != "ply")
                bad(path, "not a PLY file (no 'ply' magic line)");
            std::string format;
            std::size_t lineNo = 1;
            bool ended = false;
            std::vector<PlyElement> elements;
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
                    PlyElement e;
                    std::string n;
                    words >> e.name >> n;
                    e.count = parseCount(path, n, "element count");
                    if (e.name == "vertex")
                        for (const auto &seen : elements)
                            if (seen.name == "vertex")
                                bad(path, "two vertex elements");
                    elements.push_back(std::move(e));
                }
                else if (key == "property")
                {
                    if (elements.empty())
                        bad(path, "line " + std::to_string(lineNo) + ": a property before any element");
                    PlyElement &e = elements.back();
                    std::string type, name;
                    words >> type;
                    PlyElement::Property prop;
                    if (type == "list")
                    {
                        if (e.name == "vertex")
                            bad(path, "list properties of vertices are not supported");
                        std::string countType, itemType;
                        words >> countType >> itemType;
                        prop.list = true;
                        prop.countType = plyType(path, countType);
                        prop.itemType = plyType(path, itemType);
                    }
                    else
                    {
                        prop.itemType = plyType(path, type);
                        words >> name;
                        if (e.name == "vertex")
                            layout.add(path, name, prop.itemType, 1);
                    }
                    e.properties.push_back(prop);
                }
            }
            if (!ended)
                bad(path, "header has no end_header");
            if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
                bad(path, "unknown PLY format '" + detail::excerpt(format) + "'");
            std::size_t vertex = 0;
            while (vertex < elements.size() && elements[vertex].name != "vertex")
                ++vertex;
            if (vertex == elements.size())
                bad(path, "no vertex element");
            layout.requireXyz(path);
            // the elements before the vertices are read past; those after them are not needed
            for (std::size_t i = 0; i < vertex; ++i)
                skipPlyElement(in, path, elements[i], format, lineNo);
            const std::size_t vertices = elements[vertex].count;
            std::vector<Vec3> points;
            if (format == "ascii")
                readAsciiRecords(in, path, layout, vertices, points, lineNo);
            else
                readBinaryRecords(in, path, layout, vertices, format == "binary_big_endian", points);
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
                    bad(path,
                        "line " + std::to_string(lineNo) + ": unknown PCD header key '" + detail::excerpt(key) + "'");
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
                    bad(path, "field '" + detail::excerpt(fields[f]) + "' has unsupported TYPE " + std::string(1, t) +
                                  " SIZE " + std::to_string(n));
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
                bad(path, "unknown DATA encoding '" + detail::excerpt(data) + "'");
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
                        bad(path, "line " + std::to_string(lineNo) + ": '" + detail::excerpt(w) + "' is not a number");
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
        std::string bytes;
        try
        {
            bytes = detail::readWholeFile(path);
        }
        catch (const std::runtime_error &e)
        {
            bad(path, e.what());
        }
        MemoryBuffer buffer(bytes);
        std::istream in(&buffer);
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
