#include "flatlattice/collision/FclObstacles.h"

#include "collision/MeshDistanceField.h"
#include "collision/ShapeDistance.h"
#include "core/Files.h"
#include "core/Validate.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/scene.h>
#include <fcl/fcl.h>
#include <octomap/OcTree.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <mutex>
#include <new>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

namespace flatlattice
{
    namespace
    {
        /// The coarsest OctoMap whose 2^16 cells per axis around the origin all lie within
        /// FclObstacles::kMaxCoordinate.
        constexpr double kMaxOctomapResolution = FclObstacles::kMaxCoordinate / 32768.0;

        bool withinExtent(const Vec3 &p)
        {
            return p.cwiseAbs().maxCoeff() <= FclObstacles::kMaxCoordinate;
        }

        std::string describeExtent()
        {
            std::ostringstream out;
            out << FclObstacles::kMaxCoordinate;
            return out.str();
        }

        std::string describePoint(const Vec3 &p)
        {
            std::ostringstream out;
            out.precision(6);
            out << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
            return out.str();
        }

        /// A shape centred at `center` reaching `halfExtent` along each axis lies within
        /// FclObstacles::kMaxCoordinate of the origin. @throws std::invalid_argument naming it
        void requireWithinExtent(const char *what, const Vec3 &center, const Vec3 &halfExtent)
        {
            if (!withinExtent(center.cwiseAbs() + halfExtent))
                throw std::invalid_argument(std::string("flatlattice: a ") + what + " at " + describePoint(center) +
                                            " m reaching " + describePoint(halfExtent) + " m lies beyond the " +
                                            describeExtent() + " m from the origin that obstacles may reach");
        }

        std::string lowerExtension(const std::string &path)
        {
            const std::size_t slash = path.find_last_of('/');
            const std::size_t dot = path.find_last_of('.');
            if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
                return "";
            std::string ext = path.substr(dot + 1);
            for (char &c : ext)
                c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            return ext;
        }

        /// The file's bytes; a missing file, a FIFO, a device, a directory: an error naming it.
        std::string fileText(const std::string &path)
        {
            try
            {
                return detail::readWholeFile(path);
            }
            catch (const std::runtime_error &e)
            {
                throw std::runtime_error("flatlattice: cannot open '" + path + "': it " + e.what());
            }
        }

        /// assimp opens the model and every file it names (a glTF's buffers and images, a DAE's
        /// textures, ...) through this: anything that is not a regular file is reported missing, so
        /// a FIFO or a device never blocks the load. The names refused are kept for the message.
        class RegularFilesOnly : public Assimp::DefaultIOSystem
        {
        public:
            using Assimp::DefaultIOSystem::Exists;
            using Assimp::DefaultIOSystem::Open;

            bool Exists(const char *file) const override { return file != nullptr && allowed(file); }

            Assimp::IOStream *Open(const char *file, const char *mode) override
            {
                if (file == nullptr || !allowed(file))
                    return nullptr;
                return Assimp::DefaultIOSystem::Open(file, mode);
            }

            /// "'x.mtl' is not a regular file; ..." for the files refused, or "".
            std::string refusals() const
            {
                std::string out;
                for (const std::string &r : refused_)
                    out += (out.empty() ? "" : "; ") + r;
                return out;
            }

        private:
            mutable std::vector<std::string> refused_;

            bool allowed(const char *file) const
            {
                const std::string why = detail::unreadableFile(file);
                if (why.empty())
                    return true;
                if (why != "does not exist" && refused_.size() < 4)
                {
                    const std::string note = "'" + detail::excerpt(file, 200) + "' " + why;
                    if (std::find(refused_.begin(), refused_.end(), note) == refused_.end())
                        refused_.push_back(note);
                }
                return false;
            }
        };

        /// Reads a decimal count at text[i] (after spaces and tabs), or returns false. Values above
        /// 2^53 are clamped there: any such count exceeds every file's size.
        bool readCount(const std::string &text, std::size_t &i, std::uint64_t &out)
        {
            while (i < text.size() && (text[i] == ' ' || text[i] == '\t'))
                ++i;
            if (i >= text.size() || !std::isdigit(static_cast<unsigned char>(text[i])))
                return false;
            out = 0;
            constexpr std::uint64_t cap = std::uint64_t{1} << 53;
            while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])))
            {
                out = std::min(cap, out * 10 + static_cast<std::uint64_t>(text[i] - '0'));
                ++i;
            }
            return true;
        }

        /// OFF is read here, not by assimp (whose reader allocates the header's counts at once, 2e9
        /// vertices: 24 GB, and writes out of bounds on some malformed files). The header, as
        /// assimp reads it: blank and '#' lines skipped, an optional [ST][C][N][4][n]OFF keyword
        /// (4: a homogeneous w follows the coordinates; n: a dimension of 1 to 3 follows the
        /// keyword), then the vertex, face and edge counts. Then a line per vertex (its coordinates
        /// first, anything after them ignored) and a line per face (a count k, k vertex indices,
        /// anything after ignored); polygons become fans. Each vertex line holds at least
        /// `dimension` numbers of one character and a separator each, each face line a count and a
        /// separator, so a file shorter than 2 * dimension * vertices + 2 * faces - 1 bytes after
        /// its counts lies, and is refused before anything is stored.
        TriangleMesh readOff(const std::string &path, const std::string &text)
        {
            std::size_t i = 0;
            auto nextToken = [&]
            {
                for (;;)
                {
                    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])))
                        ++i;
                    if (i >= text.size() || text[i] != '#')
                        return;
                    while (i < text.size() && text[i] != '\n')
                        ++i;
                }
            };
            auto bad = [&](const std::string &what)
            { throw std::runtime_error("flatlattice: cannot read mesh '" + path + "': OFF: " + what); };
            nextToken();
            const std::size_t start = i;
            bool dimension = false, homogeneous = false;
            if (text.compare(i, 2, "ST") == 0)
                i += 2;
            if (text.compare(i, 1, "C") == 0)
                ++i;
            if (text.compare(i, 1, "N") == 0)
                ++i;
            if (text.compare(i, 1, "4") == 0)
            {
                homogeneous = true;
                ++i;
            }
            if (text.compare(i, 1, "n") == 0)
            {
                dimension = true;
                ++i;
            }
            if (text.compare(i, 3, "OFF") == 0)
                i += 3;
            else
            {
                i = start;  // no keyword (the format allows it): the counts come first
                dimension = homogeneous = false;
            }
            std::uint64_t dimensions = 3, vertices = 0, faces = 0, edges = 0;
            nextToken();
            if (text.compare(i, 6, "BINARY") == 0)
                bad("binary OFF is not supported");
            if (dimension)
            {
                if (!readCount(text, i, dimensions) || dimensions < 1 || dimensions > 3)
                    bad("the dimension after nOFF must be 1, 2 or 3");
                nextToken();
            }
            if (!readCount(text, i, vertices))
                bad("the header does not start with [ST][C][N][4][n]OFF and vertex, face and edge counts");
            nextToken();
            if (!readCount(text, i, faces))
                bad("the header has no face count");
            (void)readCount(text, i, edges);  // optional, unused
            const std::uint64_t rest = text.size() - i;
            const std::uint64_t perVertex = 2 * dimensions;
            if (vertices > (rest + 1) / perVertex || faces > (rest + 1) / 2 ||
                perVertex * vertices + 2 * faces > rest + 1)
                bad("the header claims " + std::to_string(vertices) + " vertices and " + std::to_string(faces) +
                    " faces, more than the " + std::to_string(rest) + " bytes after it can hold");
            while (i < text.size() && text[i] != '\n')  // the rest of the counts' line
                ++i;

            TriangleMesh mesh;
            mesh.vertices.reserve(static_cast<std::size_t>(vertices));  // bounded by the file's size
            std::istringstream lines(text.substr(std::min(i, text.size())));
            std::string line;
            std::vector<unsigned int> polygon;
            std::uint64_t face = 0;
            while ((mesh.vertices.size() < vertices || face < faces) && std::getline(lines, line))
            {
                line = line.substr(0, line.find('#'));
                std::istringstream words(line);
                std::string word;
                std::vector<std::string> tokens;
                while (words >> word)
                    tokens.push_back(word);
                if (tokens.empty())
                    continue;
                if (mesh.vertices.size() < vertices)
                {
                    const std::size_t needed = static_cast<std::size_t>(dimensions) + (homogeneous ? 1 : 0);
                    if (tokens.size() < needed)
                        bad("vertex " + std::to_string(mesh.vertices.size()) + " has fewer than " +
                            std::to_string(needed) + " numbers");
                    double x[4] = {0, 0, 0, 1};
                    for (std::size_t k = 0; k < needed; ++k)
                    {
                        char *end = nullptr;
                        x[k == static_cast<std::size_t>(dimensions) ? 3 : k] =
                            static_cast<double>(std::strtof(tokens[k].c_str(), &end));
                        if (*end != '\0')
                            bad("vertex " + std::to_string(mesh.vertices.size()) + ": '" + detail::excerpt(tokens[k]) +
                                "' is not a number");
                    }
                    mesh.vertices.push_back(Vec3(x[0], x[1], x[2]) / x[3]);
                    continue;
                }
                std::size_t k = 0;
                std::uint64_t n = 0;
                if (!readCount(tokens[0], k, n) || k != tokens[0].size() || tokens.size() < n + 1)
                    bad("face " + std::to_string(face) + " does not list as many vertices as its count says");
                polygon.clear();
                for (std::size_t v = 1; v <= n; ++v)
                {
                    std::size_t j = 0;
                    std::uint64_t index = 0;
                    if (!readCount(tokens[v], j, index) || j != tokens[v].size() || index >= vertices)
                        bad("face " + std::to_string(face) + " names vertex '" + detail::excerpt(tokens[v]) + "' of " +
                            std::to_string(vertices));
                    polygon.push_back(static_cast<unsigned int>(index));
                }
                for (std::size_t v = 2; v < polygon.size(); ++v)
                    mesh.triangles.push_back({{polygon[0], polygon[v - 1], polygon[v]}});
                ++face;
            }
            if (mesh.vertices.size() < vertices || face < faces)
                bad("truncated: " + std::to_string(mesh.vertices.size()) + " of " + std::to_string(vertices) +
                    " vertices and " + std::to_string(face) + " of " + std::to_string(faces) + " faces");
            return mesh;
        }

        /// OBJ is read here, not by assimp (whose parser reads past the end of a file that breaks
        /// off inside a statement: a heap overflow its fuzzing found). Geometry only, by the OBJ
        /// specification: lines, '\' at a line's end continues it, '#' starts a comment; "v x y z
        /// [w]" a vertex (w, a rational weight of free-form geometry, ignored); "f i i i ..." a
        /// polygon of three or more vertices, each "v", "v/t", "v//n" or "v/t/n" with v 1-based, or
        /// negative counting back from the last vertex read; polygons become fans. The statements
        /// of attributes and grouping (vt, vn, vp, g, o, s, mg, usemtl, mtllib, usemap, maplib,
        /// lod, bevel, c_interp, d_interp, shadow_obj, trace_obj, ctech, stech) and of points and
        /// lines (p, l) hold no surface and are skipped; no side file is opened. Free-form
        /// geometry (cstype ... end) and any other keyword are errors naming the line.
        TriangleMesh readObj(const std::string &path, const std::string &text)
        {
            static const std::set<std::string> skipped{
                "vt",       "vn",         "vp",        "g",      "o",     "s",     "mg",
                "usemtl",   "mtllib",     "usemap",    "maplib", "lod",   "bevel", "c_interp",
                "d_interp", "shadow_obj", "trace_obj", "ctech",  "stech", "p",     "l"};
            static const std::set<std::string> freeForm{"cstype", "deg",  "bmat", "step", "curv", "curv2", "surf",
                                                        "parm",   "trim", "hole", "scrv", "sp",   "end",   "con"};
            TriangleMesh mesh;
            std::vector<unsigned int> polygon;
            std::size_t line = 0, next = 1, i = 0;
            std::string statement, token;
            auto bad = [&](const std::string &what)
            {
                throw std::runtime_error("flatlattice: cannot read mesh '" + path + "': OBJ line " +
                                         std::to_string(line) + ": " + what);
            };
            while (i < text.size())
            {
                // one statement: physical lines joined where one ends in '\'
                line = next;
                statement.clear();
                for (;;)
                {
                    const std::size_t end = std::min(text.find('\n', i), text.size());
                    std::size_t stop = end;
                    if (stop > i && text[stop - 1] == '\r')
                        --stop;
                    ++next;
                    const bool continued = stop > i && text[stop - 1] == '\\';
                    statement.append(text, i, (continued ? stop - 1 : stop) - i);
                    i = end + 1;
                    if (!continued || i >= text.size())
                        break;
                    statement += ' ';
                }
                const std::size_t hash = statement.find('#');
                if (hash != std::string::npos)
                    statement.erase(hash);
                std::istringstream in(statement);
                std::string keyword;
                if (!(in >> keyword))
                    continue;
                if (keyword == "v")
                {
                    Vec3 v;
                    for (int k = 0; k < 3; ++k)
                    {
                        if (!(in >> token))
                            bad("a vertex needs three coordinates");
                        char *stopAt = nullptr;
                        const double x = std::strtod(token.c_str(), &stopAt);
                        if (stopAt != token.c_str() + token.size() || stopAt == token.c_str())
                            bad("'" + detail::excerpt(token) + "' is not a number");
                        if (!std::isfinite(x))
                            bad("a vertex coordinate is not finite ('" + detail::excerpt(token) + "')");
                        v[k] = x;
                    }
                    if (mesh.vertices.size() >= std::numeric_limits<unsigned int>::max())
                        bad("more vertices than a mesh holds");
                    mesh.vertices.push_back(v);
                }
                else if (keyword == "f")
                {
                    polygon.clear();
                    while (in >> token)
                    {
                        const std::string index = token.substr(0, token.find('/'));
                        char *stopAt = nullptr;
                        errno = 0;
                        const long long n = std::strtoll(index.c_str(), &stopAt, 10);
                        if (index.empty() || stopAt != index.c_str() + index.size() || errno == ERANGE)
                            bad("'" + detail::excerpt(token) + "' is not a vertex reference");
                        const auto count = static_cast<long long>(mesh.vertices.size());
                        const long long at = n > 0 ? n - 1 : count + n;
                        if (n == 0 || at < 0 || at >= count)
                            bad("a face names vertex " + std::to_string(n) + " of the " + std::to_string(count) +
                                " read so far");
                        polygon.push_back(static_cast<unsigned int>(at));
                    }
                    if (polygon.size() < 3)
                        bad("a face needs three vertices or more");
                    for (std::size_t k = 2; k < polygon.size(); ++k)
                        mesh.triangles.push_back({{polygon[0], polygon[k - 1], polygon[k]}});
                }
                else if (freeForm.count(keyword) != 0)
                    bad("free-form geometry ('" + keyword + "') is not read: export the model as polygons");
                else if (skipped.count(keyword) == 0)
                    bad("unknown statement '" + detail::excerpt(keyword) + "'");
            }
            return mesh;
        }

        /// STL is read here, not by assimp (whose ASCII reader leaks what it read when a file breaks
        /// off, and whose binary reader compares the size in 32 bits). Binary STL: an 80-byte
        /// header, a little-endian count n of triangles, 50 bytes per triangle (a normal, three
        /// vertices as floats, two attribute bytes): exactly 84 + 50 n bytes. A file of another size
        /// that starts with "solid" is ASCII STL: lines "solid [name]", "facet normal nx ny nz",
        /// "outer loop", "vertex x y z" (three or more: a polygon is a fan), "endloop", "endfacet",
        /// "endsolid [name]" (keywords in any case); anything else is an error naming its line.
        /// Coordinates are single precision, as binary STL stores them.
        TriangleMesh readStl(const std::string &path, const std::string &text)
        {
            auto bad = [&](const std::string &what)
            { throw std::runtime_error("flatlattice: cannot read mesh '" + path + "': " + what); };
            std::size_t i = 0;
            while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])))
                ++i;
            std::string keyword = text.substr(i, 5);
            for (char &c : keyword)
                c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            const bool solid = keyword == "solid";
            TriangleMesh mesh;
            std::uint32_t n = 0;
            if (text.size() >= 84)
                std::memcpy(&n, text.data() + 80, 4);  // little-endian, as is the machine
            const std::uint64_t needed = 84 + 50 * std::uint64_t{n};
            if (text.size() >= 84 && needed == text.size())
            {
                mesh.vertices.reserve(3 * std::size_t{n});
                for (std::size_t t = 0; t < n; ++t)
                {
                    float xyz[9];
                    std::memcpy(xyz, text.data() + 84 + 50 * t + 12, sizeof xyz);
                    for (int v = 0; v < 3; ++v)
                        mesh.vertices.emplace_back(static_cast<double>(xyz[3 * v]), static_cast<double>(xyz[3 * v + 1]),
                                                   static_cast<double>(xyz[3 * v + 2]));
                    const auto first = static_cast<unsigned int>(3 * t);
                    mesh.triangles.push_back({{first, first + 1, first + 2}});
                }
                return mesh;
            }
            // binary all the same when the size matches in 32 bits (as assimp's test does): a lying count
            if (!solid || (text.size() >= 84 && static_cast<std::uint32_t>(needed) == text.size()))
            {
                if (text.size() < 84)
                    bad("it is not ASCII STL (no 'solid') and too short (" + std::to_string(text.size()) +
                        " bytes) for binary STL's 84-byte header");
                bad("binary STL: the header claims " + std::to_string(n) + " triangles, which take 84 + 50 * " +
                    std::to_string(n) + " = " + std::to_string(needed) + " bytes, but the file has " +
                    std::to_string(text.size()));
            }
            std::istringstream lines(text);
            std::string line;
            std::size_t lineNo = 0, loop = 0;
            bool inLoop = false;
            while (std::getline(lines, line))
            {
                ++lineNo;
                std::istringstream words(line);
                std::string key;
                words >> key;
                for (char &c : key)
                    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
                if (key.empty() || key == "solid" || key == "endsolid" || key == "facet" || key == "endfacet")
                    continue;
                auto where = [&] { return "ASCII STL, line " + std::to_string(lineNo) + ": "; };
                if (key == "outer")
                {
                    inLoop = true;
                    loop = mesh.vertices.size();
                }
                else if (key == "vertex" && inLoop)
                {
                    Vec3 v;
                    for (int a = 0; a < 3; ++a)
                    {
                        std::string number;
                        char *end = nullptr;
                        if (!(words >> number) ||
                            (v[a] = static_cast<double>(std::strtof(number.c_str(), &end)), *end != '\0'))
                            bad(where() + "a vertex needs three numbers");
                    }
                    mesh.vertices.push_back(v);
                }
                else if (key == "endloop" && inLoop)
                {
                    inLoop = false;
                    for (std::size_t k = loop + 2; k < mesh.vertices.size(); ++k)
                        mesh.triangles.push_back({{static_cast<unsigned int>(loop), static_cast<unsigned int>(k - 1),
                                                   static_cast<unsigned int>(k)}});
                }
                else
                    bad(where() + "unexpected '" + detail::excerpt(key) + "'");
            }
            if (inLoop)
                bad("ASCII STL: the file ends inside a loop (truncated?)");
            return mesh;
        }

        // --- PLY -------------------------------------------------------------------------------
        // PLY is read here, not by assimp: its counts (of elements in the header, of list entries
        // in the data) are allocated by assimp before anything is read, so a 200-byte file could
        // take gigabytes. Here every count is checked against the bytes left before anything is
        // stored, so memory stays proportional to the file's size.

        struct PlyType
        {
            int size = 0;  // bytes in binary
            bool isFloat = false, isSigned = false;
        };

        struct PlyProperty
        {
            std::string name;
            PlyType type;
            bool list = false;
            PlyType count;  // of a list
        };

        struct PlyElement
        {
            std::string name;
            std::uint64_t count = 0;
            std::vector<PlyProperty> properties;
        };

        bool plyType(const std::string &name, PlyType &out)
        {
            static const std::pair<const char *, PlyType> types[] = {
                {"char", {1, false, true}},    {"int8", {1, false, true}},    {"uchar", {1, false, false}},
                {"uint8", {1, false, false}},  {"short", {2, false, true}},   {"int16", {2, false, true}},
                {"ushort", {2, false, false}}, {"uint16", {2, false, false}}, {"int", {4, false, true}},
                {"int32", {4, false, true}},   {"uint", {4, false, false}},   {"uint32", {4, false, false}},
                {"float", {4, true, true}},    {"float32", {4, true, true}},  {"double", {8, true, true}},
                {"float64", {8, true, true}}};
            for (const auto &t : types)
                if (name == t.first)
                {
                    out = t.second;
                    return true;
                }
            return false;
        }

        class PlyReader
        {
        public:
            PlyReader(const std::string &path, const std::string &text) : path_(path), text_(text) {}

            TriangleMesh read()
            {
                readHeader();
                TriangleMesh mesh;
                std::uint64_t vertexCount = 0;
                for (const PlyElement &e : elements_)
                    if (e.name == "vertex")
                        vertexCount = e.count;
                for (const PlyElement &e : elements_)
                {
                    if (e.name == "vertex")
                        readVertices(e, mesh);
                    else if (e.name == "face")
                        readFaces(e, vertexCount, mesh);
                    else
                        for (std::uint64_t r = 0; r < e.count; ++r)
                            for (const PlyProperty &p : e.properties)
                                skipProperty(e, p);
                }
                if (vertexCount == 0)
                    fail("no vertices (an element 'vertex' with properties x, y, z)");
                return mesh;
            }

        private:
            const std::string &path_;
            const std::string &text_;
            std::size_t pos_ = 0;
            bool ascii_ = true, bigEndian_ = false;
            std::vector<PlyElement> elements_;

            [[noreturn]] void fail(const std::string &what) const
            {
                throw std::runtime_error("flatlattice: cannot read mesh '" + path_ + "': PLY: " + what);
            }

            void readHeader()
            {
                std::size_t lineNo = 0;
                bool format = false;
                for (;;)
                {
                    const std::size_t end = text_.find('\n', pos_);
                    if (end == std::string::npos)
                        fail("the header has no end_header line");
                    std::string line = text_.substr(pos_, end - pos_);
                    pos_ = end + 1;
                    ++lineNo;
                    if (!line.empty() && line.back() == '\r')
                        line.pop_back();
                    std::istringstream words(line);
                    std::string key;
                    words >> key;
                    auto where = [&] { return "line " + std::to_string(lineNo) + ": "; };
                    if (lineNo == 1)
                    {
                        if (line != "ply")
                            fail("the first line is not 'ply'");
                        continue;
                    }
                    if (key == "end_header")
                        break;
                    if (key == "comment" || key == "obj_info")
                        continue;
                    if (key == "format")
                    {
                        std::string kind, version;
                        words >> kind >> version;
                        if (kind == "ascii")
                            ascii_ = true;
                        else if (kind == "binary_little_endian" || kind == "binary_big_endian")
                        {
                            ascii_ = false;
                            bigEndian_ = kind == "binary_big_endian";
                        }
                        else
                            fail(where() + "unknown format '" + detail::excerpt(kind) + "'");
                        if (version != "1.0")
                            fail(where() + "unknown version '" + detail::excerpt(version) + "'");
                        format = true;
                    }
                    else if (key == "element")
                    {
                        PlyElement e;
                        std::string count;
                        words >> e.name >> count;
                        std::size_t i = 0;
                        if (e.name.empty() || !readCount(count, i, e.count) || i != count.size())
                            fail(where() + "an element needs a name and a count");
                        for (const PlyElement &seen : elements_)
                            if (seen.name == e.name && (e.name == "vertex" || e.name == "face"))
                                fail(where() + "a second element '" + e.name + "'");
                        elements_.push_back(std::move(e));
                    }
                    else if (key == "property")
                    {
                        if (elements_.empty())
                            fail(where() + "a property before any element");
                        PlyProperty p;
                        std::string type;
                        words >> type;
                        if (type == "list")
                        {
                            std::string countType;
                            words >> countType >> type;
                            p.list = true;
                            if (!plyType(countType, p.count) || p.count.isFloat)
                                fail(where() + "a list's count type '" + detail::excerpt(countType) +
                                     "' is not an integer type");
                        }
                        if (!plyType(type, p.type))
                            fail(where() + "unknown type '" + detail::excerpt(type) + "'");
                        words >> p.name;
                        if (p.name.empty())
                            fail(where() + "a property needs a name");
                        elements_.back().properties.push_back(std::move(p));
                    }
                    else
                        fail(where() + "unknown keyword '" + detail::excerpt(key) + "'");
                }
                if (!format)
                    fail("the header has no format line");
                // the least each row takes: in ASCII a character and a separator per value, in binary
                // the values' sizes (a list's count at least)
                const std::uint64_t rest = text_.size() - pos_ + 1;
                std::uint64_t least = 0;
                for (const PlyElement &e : elements_)
                {
                    if (e.count == 0)
                        continue;
                    if (e.properties.empty())
                        fail("element '" + detail::excerpt(e.name) + "' has rows but no properties");
                    std::uint64_t row = 0;
                    for (const PlyProperty &p : e.properties)
                        row += ascii_ ? 2 : static_cast<std::uint64_t>(p.list ? p.count.size : p.type.size);
                    if (e.count > rest / row || least + e.count * row > rest)
                        fail("the header claims " + std::to_string(e.count) + " rows of element '" +
                             detail::excerpt(e.name) + "', more than the " + std::to_string(rest - 1) +
                             " bytes after it can hold");
                    least += e.count * row;
                }
            }

            /// The next value, as a double (integers of up to 32 bits are exact).
            double value(const PlyType &type)
            {
                if (ascii_)
                {
                    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_])))
                        ++pos_;
                    const std::size_t start = pos_;
                    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_])))
                        ++pos_;
                    if (start == pos_)
                        fail("truncated: the data ends before the header's last row");
                    const std::string token = text_.substr(start, pos_ - start);
                    char *end = nullptr;
                    const double v = std::strtod(token.c_str(), &end);
                    if (end != token.c_str() + token.size())
                        fail("'" + detail::excerpt(token) + "' is not a number");
                    if (!type.isFloat && (v != std::floor(v) || std::abs(v) > 4294967295.0))
                        fail("'" + detail::excerpt(token) + "' is not an integer of its property's type");
                    return v;
                }
                const auto size = static_cast<std::size_t>(type.size);
                if (text_.size() - pos_ < size)
                    fail("truncated: the data ends before the header's last row");
                unsigned char b[8];
                for (std::size_t k = 0; k < size; ++k)
                    b[k] = static_cast<unsigned char>(text_[pos_ + (bigEndian_ ? size - 1 - k : k)]);
                pos_ += size;
                std::uint64_t bits = 0;
                for (std::size_t k = size; k-- > 0;)
                    bits = bits << 8 | b[k];
                if (type.isFloat)
                {
                    if (size == 4)
                    {
                        float f;
                        const auto u = static_cast<std::uint32_t>(bits);
                        std::memcpy(&f, &u, 4);
                        return static_cast<double>(f);
                    }
                    double d;
                    std::memcpy(&d, &bits, 8);
                    return d;
                }
                if (type.isSigned && size < 8 && (bits >> (8 * size - 1)) != 0)
                    return static_cast<double>(bits) - std::ldexp(1.0, 8 * static_cast<int>(size));
                return static_cast<double>(bits);
            }

            /// A list's length, checked against the bytes left (each entry takes at least one value).
            std::uint64_t listLength(const PlyElement &e, const PlyProperty &p)
            {
                const double n = value(p.count);
                const std::uint64_t left = text_.size() - pos_ + 1;
                const std::uint64_t least = ascii_ ? 2 : static_cast<std::uint64_t>(p.type.size);
                if (n < 0 || n > static_cast<double>(left / least))
                    fail("a list of element '" + detail::excerpt(e.name) + "' claims " +
                         std::to_string(static_cast<long long>(n)) + " entries, more than the " +
                         std::to_string(left - 1) + " bytes left can hold");
                return static_cast<std::uint64_t>(n);
            }

            void skipProperty(const PlyElement &e, const PlyProperty &p)
            {
                const std::uint64_t n = p.list ? listLength(e, p) : 1;
                for (std::uint64_t k = 0; k < n; ++k)
                    value(p.type);
            }

            void readVertices(const PlyElement &e, TriangleMesh &mesh)
            {
                int axis[3] = {-1, -1, -1};
                for (std::size_t k = 0; k < e.properties.size(); ++k)
                {
                    const PlyProperty &p = e.properties[k];
                    for (int a = 0; a < 3; ++a)
                        if (p.name == std::string(1, static_cast<char>('x' + a)) && !p.list)
                            axis[a] = static_cast<int>(k);
                }
                if (axis[0] < 0 || axis[1] < 0 || axis[2] < 0)
                    fail("element 'vertex' needs properties x, y and z");
                mesh.vertices.reserve(static_cast<std::size_t>(e.count));  // bounded by the file's size
                for (std::uint64_t r = 0; r < e.count; ++r)
                {
                    Vec3 v = Vec3::Zero();
                    for (std::size_t k = 0; k < e.properties.size(); ++k)
                    {
                        const PlyProperty &p = e.properties[k];
                        if (p.list)
                        {
                            skipProperty(e, p);
                            continue;
                        }
                        const double x = value(p.type);
                        for (int a = 0; a < 3; ++a)
                            if (axis[a] == static_cast<int>(k))
                                v[a] = x;
                    }
                    mesh.vertices.push_back(v);
                }
            }

            /// Polygons of three or more vertices become fans of triangles (every point of a planar
            /// polygon, convex or not, lies in one of its fan's triangles); points and lines are no
            /// surfaces and are skipped, as in the assimp formats.
            void readFaces(const PlyElement &e, std::uint64_t vertexCount, TriangleMesh &mesh)
            {
                bool found = false;
                for (const PlyProperty &p : e.properties)
                    found = found || (p.list && (p.name == "vertex_indices" || p.name == "vertex_index"));
                if (!found)
                    fail("element 'face' needs a list property vertex_indices");
                std::vector<unsigned int> polygon;
                for (std::uint64_t r = 0; r < e.count; ++r)
                    for (const PlyProperty &p : e.properties)
                    {
                        if (!p.list || (p.name != "vertex_indices" && p.name != "vertex_index"))
                        {
                            skipProperty(e, p);
                            continue;
                        }
                        const std::uint64_t n = listLength(e, p);
                        polygon.clear();
                        for (std::uint64_t k = 0; k < n; ++k)
                        {
                            const double index = value(p.type);
                            if (p.type.isFloat || index < 0 || index >= static_cast<double>(vertexCount))
                                fail("face " + std::to_string(r) + " names vertex " + std::to_string(index) + " of " +
                                     std::to_string(vertexCount));
                            polygon.push_back(static_cast<unsigned int>(index));
                        }
                        for (std::size_t k = 2; k < polygon.size(); ++k)
                            mesh.triangles.push_back({{polygon[0], polygon[k - 1], polygon[k]}});
                    }
            }
        };

        /// Which of our readers reads a file of an extension assimp does not know, told by its content
        /// as assimp tells these formats ("off" in the first 3 bytes: OFF; "solid" or "stl" near the
        /// start: STL), so that assimp's readers of them never run; "" for assimp's other readers.
        std::string byContent(const std::string &text)
        {
            std::string head = text.substr(0, 256);
            for (char &c : head)
                c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            if (head.substr(0, 3).find("off") != std::string::npos)
                return "off";
            if (head.find("solid") != std::string::npos || head.find("stl") != std::string::npos)
                return "stl";
            return "";
        }

        void collectTriangles(const aiScene *scene, const aiNode *node, const aiMatrix4x4 &parent, TriangleMesh &out)
        {
            const aiMatrix4x4 transform = parent * node->mTransformation;
            for (unsigned int m = 0; m < node->mNumMeshes; ++m)
            {
                const aiMesh *mesh = scene->mMeshes[node->mMeshes[m]];
                const auto base = static_cast<unsigned int>(out.vertices.size());
                for (unsigned int v = 0; v < mesh->mNumVertices; ++v)
                {
                    const aiVector3D p = transform * mesh->mVertices[v];
                    out.vertices.emplace_back(static_cast<double>(p.x), static_cast<double>(p.y),
                                              static_cast<double>(p.z));
                }
                for (unsigned int f = 0; f < mesh->mNumFaces; ++f)
                {
                    // a polygon becomes a fan (every point of a planar polygon, convex or not, lies in
                    // one of its fan's triangles); points and lines are not surfaces
                    const aiFace &face = mesh->mFaces[f];
                    for (unsigned int k = 0; k < face.mNumIndices; ++k)
                        if (face.mIndices[k] >= mesh->mNumVertices)
                            throw std::runtime_error("a face names vertex " + std::to_string(face.mIndices[k]) +
                                                     " of " + std::to_string(mesh->mNumVertices));
                    for (unsigned int k = 2; k < face.mNumIndices; ++k)
                        out.triangles.push_back(
                            {{base + face.mIndices[0], base + face.mIndices[k - 1], base + face.mIndices[k]}});
                }
            }
            for (unsigned int c = 0; c < node->mNumChildren; ++c)
                collectTriangles(scene, node->mChildren[c], transform, out);
        }

        TriangleMesh readWithAssimp(const std::string &path)
        {
            Assimp::Importer importer;
            auto *files = new RegularFilesOnly;
            importer.SetIOHandler(files);  // the importer owns it
            const aiScene *scene = nullptr;
            try
            {
                // no post-processing: polygons become fans in collectTriangles (assimp's Triangulate
                // step aborts on an assertion for some malformed faces)
                scene = importer.ReadFile(path, 0);
            }
            catch (const std::bad_alloc &)
            {
                throw std::runtime_error("flatlattice: cannot read mesh '" + path + "': out of memory");
            }
            catch (const std::length_error &)
            {
                throw std::runtime_error("flatlattice: cannot read mesh '" + path + "': a size beyond what fits");
            }
            if (scene == nullptr || scene->mRootNode == nullptr)
            {
                std::string why = detail::excerpt(importer.GetErrorString(), 300);
                if (const std::string refused = files->refusals(); !refused.empty())
                    why += " (not read: " + refused + ")";
                throw std::runtime_error("flatlattice: cannot read mesh '" + path + "': " + why);
            }
            TriangleMesh mesh;
            try
            {
                collectTriangles(scene, scene->mRootNode, aiMatrix4x4(), mesh);
            }
            catch (const std::runtime_error &e)
            {
                throw std::runtime_error("flatlattice: cannot read mesh '" + path + "': " + e.what());
            }
            return mesh;
        }

        /// A triangle is degenerate when |(b - a) x (c - a)| <= 1e-12 L^2, L its longest edge: its
        /// height over that edge is at most 1e-12 L (coincident or collinear vertices, or a sliver
        /// below the rounding of its coordinates). It covers no surface, at most a segment (which
        /// the neighbours of a closed mesh cover), and FCL's GJK cannot handle it robustly. The
        /// edges are scaled by their largest coordinate first so that no square overflows.
        /// @throws std::invalid_argument when an edge overflows a double
        bool degenerate(const Vec3 &a, const Vec3 &b, const Vec3 &c, std::size_t index)
        {
            Vec3 ab = b - a, ac = c - a;
            const Vec3 bc = c - b;
            const double scale =
                std::max({ab.cwiseAbs().maxCoeff(), ac.cwiseAbs().maxCoeff(), bc.cwiseAbs().maxCoeff()});
            if (!std::isfinite(scale))
                throw std::invalid_argument("flatlattice: mesh triangle " + std::to_string(index) +
                                            " has an edge longer than a double can hold");
            if (scale == 0.0)
                return true;
            ab /= scale;
            ac /= scale;
            const double longest2 = std::max({ab.squaredNorm(), ac.squaredNorm(), (bc / scale).squaredNorm()});
            return ab.cross(ac).norm() <= 1e-12 * longest2;
        }

        /// Removes the degenerate triangles (the rule above); returns how many remain.
        std::size_t dropDegenerate(TriangleMesh &mesh)
        {
            std::size_t kept = 0;
            for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
            {
                const auto &tri = mesh.triangles[t];
                if (!degenerate(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]], t))
                    mesh.triangles[kept++] = tri;
            }
            mesh.triangles.resize(kept);
            return kept;
        }

        // --- OctoMap ---------------------------------------------------------------------------

        /// Swaps std::cerr's buffer for a string's while it lives (restored on every path), so that
        /// what OctoMap prints there becomes part of our message. Two captures never overlap (a
        /// mutex); output of other threads to std::cerr meanwhile would be captured too.
        class CerrCapture
        {
        public:
            CerrCapture() : lock_(mutex()), old_(std::cerr.rdbuf(text_.rdbuf())) {}
            ~CerrCapture() { std::cerr.rdbuf(old_); }
            CerrCapture(const CerrCapture &) = delete;
            CerrCapture &operator=(const CerrCapture &) = delete;

            /// The first line captured, at most 200 characters, or "".
            std::string firstLine() const
            {
                std::string all = text_.str();
                const std::size_t begin = all.find_first_not_of(" \t\r\n");
                if (begin == std::string::npos)
                    return "";
                std::string line = all.substr(begin, all.find('\n', begin) - begin);
                if (!line.empty() && line.back() == '\r')
                    line.pop_back();
                return detail::excerpt(line, 200);
            }

        private:
            static std::mutex &mutex()
            {
                static std::mutex m;
                return m;
            }
            std::lock_guard<std::mutex> lock_;
            std::ostringstream text_;
            std::streambuf *old_;
        };

        /// An OctoMap file read and checked here before OctoMap sees it, because OctoMap's readers
        /// print on stderr (partly with fprintf, which no stream capture catches), accept a NaN
        /// resolution and a wrong node count (.ot), and recurse as deep as the data says (a file of
        /// 0xff bytes nests a million levels) reading past the end of a truncated file. The format:
        /// a first line "# Octomap OcTree binary file" (.bt) or "# Octomap OcTree file" (.ot);
        /// header lines "id OcTree", "size N" (nodes), "res R" and "# comments", ended by "data";
        /// then the nodes depth first: in .bt two bytes per inner node (2 bits per child: none,
        /// occupied leaf, free leaf, inner), in .ot a float log-odds and a byte of child bits per
        /// node. The walk checks the depth (OctoMap's 16 levels), the count and the length.
        std::shared_ptr<octomap::OcTree> readOctomap(const std::string &path)
        {
            const std::string text = fileText(path);
            auto bad = [&](const std::string &what)
            { throw std::runtime_error("flatlattice: OctoMap '" + path + "': " + what); };
            if (text.empty())
                bad("the file is empty");
            const std::size_t firstEnd = std::min(text.find('\n'), text.size());
            const std::string first = text.substr(0, firstEnd);
            bool binary = false;
            if (first.rfind("# Octomap OcTree binary file", 0) == 0)
                binary = true;
            else if (first.rfind("# Octomap OcTree file", 0) == 0)
                binary = false;
            else
                bad("not an OctoMap file: the first line is '" + detail::excerpt(first) +
                    "', not '# Octomap OcTree binary file' (.bt) or '# Octomap OcTree file' (.ot)");
            std::size_t pos = std::min(firstEnd + 1, text.size());
            std::string id, sizeText, resText;
            bool data = false;
            while (!data && pos < text.size())
            {
                const std::size_t end = std::min(text.find('\n', pos), text.size());
                const std::string line = text.substr(pos, end - pos);
                std::istringstream words(line);
                pos = std::min(end + 1, text.size());
                std::string key;
                if (!(words >> key) || key[0] == '#')
                    continue;
                std::string val, extra;
                if (key == "data")
                    data = true;
                else if ((key == "id" || key == "size" || key == "res") && (words >> val) && !(words >> extra))
                    (key == "id" ? id : key == "size" ? sizeText : resText) = val;
                else
                    bad("malformed header line '" + detail::excerpt(line) +
                        "' (expected 'id', 'size' and 'res' with one value each, '#' comments, then 'data')");
            }
            if (!data)
                bad("the header has no 'data' line (truncated?)");
            if (id.empty() || sizeText.empty() || resText.empty())
                bad("the header lacks " + std::string(id.empty() ? "'id'" : sizeText.empty() ? "'size'" : "'res'"));
            if (id != "OcTree" && id != "1")  // "1": OctoMap's former id of an OcTree
                bad("the tree is a '" + detail::excerpt(id) + "', not an OcTree");
            char *end = nullptr;
            const double res = std::strtod(resText.c_str(), &end);
            if (end != resText.c_str() + resText.size() || !std::isfinite(res) || res <= 0.0)
                bad("the resolution must be finite and > 0 (got '" + detail::excerpt(resText) + "')");
            std::size_t i = 0;
            std::uint64_t size = 0;
            if (!readCount(sizeText, i, size) || i != sizeText.size())
                bad("the size '" + detail::excerpt(sizeText) + "' is not a count of nodes");
            if (size == 0)
                bad("the tree is empty (size 0)");

            // the walk: a stack of how many inner children each open node has left to read
            constexpr int kDepth = 16;  // OctoMap's tree depth: leaves at depth 16 at the most
            const std::size_t dataStart = pos;
            std::uint64_t nodes = 1;
            std::vector<int> pending;
            auto truncated = [&]
            {
                bad("truncated: the data ends inside the tree (after " + std::to_string(nodes) + " of " +
                    std::to_string(size) + " nodes)");
            };
            auto readNode = [&](int depth)
            {
                int inner = 0;
                if (binary)
                {
                    if (text.size() - pos < 2)
                        truncated();
                    for (int half = 0; half < 2; ++half)
                    {
                        const auto bits = static_cast<unsigned char>(text[pos++]);
                        for (int c = 0; c < 4; ++c)
                        {
                            const int kind = (bits >> (2 * c)) & 3;  // 0 none, 1 free, 2 occupied, 3 inner
                            nodes += kind != 0;
                            inner += kind == 3;
                        }
                    }
                    if (inner > 0 && depth + 1 >= kDepth)
                        bad("the tree is deeper than OctoMap's " + std::to_string(kDepth) + " levels");
                }
                else
                {
                    if (text.size() - pos < 5)
                        truncated();
                    float logOdds;
                    std::memcpy(&logOdds, text.data() + pos, 4);
                    if (!std::isfinite(logOdds))
                        bad("node " + std::to_string(nodes) + " has a log-odds that is not finite");
                    const auto bits = static_cast<unsigned char>(text[pos + 4]);
                    pos += 5;
                    for (int c = 0; c < 8; ++c)
                        inner += (bits >> c) & 1;
                    if (inner > 0 && depth >= kDepth)
                        bad("the tree is deeper than OctoMap's " + std::to_string(kDepth) + " levels");
                }
                if (nodes > size)
                    bad("the header's size " + std::to_string(size) + " is less than the data's nodes");
                pending.push_back(inner);
            };
            readNode(0);
            while (!pending.empty())
            {
                if (pending.back() == 0)
                {
                    pending.pop_back();
                    continue;
                }
                --pending.back();
                if (!binary)
                    ++nodes;
                readNode(static_cast<int>(pending.size()));
            }
            if (nodes != size)
                bad("the header's size " + std::to_string(size) + " is not the data's " + std::to_string(nodes) +
                    " nodes");

            auto tree = std::make_shared<octomap::OcTree>(res);
            std::string said;
            {
                CerrCapture capture;
                std::istringstream in(text.substr(dataStart, pos - dataStart));
                if (binary)
                    tree->readBinaryData(in);
                else
                    tree->readData(in);
                tree->updateInnerOccupancy();  // an inner node is as occupied as its most occupied child
                said = capture.firstLine();
            }
            if (!said.empty())
                bad("OctoMap: " + said);
            if (tree->size() != size)
                bad("OctoMap read " + std::to_string(tree->size()) + " nodes of " + std::to_string(size));
            if (!std::isfinite(tree->getResolution()) || !(tree->getResolution() > 0.0))
                bad("the resolution must be finite and > 0");
            if (!(tree->getResolution() <= kMaxOctomapResolution))
                bad("the resolution " + std::to_string(tree->getResolution()) + " m is above the " +
                    std::to_string(kMaxOctomapResolution) + " m at which every cell lies within " + describeExtent() +
                    " m of the origin");
            return tree;
        }

        /// The leaves fcl::OcTree collides with, as cubes: at or above the tree's occupancy threshold
        /// and not free in FCL's sense (a log-odds of 0 or less is free to FCL, which tests that
        /// first, so a leaf at exactly 0 under the default threshold 0.5 collides with nothing).
        OctomapCells occupiedLeaves(const octomap::OcTree &tree)
        {
            OctomapCells out;
            out.resolution = tree.getResolution();
            for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
                if (tree.isNodeOccupied(*it) && it->getLogOdds() > 0.0f)
                    out.cells.push_back({Vec3(it.getX(), it.getY(), it.getZ()), it.getSize()});
            return out;
        }

        /// Shrinks [lo, hi] to the box of the cubes, slightly grown (1e-9 relative) so that the
        /// rounding of their corners stays inside: fcl::OcTree's own box is the whole tree's key
        /// range (+-3,276.8 m at 0.1 m), which would leave clearanceBound 0 and the box test
        /// useless everywhere. The occupied cubes are all an OcTree collides with. No cubes: unchanged.
        void fitBox(Vec3 &lo, Vec3 &hi, const Vec3 &l, const Vec3 &h)
        {
            const Vec3 slack =
                Vec3::Constant(1e-9 * (1.0 + std::max(l.cwiseAbs().maxCoeff(), h.cwiseAbs().maxCoeff())));
            lo = lo.cwiseMax(l - slack);
            hi = hi.cwiseMin(h + slack);
        }
        void fitBox(Vec3 &lo, Vec3 &hi, const std::vector<OccupiedCell> &cubes)
        {
            if (cubes.empty())
                return;
            Vec3 l = Vec3::Constant(std::numeric_limits<double>::infinity()), h = -l;
            for (const OccupiedCell &c : cubes)
            {
                const Vec3 half = Vec3::Constant(0.5 * c.edge);
                l = l.cwiseMin(c.centre - half);
                h = h.cwiseMax(c.centre + half);
            }
            fitBox(lo, hi, l, h);
        }

        fcl::Transform3d bodyTransform(const BodyPose &pose)
        {
            // Any rotation whose third column is z_B: the body is symmetric about that axis.
            fcl::Transform3d tf = fcl::Transform3d::Identity();
            const Vec3 zb = pose.zAxis.normalized();
            const Vec3 helper = std::abs(zb.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
            const Vec3 yb = zb.cross(helper).normalized();
            tf.linear().col(0) = yb.cross(zb);
            tf.linear().col(1) = yb;
            tf.linear().col(2) = zb;
            tf.translation() = pose.position;
            return tf;
        }

        /// FCL's distance with its own GJK (GST_INDEP). The libccd GJK (FCL's default) aborts on an
        /// assertion when the body exactly touches an object at its first support point (a zero
        /// search direction makes the ellipsoid's support NaN), e.g. a ball of radius 0.5 at 1 m
        /// from a sphere of radius 0.5, and it overestimated distances by up to 1.1e-3 m.
        double fclDistance(const fcl::CollisionObjectd &a, const fcl::CollisionObjectd &b)
        {
            fcl::DistanceRequestd request;
            request.gjk_solver_type = fcl::GST_INDEP;
            fcl::DistanceResultd result;
            fcl::distance(&a, &b, request, result);
            return result.min_distance;
        }
    }  // namespace

    TriangleMesh loadTriangleMesh(const std::string &path, const ModelPlacement &placement)
    {
        detail::requirePositive("mesh scale", placement.scale);
        detail::requireFiniteVector("mesh translation", placement.translation);
        const Eigen::Matrix3d &R = placement.rotation;
        if (!R.allFinite() || !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-9) || R.determinant() < 0)
            throw std::invalid_argument("flatlattice: mesh rotation must be a rotation matrix");
        const std::string text = fileText(path);
        const std::string ext = lowerExtension(path);
        std::string format = ext;
        if (text.rfind("ply\n", 0) == 0 || text.rfind("ply\r\n", 0) == 0)
            format = "ply";
        else if (format != "ply" && format != "stl" && format != "off" && format != "obj" &&
                 (ext.empty() || !Assimp::Importer().IsExtensionSupported("." + ext)))
            format = byContent(text);
        TriangleMesh mesh = format == "ply"   ? PlyReader(path, text).read()
                            : format == "stl" ? readStl(path, text)
                            : format == "off" ? readOff(path, text)
                            : format == "obj" ? readObj(path, text)
                                              : readWithAssimp(path);
        if (mesh.triangles.empty())
            throw std::runtime_error("flatlattice: mesh '" + path + "' has no triangles");
        for (Vec3 &v : mesh.vertices)
        {
            v = R * (placement.scale * v) + placement.translation;
            if (!v.allFinite())
                throw std::runtime_error("flatlattice: mesh '" + path + "' has a vertex that is not finite");
            if (!withinExtent(v))
                throw std::runtime_error("flatlattice: mesh '" + path + "' has a vertex at " + describePoint(v) +
                                         " m, beyond the " + describeExtent() + " m that obstacles may reach");
        }
        std::size_t kept = 0;
        try
        {
            kept = dropDegenerate(mesh);
        }
        catch (const std::invalid_argument &e)
        {
            throw std::runtime_error("flatlattice: mesh '" + path + "': " + std::string(e.what()).substr(13));
        }
        if (kept == 0)
            throw std::runtime_error("flatlattice: mesh '" + path +
                                     "' has only degenerate triangles (zero or negligible area)");
        return mesh;
    }

    struct FclObstacles::Impl
    {
        /// What the closed-form tests know of an object (Other: FCL only).
        enum class Kind
        {
            Box,
            Ball,
            Cylinder,
            Mesh,
            Other
        };
        struct Object
        {
            std::shared_ptr<fcl::CollisionObjectd> object;
            Vec3 lo, hi;  // world bounding box
            std::string what;
            Kind kind = Kind::Other;
            detail::BoxShape box{};
            detail::BallShape ball{};
            detail::CylinderShape cylinder{};
            std::shared_ptr<const detail::MeshDistanceField> mesh;
        };
        /// clearanceBound's index: a grid over the objects' boxes (padded) whose cells list the
        /// objects that can hold the least bound at a point of the cell. Every object's bound but a
        /// mesh field's is 1-Lipschitz in q (up to its allowance, 1e-9 per metre), so within a cell
        /// the least bound is at most U, the least such bound at the cell's centre plus the cell's
        /// half-diagonal; every bound is at least the distance to the object's box, so an object
        /// whose box lies farther than U from the cell cannot hold the least bound there and is not
        /// listed. The minimum over a cell's list is the minimum over all objects, bit for bit.
        struct BoundIndex
        {
            Vec3 origin;
            double edge = 0.0;
            std::array<int, 3> cells{};
            std::vector<std::uint32_t> first;   ///< per cell, the start of its list in `listed`; then the end
            std::vector<std::uint32_t> listed;  ///< object indices
        };

        std::vector<Object> objects;
        FclSettings settings;
        /// The index, built by the first clearanceBound after geometry is added (under the mutex;
        /// `indexed` says it is built, possibly as none).
        mutable std::mutex indexMutex;
        mutable std::atomic<bool> indexed{false};
        mutable std::unique_ptr<const BoundIndex> index;

        /// One object's share of clearanceBound at q.
        double boundOf(const Object &o, const Vec3 &q, double allowance) const
        {
            double b = (o.lo - q).cwiseMax(q - o.hi).cwiseMax(0.0).norm();
            if (settings.analytic)
            {
                if (o.kind == Kind::Ball)
                    b = std::max(b, (q - o.ball.centre).norm() - o.ball.radius - allowance);
                else if (o.kind == Kind::Cylinder)
                    b = std::max(b, o.cylinder.distance(q) - allowance);
                else if (o.kind == Kind::Mesh)
                    b = std::max(b, o.mesh->clearanceBound(q));
            }
            return b;
        }

        static double allowanceAt(const Vec3 &q) { return 1e-9 * (1.0 + q.cwiseAbs().maxCoeff()); }

        /// The index, built on first use; null when the objects are too few (or too many) for one.
        const BoundIndex *boundIndex() const
        {
            if (!indexed.load(std::memory_order_acquire))
            {
                const std::lock_guard<std::mutex> lock(indexMutex);
                if (!indexed.load(std::memory_order_relaxed))
                {
                    index = buildBoundIndex();
                    indexed.store(true, std::memory_order_release);
                }
            }
            return index.get();
        }

        std::unique_ptr<const BoundIndex> buildBoundIndex() const
        {
            // Below this many objects the plain loop is as fast. The grid aims at 8 cells per
            // object within [512, 32,768] and at most 2^23 / n (its building computes a bound per
            // object for each block and one per block's object for each cell), with at most 2^24
            // entries; beyond 16,384 objects there is no index. (Finer grids list fewer objects per
            // cell but cost more to build than short searches save: callgrind, the forest's
            // 24 cylinders.)
            constexpr std::size_t kMinObjects = 4, kMinCells = 512, kMaxCells = 32768;
            constexpr std::size_t kMaxWork = std::size_t{1} << 23, kMaxEntries = std::size_t{1} << 24;
            const std::size_t n = objects.size();
            if (n < kMinObjects || n * kMinCells > kMaxWork)
                return nullptr;
            Vec3 lo = objects.front().lo, hi = objects.front().hi;
            for (const auto &o : objects)
            {
                lo = lo.cwiseMin(o.lo);
                hi = hi.cwiseMax(o.hi);
            }
            // a margin around the objects where queries are common (the space between and around
            // them); beyond it the loop answers
            const double pad = std::max(0.5, 0.1 * (hi - lo).maxCoeff());
            lo.array() -= pad;
            hi.array() += pad;
            const Vec3 extent = hi - lo;
            const std::size_t target = std::clamp(8 * n, kMinCells, std::min(kMaxCells, kMaxWork / n));
            auto grid = std::make_unique<BoundIndex>();
            grid->origin = lo;
            grid->edge = std::cbrt(extent.prod() / static_cast<double>(target));
            std::size_t total = 0;
            for (;;)
            {
                total = 1;
                for (int a = 0; a < 3; ++a)
                {
                    grid->cells[static_cast<std::size_t>(a)] =
                        static_cast<int>(std::max(1.0, std::ceil(extent[a] / grid->edge)));
                    total *= static_cast<std::size_t>(grid->cells[static_cast<std::size_t>(a)]);
                }
                if (total <= 2 * target)
                    break;
                grid->edge *= 1.25;
            }
            // Cells are listed block by block (4 x 4 x 4 cells): a block's own list (the same rule
            // over the block) holds every object a cell of it can list, so a cell's bounds are
            // computed over its block's list only.
            constexpr int kBlock = 4;
            const std::array<int, 3> &c = grid->cells;
            std::vector<std::vector<std::uint32_t>> lists(total);
            std::vector<std::uint32_t> all(n), block;
            for (std::size_t i = 0; i < n; ++i)
                all[i] = static_cast<std::uint32_t>(i);
            // the objects of `from` that can hold the least bound in the cube of this centre and
            // half-edge (metres)
            auto candidates = [&](const Vec3 &centre, double halfEdge, const std::vector<std::uint32_t> &from,
                                  std::vector<std::uint32_t> &out)
            {
                // covers the allowance's change across the box and the rounding of the bounds and
                // of the cell a query falls in
                const double slack = 1e-6 * (1.0 + centre.cwiseAbs().maxCoeff() + halfEdge);
                double reach = std::numeric_limits<double>::infinity();
                for (const std::uint32_t i : from)
                    if (!(settings.analytic && objects[i].kind == Kind::Mesh))
                        reach = std::min(reach, boundOf(objects[i], centre, allowanceAt(centre)));
                reach += std::sqrt(3.0) * halfEdge + 2.0 * slack;
                const Vec3 boxLo = centre.array() - halfEdge - slack, boxHi = centre.array() + halfEdge + slack;
                out.clear();
                for (const std::uint32_t i : from)
                {
                    const Object &o = objects[i];
                    if ((o.lo - boxHi).cwiseMax(boxLo - o.hi).cwiseMax(0.0).norm() <= reach)
                        out.push_back(i);
                }
            };
            std::size_t entries = 0;
            for (int bz = 0; bz < c[2]; bz += kBlock)
                for (int by = 0; by < c[1]; by += kBlock)
                    for (int bx = 0; bx < c[0]; bx += kBlock)
                    {
                        const Vec3 corner = lo + grid->edge * Vec3(bx, by, bz);
                        candidates(corner.array() + 0.5 * kBlock * grid->edge, 0.5 * kBlock * grid->edge, all, block);
                        for (int z = bz; z < std::min(bz + kBlock, c[2]); ++z)
                            for (int y = by; y < std::min(by + kBlock, c[1]); ++y)
                                for (int x = bx; x < std::min(bx + kBlock, c[0]); ++x)
                                {
                                    auto &list = lists[static_cast<std::size_t>((z * c[1] + y) * c[0] + x)];
                                    candidates(lo + grid->edge * Vec3(x + 0.5, y + 0.5, z + 0.5), 0.5 * grid->edge,
                                               block, list);
                                    entries += list.size();
                                    if (entries > kMaxEntries)
                                        return nullptr;
                                }
                    }
            grid->first.reserve(total + 1);
            grid->listed.reserve(entries);
            for (const auto &list : lists)
            {
                grid->first.push_back(static_cast<std::uint32_t>(grid->listed.size()));
                grid->listed.insert(grid->listed.end(), list.begin(), list.end());
            }
            grid->first.push_back(static_cast<std::uint32_t>(grid->listed.size()));
            return grid;
        }

        Object &add(std::shared_ptr<fcl::CollisionGeometryd> geometry, const fcl::Transform3d &tf, std::string what)
        {
            index.reset();  // (adding geometry is not thread-safe: no query runs meanwhile)
            indexed.store(false, std::memory_order_release);
            auto object = std::make_shared<fcl::CollisionObjectd>(std::move(geometry), tf);
            object->computeAABB();
            const auto &box = object->getAABB();
            Object o;
            o.object = std::move(object);
            o.lo = box.min_;
            o.hi = box.max_;
            o.what = std::move(what);
            objects.push_back(std::move(o));
            return objects.back();
        }

        /// The closed-form verdict on `o` for the body within `threshold`.
        detail::ShapeVerdict judge(const Object &o, const detail::BodyAtPose &body, double threshold, const Vec3 &lo,
                                   const Vec3 &hi) const
        {
            switch (o.kind)
            {
                case Kind::Box:
                    return detail::judgeBox(body, o.box, threshold);
                case Kind::Ball:
                    return detail::judgeBall(body, o.ball, threshold);
                case Kind::Cylinder:
                    return detail::judgeCylinder(body, o.cylinder, threshold);
                case Kind::Mesh:
                    return judgeMesh(*o.mesh, body, threshold, lo, hi);
                case Kind::Other:
                    break;
            }
            return detail::ShapeVerdict::Unsure;
        }

        /// Free when the field's bound at the centre exceeds the reach by the threshold, else the
        /// triangles of the voxels that the body's box [lo, hi] (grown by the threshold) overlaps,
        /// one by one: every mesh point within the threshold of the body lies in that box.
        static detail::ShapeVerdict judgeMesh(const detail::MeshDistanceField &field, const detail::BodyAtPose &body,
                                              double threshold, const Vec3 &lo, const Vec3 &hi)
        {
            const Vec3 &p = body.centre();
            const double allowance = 1e-9 * (1.0 + p.cwiseAbs().maxCoeff() + body.reach());
            if (field.clearanceBound(p) - body.reach() > threshold + allowance)
                return detail::ShapeVerdict::Free;
            detail::ShapeVerdict verdict = detail::ShapeVerdict::Free;
            field.forEachTriangleIn(lo, hi,
                                    [&](const detail::TriangleShape &t)
                                    {
                                        const Vec3 tlo = t.a.cwiseMin(t.b).cwiseMin(t.c);
                                        const Vec3 thi = t.a.cwiseMax(t.b).cwiseMax(t.c);
                                        if ((tlo.array() > hi.array()).any() || (thi.array() < lo.array()).any())
                                            return true;
                                        switch (detail::judgeTriangle(body, t, threshold))
                                        {
                                            case detail::ShapeVerdict::Near:
                                                verdict = detail::ShapeVerdict::Near;
                                                return false;
                                            case detail::ShapeVerdict::Unsure:
                                                verdict = detail::ShapeVerdict::Unsure;
                                                return true;
                                            case detail::ShapeVerdict::Free:
                                                break;
                                        }
                                        return true;
                                    });
            return verdict;
        }
    };

    std::size_t FclObstacles::meshFieldVoxelBudget(std::size_t triangles)
    {
        // like a point cloud's field: a few triangles far apart get no more than 2^20 voxels
        return std::max<std::size_t>(std::size_t{1} << 20, 1024 * triangles);
    }

    FclObstacles::FclObstacles() : impl_(std::make_unique<Impl>()) {}

    FclObstacles::FclObstacles(const FclSettings &settings) : impl_(std::make_unique<Impl>())
    {
        detail::requirePositive("FclSettings::meshFieldResolution", settings.meshFieldResolution);
        detail::requireNonNegative("FclSettings::meshFieldPadding", settings.meshFieldPadding);
        if (settings.maxMeshFieldVoxels < 1)
            throw std::invalid_argument("flatlattice: FclSettings::maxMeshFieldVoxels must be >= 1");
        impl_->settings = settings;
    }

    FclObstacles::~FclObstacles() = default;

    std::size_t FclObstacles::objectCount() const
    {
        return impl_->objects.size();
    }

    void FclObstacles::addBox(const Vec3 &center, const Vec3 &size)
    {
        detail::requireFiniteVector("box center", center);
        for (int i = 0; i < 3; ++i)
            detail::requirePositive("box size", size[i]);
        requireWithinExtent("box", center, 0.5 * size);
        fcl::Transform3d tf = fcl::Transform3d::Identity();
        tf.translation() = center;
        Impl::Object &o = impl_->add(std::make_shared<fcl::Boxd>(size), tf, "box");
        o.kind = Impl::Kind::Box;
        o.box = {center - 0.5 * size, center + 0.5 * size};
    }

    void FclObstacles::addCylinder(const Vec3 &center, double radius, double height)
    {
        detail::requireFiniteVector("cylinder center", center);
        detail::requirePositive("cylinder radius", radius);
        detail::requirePositive("cylinder height", height);
        requireWithinExtent("cylinder", center, Vec3(radius, radius, 0.5 * height));
        fcl::Transform3d tf = fcl::Transform3d::Identity();
        tf.translation() = center;
        Impl::Object &o = impl_->add(std::make_shared<fcl::Cylinderd>(radius, height), tf, "cylinder");
        o.kind = Impl::Kind::Cylinder;
        o.cylinder = {center, radius, 0.5 * height};
    }

    void FclObstacles::addSphere(const Vec3 &center, double radius)
    {
        detail::requireFiniteVector("sphere center", center);
        detail::requirePositive("sphere radius", radius);
        requireWithinExtent("sphere", center, Vec3::Constant(radius));
        fcl::Transform3d tf = fcl::Transform3d::Identity();
        tf.translation() = center;
        Impl::Object &o = impl_->add(std::make_shared<fcl::Sphered>(radius), tf, "sphere");
        o.kind = Impl::Kind::Ball;
        o.ball = {center, radius};
    }

    void FclObstacles::addMesh(const TriangleMesh &mesh)
    {
        if (mesh.triangles.empty())
            throw std::invalid_argument("flatlattice: a mesh needs at least one triangle");
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
            for (unsigned int v : mesh.triangles[t])
                if (v >= mesh.vertices.size())
                    throw std::invalid_argument("flatlattice: mesh triangle " + std::to_string(t) + " names vertex " +
                                                std::to_string(v) + " of " + std::to_string(mesh.vertices.size()));
        for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
        {
            if (!mesh.vertices[v].allFinite())
                throw std::invalid_argument("flatlattice: mesh vertex " + std::to_string(v) + " is not finite");
            if (!withinExtent(mesh.vertices[v]))
                throw std::invalid_argument("flatlattice: mesh vertex " + std::to_string(v) + " lies at " +
                                            describePoint(mesh.vertices[v]) + " m, beyond the " + describeExtent() +
                                            " m that obstacles may reach");
        }
        std::vector<fcl::Triangle> triangles;
        triangles.reserve(mesh.triangles.size());
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
        {
            const auto &tri = mesh.triangles[t];
            if (!degenerate(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]], t))
                triangles.emplace_back(tri[0], tri[1], tri[2]);
        }
        if (triangles.empty())
            throw std::invalid_argument(
                "flatlattice: every triangle of the mesh is degenerate (zero or negligible area)");
        auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
        model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(mesh.vertices.size()));
        model->addSubModel(mesh.vertices, triangles);
        model->endModel();
        std::vector<detail::TriangleShape> shapes;
        shapes.reserve(triangles.size());
        for (const fcl::Triangle &t : triangles)
        {
            const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
            shapes.push_back({a, b, c, (b - a).cross(c - a).normalized()});
        }
        Impl::Object &o = impl_->add(model, fcl::Transform3d::Identity(),
                                     "mesh of " + std::to_string(triangles.size()) + " triangles");
        o.kind = Impl::Kind::Mesh;
        o.mesh = std::make_shared<const detail::MeshDistanceField>(
            std::move(shapes), impl_->settings.meshFieldResolution, impl_->settings.meshFieldPadding,
            std::min(impl_->settings.maxMeshFieldVoxels, meshFieldVoxelBudget(triangles.size())));
    }

    void FclObstacles::addMeshFile(const std::string &path, const ModelPlacement &placement)
    {
        addMesh(loadTriangleMesh(path, placement));
    }

    OctomapCells FclObstacles::addOctomapFile(const std::string &path)
    {
        const std::shared_ptr<octomap::OcTree> tree = readOctomap(path);
        const auto leaves = tree->getNumLeafNodes();
        OctomapCells occupied = occupiedLeaves(*tree);
        Impl::Object &o = impl_->add(
            std::make_shared<fcl::OcTreed>(tree), fcl::Transform3d::Identity(),
            "OctoMap of " + std::to_string(leaves) + " leaves at " + std::to_string(tree->getResolution()) + " m");
        fitBox(o.lo, o.hi, occupied.cells);
        return occupied;
    }

    OctomapCells FclObstacles::readOctomapCells(const std::string &path)
    {
        return occupiedLeaves(*readOctomap(path));
    }

    namespace
    {
        /// The grid cells of a cube of FclObstacles::addOctomapCells: the key of its first per axis
        /// (OctoMap's key of the cell [k res, (k + 1) res) is k + 32768 in 16 bits, as in
        /// addOccupancyGrid) and how many per axis.
        struct CubeSpan
        {
            long long first[3];
            long long n;
        };

        /// The cubes' spans, each checked (see FclObstacles::addOctomapCells).
        /// @throws std::invalid_argument as addOctomapCells does
        std::vector<CubeSpan> cubeSpans(const std::vector<OccupiedCell> &cells, double resolution)
        {
            if (!(std::isfinite(resolution) && resolution > 0.0 && resolution <= kMaxOctomapResolution))
            {
                std::ostringstream msg;
                msg.precision(12);
                msg << "flatlattice: an OctoMap's resolution must be finite, > 0 and at most " << kMaxOctomapResolution
                    << " m (got " << resolution << ")";
                throw std::invalid_argument(msg.str());
            }
            constexpr long long kOffset = 32768, kKeys = 65536;
            std::vector<CubeSpan> spans;
            spans.reserve(cells.size());
            unsigned long long total = 0;
            for (std::size_t i = 0; i < cells.size(); ++i)
            {
                const OccupiedCell &c = cells[i];
                auto bad = [&](const std::string &what)
                {
                    std::ostringstream msg;
                    msg.precision(12);
                    msg << "flatlattice: OctoMap cube " << i << " (centre " << describePoint(c.centre) << ", edge "
                        << c.edge << " m) " << what;
                    throw std::invalid_argument(msg.str());
                };
                if (!c.centre.allFinite() || !std::isfinite(c.edge) || !(c.edge > 0.0))
                    bad("is not finite with an edge > 0");
                const double ratio = c.edge / resolution;
                const double levels = std::round(std::log2(ratio));
                if (!(levels >= 0.0 && levels <= 16.0) || std::abs(ratio - std::ldexp(1.0, static_cast<int>(levels))) >
                                                              1e-9 * std::ldexp(1.0, static_cast<int>(levels)))
                    bad("has an edge that is not the resolution " + std::to_string(resolution) +
                        " m times a power of 2 up to 2^16");
                CubeSpan span{{0, 0, 0}, 1LL << static_cast<int>(levels)};
                for (int a = 0; a < 3; ++a)
                {
                    const double corner = (c.centre[a] - 0.5 * c.edge) / resolution;
                    const double k = std::round(corner);
                    if (!(std::abs(corner) < 1e9) || std::abs(corner - k) > 1e-6)
                        bad("has a corner off the grid of the resolution " + std::to_string(resolution) + " m");
                    span.first[a] = static_cast<long long>(k) + kOffset;
                    if (span.first[a] < 0 || span.first[a] + span.n > kKeys)
                        bad("reaches beyond the cells -32768..32767 around the origin that an OctoMap holds");
                }
                const auto gridCells = static_cast<unsigned long long>(span.n * span.n * span.n);
                if (gridCells > FclObstacles::kMaxOctomapGridCells - total)
                    throw std::invalid_argument("flatlattice: the OctoMap cubes hold more than 2^24 grid cells of " +
                                                std::to_string(resolution) + " m (at cube " + std::to_string(i) + ")");
                total += gridCells;
                spans.push_back(span);
            }
            return spans;
        }
    }  // namespace

    void FclObstacles::checkOctomapCells(const std::vector<OccupiedCell> &cells, double resolution)
    {
        (void)cubeSpans(cells, resolution);
    }

    void FclObstacles::addOctomapCells(const std::vector<OccupiedCell> &cells, double resolution)
    {
        const std::vector<CubeSpan> spans = cubeSpans(cells, resolution);
        if (spans.empty())
            return;  // nothing to hit
        auto tree = std::make_shared<octomap::OcTree>(resolution);
        for (const CubeSpan &span : spans)
            for (long long z = 0; z < span.n; ++z)
                for (long long y = 0; y < span.n; ++y)
                    for (long long x = 0; x < span.n; ++x)
                    {
                        const octomap::OcTreeKey key(static_cast<octomap::key_type>(span.first[0] + x),
                                                     static_cast<octomap::key_type>(span.first[1] + y),
                                                     static_cast<octomap::key_type>(span.first[2] + z));
                        if (tree->updateNode(key, true, /*lazy_eval=*/true) == nullptr)
                            throw std::logic_error("flatlattice: OctoMap refused a cell within its range");
                    }
        tree->updateInnerOccupancy();
        tree->prune();
        Impl::Object &o =
            impl_->add(std::make_shared<fcl::OcTreed>(tree), fcl::Transform3d::Identity(),
                       "OctoMap of " + std::to_string(spans.size()) + " cubes at " + std::to_string(resolution) + " m");
        fitBox(o.lo, o.hi, cells);
    }

    void FclObstacles::addOccupancyGrid(const OccupancyGrid &grid)
    {
        if (grid.dim() != 3)
            throw std::invalid_argument("flatlattice: only a 3-D occupancy grid becomes an OctoMap");
        // OctoMap's key of the cell [k res, (k + 1) res) is k + 32768 in 16 bits: it holds the cells
        // -32768..32767 around the world's origin. Keys are computed in integers, so no cell is
        // dropped or moved by rounding, however far from the origin.
        constexpr long long kOffset = 32768, kKeys = 65536;
        const double res = grid.resolution();
        if (!(res <= kMaxOctomapResolution))
        {
            std::ostringstream msg;
            msg.precision(12);
            msg << "flatlattice: the occupancy grid's resolution " << res << " m is above the " << kMaxOctomapResolution
                << " m at which every cell of an OctoMap lies within " << describeExtent() << " m of the origin";
            throw std::invalid_argument(msg.str());
        }
        const auto &n = grid.cells();
        long long k0[3];
        for (int a = 0; a < 3; ++a)
        {
            const double k = grid.origin()[a] / res;
            const bool far = !(std::abs(k) < 1e15);  // and the integer below cannot overflow
            if (!far && std::abs(k - std::round(k)) > 1e-6)
                throw std::invalid_argument(
                    "flatlattice: the occupancy grid's origin must be a whole multiple of its "
                    "resolution to become an OctoMap (axis " +
                    std::to_string(a) + ")");
            k0[a] = far ? 0 : std::llround(k) + kOffset;  // the key of the grid's first cell
            if (far || k0[a] < 0 || k0[a] + n[a] > kKeys)
            {
                const char axis = static_cast<char>('x' + a);
                std::ostringstream msg;
                msg.precision(12);
                msg << "flatlattice: the occupancy grid spans " << grid.origin()[a] << " to "
                    << grid.origin()[a] + n[a] * res << " m on axis " << axis << ", beyond the " << -kOffset * res
                    << " to " << (kKeys - kOffset) * res
                    << " m (cells -32768..32767 around the origin) that an OctoMap of resolution " << res << " m holds";
                throw std::invalid_argument(msg.str());
            }
        }
        auto tree = std::make_shared<octomap::OcTree>(res);
        std::size_t occupied = 0, index = 0;
        Vec3 lowest = Vec3::Constant(std::numeric_limits<double>::infinity()), highest = -lowest;  // cell indices
        for (int z = 0; z < n.z(); ++z)
            for (int y = 0; y < n.y(); ++y)
                for (int x = 0; x < n.x(); ++x, ++index)
                {
                    if (!grid.occupiedAt(index))
                        continue;
                    lowest = lowest.cwiseMin(Vec3(x, y, z));
                    highest = highest.cwiseMax(Vec3(x, y, z));
                    const octomap::OcTreeKey key(static_cast<octomap::key_type>(k0[0] + x),
                                                 static_cast<octomap::key_type>(k0[1] + y),
                                                 static_cast<octomap::key_type>(k0[2] + z));
                    if (tree->updateNode(key, true, /*lazy_eval=*/true) == nullptr)
                        throw std::logic_error("flatlattice: OctoMap refused a cell within its range");
                    ++occupied;
                }
        if (occupied == 0)
            return;  // nothing to hit
        tree->updateInnerOccupancy();
        Impl::Object &o = impl_->add(
            std::make_shared<fcl::OcTreed>(tree), fcl::Transform3d::Identity(),
            "occupancy grid of " + std::to_string(occupied) + " occupied cells at " + std::to_string(res) + " m");
        fitBox(o.lo, o.hi, grid.origin() + res * lowest, grid.origin() + res * (highest + Vec3::Ones()));
    }

    bool FclObstacles::collides(const EllipsoidBody &body, const BodyPose &pose, double margin) const
    {
        const double grow = margin > 0.0 ? margin + kDistanceSlack : 0.0;
        const Vec3 half = body.halfExtents(pose.zAxis).array() + grow;
        const Vec3 lo = pose.position - half, hi = pose.position + half;
        std::shared_ptr<fcl::CollisionObjectd> query, outer;
        std::optional<detail::BodyAtPose> analytic;
        for (const auto &o : impl_->objects)
        {
            if ((lo.array() > o.hi.array()).any() || (hi.array() < o.lo.array()).any())
                continue;
            if (impl_->settings.analytic && o.kind != Impl::Kind::Other)
            {
                if (!analytic)
                    analytic.emplace(body, pose);
                const detail::ShapeVerdict verdict = impl_->judge(o, *analytic, grow, lo, hi);
                if (verdict == detail::ShapeVerdict::Free)
                    continue;
                if (verdict == detail::ShapeVerdict::Near)
                    return true;
            }
            if (margin > 0.0)
            {
                // The body scaled by s = 1 + grow / min(r, h) holds the body grown by `grow` (the
                // ball of radius grow lies in (grow / min(r, h)) E): when even it misses the object,
                // the object is farther than the margin and no distance is needed (GJK distances
                // against a mesh cost far more than a collision test).
                if (!outer)
                {
                    const double s = 1.0 + grow / body.minSemiAxis();
                    outer = std::make_shared<fcl::CollisionObjectd>(
                        std::make_shared<fcl::Ellipsoidd>(s * body.radius(), s * body.radius(), s * body.halfHeight()),
                        bodyTransform(pose));
                }
                fcl::CollisionRequestd request;
                fcl::CollisionResultd result;
                if (fcl::collide(outer.get(), o.object.get(), request, result) == 0)
                    continue;
            }
            if (!query)
                query = std::make_shared<fcl::CollisionObjectd>(
                    std::make_shared<fcl::Ellipsoidd>(body.radius(), body.radius(), body.halfHeight()),
                    bodyTransform(pose));
            fcl::CollisionRequestd request;
            fcl::CollisionResultd result;
            if (fcl::collide(query.get(), o.object.get(), request, result) > 0)
                return true;
            if (margin > 0.0 && fclDistance(*query, *o.object) <= margin + kDistanceSlack)
                return true;
        }
        return false;
    }

    double FclObstacles::clearanceBound(const Vec3 &q) const
    {
        double bound = kInfiniteClearance;
        const double allowance = Impl::allowanceAt(q);
        if (const Impl::BoundIndex *index = impl_->boundIndex())
        {
            // the cell of q, when q lies in the grid (a NaN coordinate does not)
            std::size_t cell = 0, stride = 1;
            bool inside = true;
            for (std::size_t a = 0; a < 3 && inside; ++a)
            {
                const double t = (q[static_cast<int>(a)] - index->origin[static_cast<int>(a)]) / index->edge;
                inside = t >= 0.0 && t < static_cast<double>(index->cells[a]);
                if (inside)
                    cell += stride * static_cast<std::size_t>(t);
                stride *= static_cast<std::size_t>(index->cells[a]);
            }
            if (inside)
            {
                for (std::uint32_t i = index->first[cell]; i < index->first[cell + 1]; ++i)
                    bound = std::min(bound, impl_->boundOf(impl_->objects[index->listed[i]], q, allowance));
                return bound;
            }
        }
        for (const auto &o : impl_->objects)
            bound = std::min(bound, impl_->boundOf(o, q, allowance));
        return bound;
    }

    double FclObstacles::distance(const EllipsoidBody &body, const BodyPose &pose) const
    {
        double best = kInfiniteClearance;
        fcl::CollisionObjectd query(std::make_shared<fcl::Ellipsoidd>(body.radius(), body.radius(), body.halfHeight()),
                                    bodyTransform(pose));
        for (const auto &o : impl_->objects)
        {
            fcl::CollisionRequestd request;
            fcl::CollisionResultd result;
            if (fcl::collide(&query, o.object.get(), request, result) > 0)
                return 0.0;
            best = std::min(best, std::max(0.0, fclDistance(query, *o.object) - kDistanceSlack));
        }
        return best;
    }

    std::string FclObstacles::describe() const
    {
        std::ostringstream s;
        s << "FCL geometry of " << impl_->objects.size() << " objects";
        for (const auto &o : impl_->objects)
            s << "; " << o.what;
        return s.str();
    }
}  // namespace flatlattice
