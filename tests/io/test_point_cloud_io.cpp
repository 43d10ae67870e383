#include "flatlattice/io/PointCloudIO.h"

#include "TestUtil.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

using flatlattice::readPointCloud;
using flatlattice::Vec3;

namespace
{
    std::string tempPath(const std::string &name)
    {
        return flatlattice::test::tempDir() + "io_" + name;
    }

    void writeFile(const std::string &path, const std::string &bytes)
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }

    template <class T>
    std::string bytesOf(T value, bool bigEndian = false)
    {
        std::string b(sizeof(T), '\0');
        std::memcpy(b.data(), &value, sizeof(T));
        if (bigEndian)
            std::reverse(b.begin(), b.end());
        return b;
    }

    /// The error message of readPointCloud, or "" when it succeeds.
    std::string errorOf(const std::string &path)
    {
        try
        {
            readPointCloud(path);
        }
        catch (const std::runtime_error &e)
        {
            return e.what();
        }
        return "";
    }

    const std::vector<Vec3> kPoints{Vec3(1.5, -2.25, 3), Vec3(0, 0.125, -7.5), Vec3(1e3, 2e-3, 4)};
}  // namespace

TEST(PointCloudIO, BinaryPlyRoundTrip)
{
    flatlattice::test::Random rng;
    std::vector<Vec3> pts;
    for (int i = 0; i < 1000; ++i)
        pts.push_back(rng.vector(50.0, 3).cast<float>().cast<double>());  // float32 is what the file holds
    const std::string path = tempPath("round.ply");
    flatlattice::writePointCloudPly(path, pts);
    EXPECT_EQ(readPointCloud(path), pts);
}

TEST(PointCloudIO, AsciiPlyWithOtherPropertiesAndElements)
{
    const std::string path = tempPath("ascii.ply");
    writeFile(path,
              "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 3\r\nproperty uchar "
              "intensity\r\nproperty double z\r\nproperty float x\r\nproperty float y\r\nelement face 1\r\n"
              "property list uchar int vertex_indices\r\nend_header\r\n"
              "7 3 1.5 -2.25\r\n0 -7.5 0 0.125\r\n255 4 1000 0.002\r\n3 0 1 2\r\n");
    EXPECT_EQ(readPointCloud(path), kPoints);
}

TEST(PointCloudIO, BigEndianDoublePlyWithPadding)
{
    std::string data =
        "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty short "
        "pad\nproperty double y\nproperty double z\nend_header\n";
    for (const Vec3 &p : kPoints)
        data += bytesOf(p.x(), true) + bytesOf(std::int16_t{-3}, true) + bytesOf(p.y(), true) + bytesOf(p.z(), true);
    const std::string path = tempPath("big.ply");
    writeFile(path, data);
    EXPECT_EQ(readPointCloud(path), kPoints);
}

TEST(PointCloudIO, PcdAsciiAndBinary)
{
    const std::string header =
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 8 8 8 4\nTYPE F F F U\nCOUNT 1 1 "
        "1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n";
    const std::string ascii = tempPath("a.pcd");
    writeFile(ascii, header + "DATA ascii\n1.5 -2.25 3 0\n0 0.125 -7.5 1\n1000 0.002 4 2\n");
    EXPECT_EQ(readPointCloud(ascii), kPoints);
    std::string bin = header + "DATA binary\n";
    for (const Vec3 &p : kPoints)
        bin += bytesOf(p.x()) + bytesOf(p.y()) + bytesOf(p.z()) + bytesOf(std::uint32_t{0xffffff});
    const std::string binary = tempPath("b.pcd");
    writeFile(binary, bin);
    EXPECT_EQ(readPointCloud(binary), kPoints);
}

TEST(PointCloudIO, XyzTextWithCommentsAndCommas)
{
    const std::string path = tempPath("pts.XYZ");
    writeFile(path, "# x y z\n1.5 -2.25 3\n\n0, 0.125, -7.5  # a comment\n1000 0.002 4 99\n");
    EXPECT_EQ(readPointCloud(path), kPoints);
}

TEST(PointCloudIO, BundledSkirCloud)
{
    const std::string path = std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/mpl/skir_cloud.ply";
    const auto pts = readPointCloud(path);
    ASSERT_EQ(pts.size(), 290725u);  // as examples/scenes/mpl/NOTICE.md says
    Vec3 lo = pts.front(), hi = pts.front();
    for (const Vec3 &p : pts)
    {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    EXPECT_NEAR(lo.norm(), 0.0, 1e-6);
    EXPECT_NEAR((hi - Vec3(10, 10, 6)).norm(), 0.0, 1e-5);
}

TEST(PointCloudIO, BadFilesNameTheFileAndTheProblem)
{
    struct Case
    {
        std::string name, bytes, expect;
    };
    const std::string plyHead =
        "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty "
        "float y\nproperty float z\nend_header\n";
    const std::vector<Case> cases{
        {"trunc.ply", plyHead + std::string(12, '\0'), "truncated: the header promises 2 points of 12 bytes"},
        {"noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",
         "no 'z' property"},
        {"magic.ply", "plx\n", "no 'ply' magic"},
        {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", "no end_header"},
        {"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n",
         "unknown PLY property type 'float128'"},
        {"count.ply", "ply\nformat ascii 1.0\nelement vertex -4\nend_header\n", "is not a count"},
        {"word.ply",
         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float "
         "z\nend_header\n1 two 3\n",
         "line 8: 'two' is not a number"},
        {"fmt.ply",
         "ply\nformat binary_middle_endian 1.0\nelement vertex 0\nproperty float x\nproperty float "
         "y\nproperty float z\nend_header\n",
         "unknown PLY format"},
        {"comp.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA binary_compressed\n", "binary_compressed"},
        {"nodata.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\n", "no DATA line"},
        {"sizes.pcd", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n", "same number"},
        {"key.pcd", "FIELDS x y z\nCOLOUR red\n", "unknown PCD header key 'COLOUR'"},
        {"short.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1 2 3\n", "truncated: 1 of 2"},
        {"few.xyz", "1 2 3\n4 5\n", "line 2: 2 values"},
        {"bad.txt", "1 2 3\n4 5 x6\n", "line 2: 'x6' is not a number"},
        {"cloud.obj", "v 1 2 3\n", "unknown extension 'obj'"},
    };
    for (const Case &c : cases)
    {
        const std::string path = tempPath(c.name);
        writeFile(path, c.bytes);
        const std::string err = errorOf(path);
        EXPECT_NE(err.find(c.expect), std::string::npos) << c.name << ": " << err;
        EXPECT_NE(err.find(path), std::string::npos) << c.name << ": " << err;
    }
    EXPECT_NE(errorOf(tempPath("missing.ply")).find("does not exist"), std::string::npos);
    // not a regular file: refused before reading, so a device or a pipe never blocks or runs for ever
    const std::string device = tempPath("zero.ply");
    std::filesystem::remove(device);
    std::filesystem::create_symlink("/dev/zero", device);
    EXPECT_NE(errorOf(device).find("is not a regular file"), std::string::npos) << errorOf(device);
    const std::string dir = tempPath("dir.xyz");
    std::filesystem::create_directories(dir);
    EXPECT_NE(errorOf(dir).find("is a directory"), std::string::npos) << errorOf(dir);
}

// A read that fails midway is an error, never the end of the file: /proc/self/mem passes the
// regular-file check and fails its first read with EIO, so a stream would see an empty cloud.
TEST(PointCloudIO, AnInputErrorMidwayIsAnError)
{
    for (const char *name : {"mem.xyz", "mem.ply", "mem.pcd"})
    {
        const std::string link = tempPath(name);
        std::filesystem::remove(link);
        std::filesystem::create_symlink("/proc/self/mem", link);
        const std::string err = errorOf(link);
        EXPECT_NE(err.find("read error"), std::string::npos) << name << ": " << err;
        EXPECT_NE(err.find(link), std::string::npos) << name << ": " << err;
    }
}

// PLY allows any element before the vertices; their rows are read past, never taken as vertices.
TEST(PointCloudIO, PlyElementsBeforeTheVerticesAreSkipped)
{
    const std::string ascii = tempPath("faces-first.ply");
    writeFile(ascii,
              "ply\nformat ascii 1.0\nelement face 2\nproperty list uchar int vertex_indices\nelement vertex 3\n"
              "property float x\nproperty float y\nproperty float z\nend_header\n3 0 1 2\n\n3 2 1 0\n"
              "1.5 -2.25 3\n0 0.125 -7.5\n1000 0.002 4\n");
    EXPECT_EQ(readPointCloud(ascii), kPoints);

    for (const bool big : {false, true})
    {
        std::string data = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                           " 1.0\nelement face 2\nproperty uchar flags\nproperty list uchar int vertex_indices\n"
                           "element edge 1\nproperty int vertex1\nproperty int vertex2\nelement vertex 3\n"
                           "property double x\nproperty double y\nproperty double z\nend_header\n";
        data += bytesOf<std::uint8_t>(7) + bytesOf<std::uint8_t>(3);
        for (const std::int32_t i : {0, 1, 2})
            data += bytesOf(i, big);
        data += bytesOf<std::uint8_t>(0) + bytesOf<std::uint8_t>(4);
        for (const std::int32_t i : {2, 1, 0, 1})
            data += bytesOf(i, big);
        data += bytesOf<std::int32_t>(0, big) + bytesOf<std::int32_t>(1, big);
        for (const Vec3 &p : kPoints)
            for (int a = 0; a < 3; ++a)
                data += bytesOf(p[a], big);
        const std::string path = tempPath(big ? "faces-first-be.ply" : "faces-first-le.ply");
        writeFile(path, data);
        EXPECT_EQ(readPointCloud(path), kPoints) << (big ? "big" : "little") << " endian";
        // the same file cut inside the faces is truncated, not misread
        writeFile(path, data.substr(0, data.find("end_header\n") + 11 + 5));
        EXPECT_NE(errorOf(path).find("truncated"), std::string::npos) << errorOf(path);
    }
}

// Header values that would overflow a record's size or offsets, or allocate gigabytes, are refused
// up front with the field named.
TEST(PointCloudIO, LyingHeaderSizesAreRefused)
{
    const std::string head = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";
    const std::vector<std::pair<std::string, std::string>> cases{
        {head + "COUNT 4294967296 1 1\nPOINTS 1\nDATA binary\n", "field 'x' has 4294967296 values"},
        {head + "COUNT 1 18446744073709551615 1\nPOINTS 1\nDATA binary\n", "field 'y' has"},
        {"FIELDS x y z w v\nSIZE 4 4 4 8 8\nTYPE F F F F F\nCOUNT 1 1 1 65536 65536\nPOINTS 1\nDATA binary\n",
         "a record of more than"},
        {head + "COUNT 1 1 0\nPOINTS 1\nDATA ascii\n1 2 3\n", "field 'z' has 0 values"},
        {head + "POINTS 4000000000\nDATA binary\n" + std::string(24, '\0'), "the header promises 4000000000 points"},
    };
    int i = 0;
    for (const auto &[text, expect] : cases)
    {
        const std::string path = tempPath("lying" + std::to_string(i++) + ".pcd");
        writeFile(path, text);
        const std::string err = errorOf(path);
        EXPECT_NE(err.find(expect), std::string::npos) << path << ": " << err;
    }
    const std::string ply = tempPath("lying.ply");
    writeFile(ply,
              "ply\nformat binary_little_endian 1.0\nelement vertex 18446744073709551615\nproperty float x\n"
              "property float y\nproperty float z\nend_header\n" +
                  std::string(12, '\0'));
    EXPECT_NE(errorOf(ply).find("the header promises"), std::string::npos) << errorOf(ply);
}

// Quoted input is cut to a short excerpt: a huge token never reaches the terminal whole.
TEST(PointCloudIO, MessagesQuoteAShortExcerpt)
{
    const std::string path = tempPath("huge-token.xyz");
    writeFile(path, "1 2 3\n" + std::string(1000000, 'x') + " 2 3\n");
    const std::string err = errorOf(path);
    EXPECT_NE(err.find("line 2: 'xxxx"), std::string::npos) << err.substr(0, 200);
    EXPECT_NE(err.find("(1000000 bytes)"), std::string::npos) << err.substr(0, 200);
    EXPECT_LT(err.size(), 300u + path.size());
}
