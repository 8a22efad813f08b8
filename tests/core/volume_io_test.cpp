// Loader tests: every format with an asymmetric volume (distinct values per voxel, so a flipped or permuted axis
// fails), round trips through save_nrrd, and one test per kind of bad input, each checking that the message
// names the file and the problem. Files are written at run time under a fresh temporary directory.

#include <volren/core/volume_io.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include <volren/core/error.h>

namespace fs = std::filesystem;
using volren::Endian;
using volren::LoadOptions;
using volren::ScalarType;
using volren::Volume;

namespace {

// A distinct value for every voxel of the small test volumes (i < 5, j < 4 keeps 1 + i + 5j + 23k unique), scaled
// per type so both bytes of 16-bit types and negative values are exercised.
double pattern(ScalarType type, int i, int j, int k) {
    const double v = 1 + i + 5 * j + 23 * k;
    switch (type) {
    case ScalarType::uint8: return v;
    case ScalarType::uint16: return v * 300;
    case ScalarType::int16: return 5 - v * 300;
    case ScalarType::float32: return v * 0.25 - 10.5;
    }
    return 0;
}

Volume make_pattern(glm::ivec3 dims, ScalarType type, glm::dvec3 spacing = glm::dvec3(1.0),
                    glm::dvec3 origin = glm::dvec3(0.0)) {
    Volume volume(dims, type, spacing, origin);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i)
                volume.set_value(i, j, k, pattern(type, i, j, k));
    return volume;
}

void expect_pattern(const Volume& volume, glm::ivec3 dims, ScalarType type) {
    ASSERT_EQ(volume.dims(), dims);
    ASSERT_EQ(volume.type(), type);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i)
                ASSERT_EQ(volume.value(i, j, k), pattern(type, i, j, k)) << "at " << i << "," << j << "," << k;
}

// Little- or big-endian bytes of the pattern, x fastest.
std::string pattern_bytes(glm::ivec3 dims, ScalarType type, Endian endian = Endian::little) {
    const Volume volume = make_pattern(dims, type);
    std::string bytes(reinterpret_cast<const char*>(volume.bytes().data()), volume.size_bytes());
    const std::size_t size = volren::scalar_size(type);
    if (endian == Endian::big)
        for (std::size_t n = 0; n < bytes.size(); n += size)
            std::reverse(bytes.begin() + n, bytes.begin() + n + size);
    return bytes;
}

// CRC-32 (RFC 1952) and Adler-32 (RFC 1950), so the tests can write gzip and zlib streams without linking zlib.
std::uint32_t crc32(const std::string& data) {
    std::uint32_t crc = 0xffffffffu;
    for (unsigned char c : data) {
        crc ^= c;
        for (int bit = 0; bit < 8; ++bit)
            crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}
std::uint32_t adler32(const std::string& data) {
    std::uint32_t a = 1, b = 0;
    for (unsigned char c : data) {
        a = (a + c) % 65521;
        b = (b + a) % 65521;
    }
    return (b << 16) | a;
}
void append_le32(std::string& out, std::uint32_t v) {
    for (int n = 0; n < 4; ++n)
        out += static_cast<char>((v >> (8 * n)) & 0xff);
}
// Deflate "stored" blocks (RFC 1951 section 3.2.4): valid compressed data without a compressor.
std::string deflate_stored(const std::string& data) {
    std::string out;
    std::size_t at = 0;
    do {
        const std::size_t length = std::min<std::size_t>(data.size() - at, 65535);
        const bool last = at + length == data.size();
        out += static_cast<char>(last ? 1 : 0);
        out += static_cast<char>(length & 0xff);
        out += static_cast<char>(length >> 8);
        out += static_cast<char>(~length & 0xff);
        out += static_cast<char>((~length >> 8) & 0xff);
        out += data.substr(at, length);
        at += length;
    } while (at < data.size());
    return out;
}
std::string gzip_stored(const std::string& data) {
    std::string out("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03", 10);
    out += deflate_stored(data);
    append_le32(out, crc32(data));
    append_le32(out, static_cast<std::uint32_t>(data.size()));
    return out;
}
std::string zlib_stored(const std::string& data) {
    std::string out("\x78\x01", 2);
    out += deflate_stored(data);
    const std::uint32_t adler = adler32(data);
    for (int n = 3; n >= 0; --n)
        out += static_cast<char>((adler >> (8 * n)) & 0xff);
    return out;
}

// The message of the volren::Error that `action` throws ("" when it throws none).
std::string error_of(const std::function<void()>& action) {
    try {
        action();
    } catch (const volren::Error& error) {
        return error.what();
    }
    return "";
}

#define EXPECT_ERROR_MENTIONS(message, ...)                                                \
    do {                                                                                   \
        const std::string message_ = (message);                                            \
        EXPECT_FALSE(message_.empty()) << "no volren::Error was thrown";                   \
        for (const char* part : {__VA_ARGS__})                                             \
            EXPECT_NE(message_.find(part), std::string::npos) << message_;                 \
        EXPECT_EQ(message_.find('\n'), std::string::npos) << "not one line: " << message_; \
    } while (0)

class VolumeIoTest : public ::testing::Test {
protected:
    void SetUp() override {
        static int counter = 0;
        dir_ = fs::temp_directory_path() /
               ("volren_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    fs::path write(const std::string& name, const std::string& contents) const {
        const fs::path path = dir_ / name;
        std::ofstream(path, std::ios::binary) << contents;
        return path;
    }

    fs::path dir_;
};

// ---------------------------------------------------------------------------------------------------------------
// Raw

TEST_F(VolumeIoTest, RawLoadsLittleEndianWithSpacingAndOrigin) {
    const glm::ivec3 dims(5, 4, 3);
    volren::RawVolumeDescription raw{write("a.raw", pattern_bytes(dims, ScalarType::uint16)),
                                     dims,
                                     ScalarType::uint16,
                                     {0.5, 1.0, 2.0},
                                     {-1.0, 2.0, 3.5}};
    const Volume volume = volren::load_raw(raw);
    expect_pattern(volume, dims, ScalarType::uint16);
    EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 1.0, 2.0));
    EXPECT_EQ(volume.origin(), glm::dvec3(-1.0, 2.0, 3.5));
}

TEST_F(VolumeIoTest, RawLoadsBigEndian) {
    const glm::ivec3 dims(5, 4, 3);
    for (ScalarType type : {ScalarType::uint16, ScalarType::int16, ScalarType::float32}) {
        volren::RawVolumeDescription raw{write("b.raw", pattern_bytes(dims, type, Endian::big)), dims, type};
        raw.endian = Endian::big;
        expect_pattern(volren::load_raw(raw), dims, type);
    }
}

TEST_F(VolumeIoTest, RawSkipsOffset) {
    const glm::ivec3 dims(4, 3, 2);
    volren::RawVolumeDescription raw{write("c.raw", std::string(17, 'h') + pattern_bytes(dims, ScalarType::int16)),
                                     dims, ScalarType::int16};
    raw.offset = 17;
    expect_pattern(volren::load_raw(raw), dims, ScalarType::int16);
}

TEST_F(VolumeIoTest, RawRejectsMissingFile) {
    volren::RawVolumeDescription raw{dir_ / "missing.raw", {2, 2, 2}, ScalarType::uint8};
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_raw(raw); }), "missing.raw", "no such file");
}

TEST_F(VolumeIoTest, RawRejectsDimsNotMatchingFileSize) {
    const fs::path path = write("short.raw", std::string(7, '\0'));
    volren::RawVolumeDescription raw{path, {2, 2, 2}, ScalarType::uint8};
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_raw(raw); }), "short.raw", "7 bytes", "needs 8");
    raw.dims = {1, 1, 4};
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_raw(raw); }), "short.raw", "needs 4");
}

TEST_F(VolumeIoTest, RawRejectsZeroAndNegativeDims) {
    volren::RawVolumeDescription raw{write("z.raw", "abcd"), {0, 2, 2}, ScalarType::uint8};
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_raw(raw); }), "z.raw", "must be positive", "0x2x2");
    raw.dims = {2, -2, 1};
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_raw(raw); }), "z.raw", "must be positive");
}

TEST_F(VolumeIoTest, RawRejectsOverflowingSize) {
    volren::RawVolumeDescription raw{write("o.raw", "abcd"), {INT_MAX, INT_MAX, INT_MAX}, ScalarType::float32};
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_raw(raw); }), "o.raw", "overflows");
}

TEST_F(VolumeIoTest, RawRejectsVolumeOverMemoryBudget) {
    volren::RawVolumeDescription raw{write("big.raw", std::string(64, '\0')), {4, 4, 4}, ScalarType::uint8};
    LoadOptions options;
    options.max_memory_bytes = 63;
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_raw(raw, options); }), "big.raw", "memory budget");
    options.max_memory_bytes = 64;
    EXPECT_EQ(volren::load_raw(raw, options).dims(), glm::ivec3(4));
}

TEST_F(VolumeIoTest, SaveRawWritesLittleEndianVoxels) {
    const glm::ivec3 dims(3, 2, 2);
    const fs::path path = dir_ / "out.raw";
    volren::save_raw(make_pattern(dims, ScalarType::uint16), path);
    std::ifstream file(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    EXPECT_EQ(bytes, pattern_bytes(dims, ScalarType::uint16));
}

// ---------------------------------------------------------------------------------------------------------------
// Dispatch and budget

TEST_F(VolumeIoTest, LoadVolumeRejectsUnknownExtensionListingFormats) {
    const fs::path path = write("volume.xyz", "hello");
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "volume.xyz", "unknown format", ".nrrd", ".mha",
                          ".vti", ".nii.gz", "DICOM");
}

TEST_F(VolumeIoTest, LoadVolumeRejectsMissingFile) {
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(dir_ / "nothing.nrrd"); }), "nothing.nrrd",
                          "no such file");
}

TEST_F(VolumeIoTest, DefaultMemoryBudgetIsHalfThePhysicalMemory) {
    const auto physical =
        static_cast<std::uint64_t>(sysconf(_SC_PHYS_PAGES)) * static_cast<std::uint64_t>(sysconf(_SC_PAGE_SIZE));
    EXPECT_EQ(LoadOptions::default_memory_budget(), physical / 2);
    EXPECT_EQ(LoadOptions{}.max_memory_bytes, physical / 2);
}

// ---------------------------------------------------------------------------------------------------------------
// NRRD

std::string nrrd_header(const std::string& type, const std::string& sizes, const std::string& extra = "") {
    return "NRRD0004\n# test\ntype: " + type + "\ndimension: 3\nsizes: " + sizes + "\n" + extra;
}

TEST_F(VolumeIoTest, NrrdRoundTripsEveryTypeAndTinyDims) {
    for (ScalarType type : {ScalarType::uint8, ScalarType::uint16, ScalarType::int16, ScalarType::float32}) {
        for (glm::ivec3 dims : {glm::ivec3(1, 1, 1), glm::ivec3(2, 2, 2), glm::ivec3(4, 4, 4), glm::ivec3(5, 4, 4),
                                glm::ivec3(3, 1, 2)}) {
            SCOPED_TRACE(std::string(volren::to_string(type)) + " " + std::to_string(dims.x) + "x" +
                         std::to_string(dims.y) + "x" + std::to_string(dims.z));
            const glm::dvec3 spacing(0.3, 1.7, 2.25), origin(-12.5, 0.1, 1e3 / 3.0);
            const fs::path path = dir_ / "round.nrrd";
            volren::save_nrrd(make_pattern(dims, type, spacing, origin), path);
            const Volume loaded = volren::load_volume(path);
            expect_pattern(loaded, dims, type);
            EXPECT_EQ(loaded.spacing(), spacing);
            EXPECT_EQ(loaded.origin(), origin);
        }
    }
}

TEST_F(VolumeIoTest, NrrdLoadsSpacingsFieldAndTypeSynonyms) {
    const glm::ivec3 dims(5, 4, 3);
    const fs::path path = write("a.nrrd", nrrd_header("unsigned short", "5 4 3",
                                                      "spacings: 0.5 1 2.5\nkinds: domain domain domain\n"
                                                      "endian: little\nencoding: raw\n\n") +
                                              pattern_bytes(dims, ScalarType::uint16));
    const Volume volume = volren::load_volume(path);
    expect_pattern(volume, dims, ScalarType::uint16);
    EXPECT_EQ(volume.value(4, 3, 2), 300.0 * (1 + 4 + 15 + 46));  // the far corner, pinned explicitly
    EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 1.0, 2.5));
    EXPECT_EQ(volume.origin(), glm::dvec3(0.0));
}

TEST_F(VolumeIoTest, NrrdLoadsBigEndian) {
    const glm::ivec3 dims(4, 4, 4);
    for (const char* type : {"int16", "float"}) {
        const ScalarType scalar = std::string(type) == "float" ? ScalarType::float32 : ScalarType::int16;
        const fs::path path = write("big.nrrd", nrrd_header(type, "4 4 4", "endian: big\nencoding: raw\n\n") +
                                                    pattern_bytes(dims, scalar, Endian::big));
        expect_pattern(volren::load_volume(path), dims, scalar);
    }
}

TEST_F(VolumeIoTest, NrrdLoadsDetachedHeaderWithByteSkip) {
    const glm::ivec3 dims(5, 4, 2);
    write("data.raw", std::string(9, 'x') + pattern_bytes(dims, ScalarType::float32));
    const fs::path path = write("d.nhdr", nrrd_header("float", "5 4 2",
                                                      "space origin: (1,2,3)\nendian: little\nencoding: raw\n"
                                                      "byte skip: 9\ndata file: data.raw\n"));
    const Volume volume = volren::load_volume(path);
    expect_pattern(volume, dims, ScalarType::float32);
    EXPECT_EQ(volume.origin(), glm::dvec3(1, 2, 3));
}

TEST_F(VolumeIoTest, NrrdLoadsGzipEncodingWithByteSkip) {
    const glm::ivec3 dims(5, 4, 3);
    const fs::path path = write("g.nrrd", nrrd_header("int16", "5 4 3",
                                                      "endian: little\nencoding: gzip\n"
                                                      "byte skip: 6\n\n") +
                                              gzip_stored("skipme" + pattern_bytes(dims, ScalarType::int16)));
    expect_pattern(volren::load_volume(path), dims, ScalarType::int16);
}

TEST_F(VolumeIoTest, NrrdLoadsAsciiEncoding) {
    std::string values;
    for (int n = 0; n < 8; ++n)
        values += std::to_string(n * 10) + (n % 2 ? "\n" : " ");
    const fs::path path = write("t.nrrd", nrrd_header("uchar", "2 2 2", "encoding: ascii\n\n") + values);
    const Volume volume = volren::load_volume(path);
    EXPECT_EQ(volume.value(1, 0, 0), 10.0);
    EXPECT_EQ(volume.value(0, 1, 1), 60.0);
}

// A time series (dimension 4, kinds "domain domain domain time"): frame t is the t-th block of the data, in every
// encoding; the time axis's "none" space direction and nan spacing are dropped.
TEST_F(VolumeIoTest, NrrdReadsTheChosenFrameOfATimeSeries) {
    const glm::ivec3 dims(5, 4, 3);
    const Volume second = make_pattern(dims, ScalarType::uint16);
    std::string frames = pattern_bytes(dims, ScalarType::uint8);
    for (std::size_t n = 0; n < second.voxel_count(); ++n)
        frames += static_cast<char>(200 - second.value(n) / 300);
    const std::string fields =
        "type: uint8\ndimension: 4\nsizes: 5 4 3 2\nkinds: domain domain domain time\n"
        "space dimension: 3\nspacings: 0.5 1 2 nan\n";
    std::string ascii;
    for (unsigned char c : frames)
        ascii += std::to_string(c) + " ";
    for (const auto& [name, body] : {std::pair<std::string, std::string>{"r.nrrd", "encoding: raw\n\n" + frames},
                                     {"g.nrrd", "encoding: gzip\n\n" + gzip_stored(frames)},
                                     {"a.nrrd", "encoding: ascii\n\n" + ascii}}) {
        SCOPED_TRACE(name);
        const fs::path path = write(name, "NRRD0004\n" + fields + body);
        EXPECT_EQ(volren::time_frame_count(path), 2);
        EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), name.c_str(), "time series of 2 frames",
                              "volume.time");
        LoadOptions options;
        options.time_frame = 0;
        expect_pattern(volren::load_volume(path, options), dims, ScalarType::uint8);
        options.time_frame = 1;
        const Volume volume = volren::load_volume(path, options);
        EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 1, 2));
        for (int k = 0; k < dims.z; ++k)
            for (int j = 0; j < dims.y; ++j)
                for (int i = 0; i < dims.x; ++i)
                    ASSERT_EQ(volume.value(i, j, k), 200 - pattern(ScalarType::uint16, i, j, k) / 300);
        options.time_frame = 2;
        EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path, options); }), name.c_str(), "volume.time = 2",
                              "out of range");
    }
    // space directions: the time axis is "none", the spatial ones are kept.
    const fs::path directions = write("sd.nrrd",
                                      "NRRD0004\ntype: uint8\ndimension: 4\nsizes: 5 4 3 2\n"
                                      "kinds: space space space list\nspace dimension: 3\n"
                                      "space directions: (0.5,0,0) (0,1,0) (0,0,2) none\n"
                                      "space origin: (1,2,3)\nencoding: raw\n\n" +
                                          frames);
    LoadOptions options;
    options.time_frame = 1;
    const Volume volume = volren::load_volume(directions, options);
    EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 1, 2));
    EXPECT_EQ(volume.origin(), glm::dvec3(1, 2, 3));
    EXPECT_EQ(volume.value(4, 3, 2), 200 - pattern(ScalarType::uint16, 4, 3, 2) / 300);
}

TEST_F(VolumeIoTest, NrrdRejectsTimeSeriesItCannotRead) {
    const std::string data(5 * 4 * 3 * 2, 'a');
    const auto nrrd = [&](const std::string& name, const std::string& sizes, const std::string& kinds) {
        return write(
            name, "NRRD0004\ntype: uint8\ndimension: 4\nsizes: " + sizes + "\n" + kinds + "encoding: raw\n\n" + data);
    };
    const fs::path first = nrrd("first.nrrd", "2 5 4 3", "kinds: list domain domain domain\n");
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(first); }), "first.nrrd", "time axis is axis 0",
                          "interleaved");
    const fs::path none = nrrd("none.nrrd", "5 4 3 2", "");
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(none); }), "none.nrrd", "kinds");
    const fs::path color = nrrd("rgb.nrrd", "5 4 3 2", "kinds: domain domain domain RGB-color\n");
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(color); }), "rgb.nrrd", "rgb-color", "multi-component");
}

TEST_F(VolumeIoTest, NrrdRejectsBadMagic) {
    const fs::path path = write("m.nrrd", "NRRX0004\ntype: uchar\n\n");
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "m.nrrd", "not a NRRD file");
}

TEST_F(VolumeIoTest, NrrdRejectsUnsupportedType) {
    const fs::path path =
        write("ty.nrrd", nrrd_header("double", "1 1 1", "endian: little\nencoding: raw\n\n") + std::string(8, '\0'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "ty.nrrd", "unsupported type 'double'");
}

TEST_F(VolumeIoTest, NrrdRejectsDimensionOtherThanThree) {
    const fs::path path =
        write("d4.nrrd", "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 1 2 2 2\n\n" + std::string(8, '\0'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "d4.nrrd", "dimension 4");
}

TEST_F(VolumeIoTest, NrrdRejectsZeroSize) {
    const fs::path path = write("z.nrrd", nrrd_header("uchar", "4 0 4", "encoding: raw\n\n"));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "z.nrrd", "sizes must be positive");
}

TEST_F(VolumeIoTest, NrrdRejectsNegativeSize) {
    const fs::path path = write("n.nrrd", nrrd_header("uchar", "4 -2 4", "encoding: raw\n\n"));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "n.nrrd", "sizes must be positive", "-2");
}

TEST_F(VolumeIoTest, NrrdRejectsTruncatedData) {
    const fs::path path = write("tr.nrrd", nrrd_header("ushort", "4 4 4", "endian: little\nencoding: raw\n\n") +
                                               pattern_bytes({4, 4, 4}, ScalarType::uint16).substr(0, 100));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "tr.nrrd", "truncated", "100 data bytes",
                          "needs 128");
}

TEST_F(VolumeIoTest, NrrdRejectsSizesSmallerThanTheData) {
    const fs::path path = write("ex.nrrd", nrrd_header("uchar", "2 2 2", "encoding: raw\n\n") + std::string(27, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "ex.nrrd", "19 bytes more");
}

TEST_F(VolumeIoTest, NrrdRejectsTruncatedGzipData) {
    const std::string stream = gzip_stored(pattern_bytes({4, 4, 4}, ScalarType::uint8));
    const fs::path path =
        write("tg.nrrd", nrrd_header("uchar", "4 4 4", "encoding: gzip\n\n") + stream.substr(0, stream.size() - 30));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "tg.nrrd", "truncated");
}

TEST_F(VolumeIoTest, NrrdRejectsMissingDetachedDataFile) {
    const fs::path path = write("lost.nhdr", nrrd_header("uchar", "2 2 2", "encoding: raw\ndata file: gone.raw\n"));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "lost.nhdr", "gone.raw", "no such file");
}

TEST_F(VolumeIoTest, NrrdRejectsUnsupportedEncoding) {
    const fs::path path = write("bz.nrrd", nrrd_header("uchar", "2 2 2", "encoding: bzip2\n\n"));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "bz.nrrd", "unsupported encoding 'bzip2'");
}

TEST_F(VolumeIoTest, NrrdRejectsMissingEndianForMultiByteTypes) {
    const fs::path path = write("e.nrrd", nrrd_header("short", "2 2 2", "encoding: raw\n\n") + std::string(16, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "e.nrrd", "endian");
}

// Turned axes are honoured (issue 20): each `space directions` vector is its axis's world step, converted from
// the named space to volren's LPS world (RAS: x and y negated).
TEST_F(VolumeIoTest, NrrdHonoursTurnedSpaceDirectionsInLps) {
    const fs::path path = write("r.nrrd", nrrd_header("uchar", "2 2 2",
                                                      "space: right-anterior-superior\nspace directions: (0,2,0) "
                                                      "(0.5,0,0) (0,0,-3)\nspace origin: (10,20,30)\n"
                                                      "encoding: raw\n\n") +
                                              std::string("abcdefgh"));
    const volren::Volume volume = volren::load_volume(path);
    EXPECT_EQ(volume.spacing(), glm::dvec3(2.0, 0.5, 3.0));
    EXPECT_EQ(volume.origin(), glm::dvec3(-10.0, -20.0, 30.0));
    // Voxel (1,1,1) in RAS is origin + (0,2,0) + (0.5,0,0) + (0,0,-3) = (10.5, 22, 27); in LPS (-10.5, -22, 27).
    EXPECT_EQ(volume.world_position(1, 1, 1), glm::dvec3(-10.5, -22.0, 27.0));
    EXPECT_EQ(volume.value(1, 1, 1), double('h'));  // the voxel order stays the file's
    EXPECT_FALSE(volume.axis_aligned());
}

TEST_F(VolumeIoTest, NrrdRejectsShearedSpaceDirections) {
    const fs::path path = write("sh.nrrd", nrrd_header("uchar", "2 2 2",
                                                       "space dimension: 3\nspace directions: (1,0,0) (0.1,1,0) "
                                                       "(0,0,1)\nencoding: raw\n\n") +
                                               std::string(8, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "sh.nrrd", "not orthogonal");
}

TEST_F(VolumeIoTest, NrrdRejectsNonPositiveSpacing) {
    const fs::path path =
        write("s.nrrd", nrrd_header("uchar", "2 2 2", "spacings: 1 -1 1\nencoding: raw\n\n") + std::string(8, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "s.nrrd", "spacings must be positive");
}

TEST_F(VolumeIoTest, NrrdRejectsHugeHeaderBeforeAllocating) {
    const fs::path path = write("huge.nrrd", nrrd_header("ushort", "2048 2048 2048",
                                                         "endian: little\n"
                                                         "encoding: raw\n\n") +
                                                 std::string(64, 'a'));
    LoadOptions options;
    options.max_memory_bytes = std::uint64_t{1} << 30;
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path, options); }), "huge.nrrd", "memory budget",
                          "2048x2048x2048");
}

TEST_F(VolumeIoTest, NrrdRejectsOverflowingSizes) {
    const fs::path path =
        write("of.nrrd", nrrd_header("float", "2000000000 2000000000 2000000000", "endian: little\nencoding: raw\n\n"));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "of.nrrd", "overflows");
}

// ---------------------------------------------------------------------------------------------------------------
// MetaImage

std::string mha_header(const std::string& type, const std::string& dims, const std::string& extra = "",
                       const std::string& data_file = "LOCAL") {
    return "ObjectType = Image\nNDims = 3\nDimSize = " + dims + "\nElementType = " + type + "\n" + extra +
           "ElementDataFile = " + data_file + "\n";
}

TEST_F(VolumeIoTest, MhaLoadsAttachedDataWithSpacingAndOffset) {
    const glm::ivec3 dims(5, 4, 3);
    const fs::path path = write("a.mha", mha_header("MET_SHORT", "5 4 3",
                                                    "BinaryData = True\nBinaryDataByteOrderMSB = False\n"
                                                    "ElementSpacing = 0.5 0.25 3\nOffset = -1 -2 -3\n") +
                                             pattern_bytes(dims, ScalarType::int16));
    const Volume volume = volren::load_volume(path);
    expect_pattern(volume, dims, ScalarType::int16);
    EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 0.25, 3));
    EXPECT_EQ(volume.origin(), glm::dvec3(-1, -2, -3));
}

TEST_F(VolumeIoTest, MhaLoadsBigEndian) {
    const glm::ivec3 dims(4, 4, 4);
    const fs::path path = write("b.mha", mha_header("MET_FLOAT", "4 4 4", "BinaryDataByteOrderMSB = True\n") +
                                             pattern_bytes(dims, ScalarType::float32, Endian::big));
    expect_pattern(volren::load_volume(path), dims, ScalarType::float32);
}

TEST_F(VolumeIoTest, MhdLoadsDetachedDataWithHeaderSize) {
    const glm::ivec3 dims(5, 4, 4);
    write("data.bin", std::string(32, 'h') + pattern_bytes(dims, ScalarType::uint16));
    const fs::path path = write("d.mhd", mha_header("MET_USHORT", "5 4 4", "HeaderSize = 32\n", "data.bin"));
    expect_pattern(volren::load_volume(path), dims, ScalarType::uint16);
}

TEST_F(VolumeIoTest, MhaLoadsCompressedData) {
    const glm::ivec3 dims(5, 4, 3);
    const std::string stream = zlib_stored(pattern_bytes(dims, ScalarType::uint8));
    const fs::path path = write("c.mha", mha_header("MET_UCHAR", "5 4 3",
                                                    "CompressedData = True\n"
                                                    "CompressedDataSize = " +
                                                        std::to_string(stream.size()) + "\n") +
                                             stream);
    expect_pattern(volren::load_volume(path), dims, ScalarType::uint8);
}

TEST_F(VolumeIoTest, MhaRejectsHuge2048CubedHeaderBeforeAllocating) {
    // vtkMetaImageReader throws std::bad_alloc on this header; ours must stop at the budget or the file size.
    const fs::path path = write("huge.mha", mha_header("MET_USHORT", "2048 2048 2048") + std::string(100, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "huge.mha");
    LoadOptions options;
    options.max_memory_bytes = std::uint64_t{1} << 30;
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path, options); }), "huge.mha", "memory budget");
    options.max_memory_bytes = std::uint64_t{1} << 40;
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path, options); }), "huge.mha", "truncated");
}

TEST_F(VolumeIoTest, MhaRejectsUnsupportedType) {
    const fs::path path = write("t.mha", mha_header("MET_DOUBLE", "1 1 1") + std::string(8, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "t.mha", "unsupported type 'MET_DOUBLE'");
}

TEST_F(VolumeIoTest, MhaRejectsTwoDimensions) {
    const fs::path path = write("n.mha",
                                "NDims = 2\nDimSize = 2 2\nElementType = MET_UCHAR\nElementDataFile = "
                                "LOCAL\nabcd");
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "n.mha", "NDims 2");
}

TEST_F(VolumeIoTest, MhaRejectsTruncatedData) {
    const fs::path path = write("tr.mha", mha_header("MET_USHORT", "4 4 4") + std::string(127, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "tr.mha", "truncated", "127", "128");
}

TEST_F(VolumeIoTest, MhaRejectsZeroDimSize) {
    const fs::path path = write("z.mha", mha_header("MET_UCHAR", "4 0 4"));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "z.mha", "DimSize must be positive");
}

TEST_F(VolumeIoTest, MhdRejectsMissingDataFile) {
    const fs::path path = write("m.mhd", mha_header("MET_UCHAR", "2 2 2", "", "absent.raw"));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "m.mhd", "absent.raw", "no such file");
}

// MetaIO lists TransformMatrix axis by axis (ITK's MetaImageIO): here i runs along world -y, j along +x.
TEST_F(VolumeIoTest, MhaHonoursTurnedTransform) {
    const fs::path path = write("r.mha", mha_header("MET_UCHAR", "2 2 2",
                                                    "TransformMatrix = 0 -1 0 1 0 0 0 0 1\n"
                                                    "Offset = 1 2 3\n"
                                                    "ElementSpacing = 2 3 4\n") +
                                             std::string("abcdefgh"));
    const volren::Volume volume = volren::load_volume(path);
    EXPECT_EQ(volume.world_position(1, 0, 0), glm::dvec3(1.0, 0.0, 3.0));  // 2 along -y
    EXPECT_EQ(volume.world_position(0, 1, 0), glm::dvec3(4.0, 2.0, 3.0));  // 3 along +x
    EXPECT_EQ(volume.world_position(0, 0, 1), glm::dvec3(1.0, 2.0, 7.0));
    EXPECT_EQ(volume.value(1, 0, 0), double('b'));
}

TEST_F(VolumeIoTest, MhaRejectsShearedTransform) {
    const fs::path path = write(
        "s.mha", mha_header("MET_UCHAR", "2 2 2", "TransformMatrix = 1 0 0 0.2 1 0 0 0 1\n") + std::string(8, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "s.mha", "not orthogonal");
}

TEST_F(VolumeIoTest, MhaRejectsMultiChannelData) {
    const fs::path path =
        write("v.mha", mha_header("MET_UCHAR", "2 2 2", "ElementNumberOfChannels = 3\n") + std::string(24, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "v.mha", "multi-component");
}

// ---------------------------------------------------------------------------------------------------------------
// VTK XML image data

std::string vti_file(const std::string& extent, const std::string& array_attributes, const std::string& values,
                     const std::string& appended = "") {
    return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"0.1\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt32\">\n  <ImageData WholeExtent=\"" +
           extent +
           "\" Origin=\"1 2 3\" "
           "Spacing=\"0.5 1.5 2\">\n    <Piece Extent=\"" +
           extent +
           "\">\n      <PointData Scalars=\"v\">\n"
           "        <DataArray Name=\"v\" " +
           array_attributes + ">" + values +
           "</DataArray>\n"
           "      </PointData>\n    </Piece>\n  </ImageData>\n" +
           appended + "</VTKFile>\n";
}

std::string ascii_values(glm::ivec3 dims, ScalarType type) {
    std::string text;
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i) {
                const double v = pattern(type, i, j, k);
                text += (type == ScalarType::float32 ? std::to_string(v) : std::to_string(static_cast<long>(v))) + " ";
            }
    return text;
}

TEST_F(VolumeIoTest, VtiLoadsAsciiDataWithOriginShiftedByExtent) {
    const glm::ivec3 dims(5, 4, 3);
    const fs::path path = write(
        "a.vti", vti_file("2 6 0 3 -1 1", "type=\"UInt16\" format=\"ascii\"", ascii_values(dims, ScalarType::uint16)));
    const Volume volume = volren::load_volume(path);
    expect_pattern(volume, dims, ScalarType::uint16);
    EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 1.5, 2));
    // Point (2, 0, -1) of the extent is voxel (0,0,0): origin + extent start * spacing.
    EXPECT_EQ(volume.origin(), glm::dvec3(1 + 2 * 0.5, 2, 3 - 2));
}

TEST_F(VolumeIoTest, VtiLoadsRawAppendedFloatData) {
    const glm::ivec3 dims(5, 4, 4);
    std::string block = pattern_bytes(dims, ScalarType::float32);
    std::string appended = "  <AppendedData encoding=\"raw\">\n_";
    append_le32(appended, static_cast<std::uint32_t>(block.size()));
    appended += block + "\n  </AppendedData>\n";
    const fs::path path =
        write("f.vti", vti_file("0 4 0 3 0 3", "type=\"Float32\" format=\"appended\" offset=\"0\"", "", appended));
    expect_pattern(volren::load_volume(path), dims, ScalarType::float32);
}

TEST_F(VolumeIoTest, VtiRejectsMultiComponentData) {
    const fs::path path = write("v.vti", vti_file("0 1 0 1 0 1",
                                                  "type=\"UInt8\" NumberOfComponents=\"3\" "
                                                  "format=\"ascii\"",
                                                  std::string(48, ' ')));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "v.vti", "multi-component");
}

TEST_F(VolumeIoTest, VtiRejectsHugeExtentBeforeReading) {
    const fs::path path = write("h.vti", vti_file("0 2047 0 2047 0 2047", "type=\"UInt16\" format=\"ascii\"", "1 2"));
    LoadOptions options;
    options.max_memory_bytes = std::uint64_t{1} << 30;
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path, options); }), "h.vti", "memory budget");
}

TEST_F(VolumeIoTest, VtiRejectsTooFewValues) {
    const fs::path path = write("s.vti", vti_file("0 1 0 1 0 1", "type=\"UInt8\" format=\"ascii\"", "1 2 3"));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "s.vti");
}

TEST_F(VolumeIoTest, VtiRejectsFileThatIsNotVtkXml) {
    const fs::path path = write("g.vti", "garbage, not XML");
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "g.vti", "not a VTK XML image data file");
}

// ---------------------------------------------------------------------------------------------------------------
// NIfTI-1

// A single-file NIfTI-1 header (nifti1.h field offsets) plus the 4 empty extension bytes: vox_offset 352.
struct NiftiFields {
    std::array<std::int16_t, 8> dim{3, 1, 1, 1, 1, 1, 1, 1};
    std::int16_t datatype = 2;
    std::int16_t bitpix = 8;
    std::array<float, 8> pixdim{1, 1, 1, 1, 1, 1, 1, 1};
    float scl_slope = 1.0f, scl_inter = 0.0f;
    std::int16_t qform_code = 0, sform_code = 0;
    std::array<float, 6> quatern{};  // b, c, d, qoffset x, y, z
    std::array<float, 12> srow{};
    std::int32_t sizeof_hdr = 348;
};

std::string nifti_header(const NiftiFields& f) {
    std::string h(352, '\0');
    const auto put = [&](std::size_t offset, const auto& value) {
        std::memcpy(h.data() + offset, &value, sizeof value);
    };
    put(0, f.sizeof_hdr);
    put(40, f.dim);
    put(70, f.datatype);
    put(72, f.bitpix);
    put(76, f.pixdim);
    put(108, 352.0f);
    put(112, f.scl_slope);
    put(116, f.scl_inter);
    put(252, f.qform_code);
    put(254, f.sform_code);
    put(256, f.quatern);
    put(280, f.srow);
    std::memcpy(h.data() + 344, "n+1\0", 4);
    return h;
}

NiftiFields nifti_fields(glm::ivec3 dims, std::int16_t datatype, std::int16_t bitpix) {
    NiftiFields f;
    f.dim = {3,
             static_cast<std::int16_t>(dims.x),
             static_cast<std::int16_t>(dims.y),
             static_cast<std::int16_t>(dims.z),
             1,
             1,
             1,
             1};
    f.datatype = datatype;
    f.bitpix = bitpix;
    f.pixdim = {1, 0.5f, 1.25f, 2, 1, 1, 1, 1};
    return f;
}

// NIfTI's world is RAS, volren's LPS: x_LPS = diag(-1, -1, 1) x_RAS (docs/formats.md).
const glm::dmat3 ras_to_lps(glm::dvec3(-1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 1));

TEST_F(VolumeIoTest, NiftiLoadsMniHeadWithSformPlacement) {
    const Volume volume = volren::load_volume(fs::path(VOLREN_SOURCE_DIR) / "datasets/mni152_t1_1mm.nii.gz");
    EXPECT_EQ(volume.dims(), glm::ivec3(197, 233, 189));
    EXPECT_EQ(volume.type(), ScalarType::uint8);
    EXPECT_EQ(volume.spacing(), glm::dvec3(1.0));
    EXPECT_EQ(volume.value(98, 116, 94), 198.0);  // the voxel order nibabel gives
    // sform_code 2, identity rotation, translation (-98, -134, -72) in RAS (nibabel's affine for this file):
    // voxel (i,j,k) lies at RAS (i - 98, j - 134, k - 72), so LPS (98 - i, 134 - j, k - 72).
    EXPECT_EQ(volume.origin(), glm::dvec3(98, 134, -72));
    EXPECT_EQ(volume.direction(), ras_to_lps);
    EXPECT_EQ(volume.world_position(98, 116, 94), glm::dvec3(0, 18, 22));
}

TEST_F(VolumeIoTest, NiftiLoadsAsymmetricVolumeWithQformOrigin) {
    const glm::ivec3 dims(5, 4, 3);
    NiftiFields f = nifti_fields(dims, 4, 16);
    f.qform_code = 1;
    f.quatern = {0, 0, 0, 10, -20, 30};
    const std::string file = nifti_header(f) + pattern_bytes(dims, ScalarType::int16);
    for (const fs::path& path : {write("a.nii", file), write("a.nii.gz", gzip_stored(file))}) {
        SCOPED_TRACE(path.string());
        const Volume volume = volren::load_volume(path);
        expect_pattern(volume, dims, ScalarType::int16);
        EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 1.25, 2));
        // The identity quaternion: RAS axes along +x +y +z from qoffset (10, -20, 30), so LPS from (-10, 20, 30).
        EXPECT_EQ(volume.origin(), glm::dvec3(-10, 20, 30));
        EXPECT_EQ(volume.direction(), ras_to_lps);
    }
}

// A flipped and a rotated sform: the voxels stay in the file's order, and each voxel's world position is the
// sform's (srow . [i j k 1], worked by hand below) turned into LPS.
TEST_F(VolumeIoTest, NiftiHonoursFlippedAndRotatedSform) {
    const glm::ivec3 dims(2, 2, 2);
    NiftiFields f = nifti_fields(dims, 2, 8);
    f.sform_code = 1;
    f.srow = {-0.5f, 0, 0, 7, 0, 1.25f, 0, 8, 0, 0, 2, 9};  // x flipped (radiological)
    Volume volume = volren::load_volume(write("flip.nii", nifti_header(f) + pattern_bytes(dims, ScalarType::uint8)));
    expect_pattern(volume, dims, ScalarType::uint8);
    EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 1.25, 2));
    EXPECT_EQ(volume.origin(), glm::dvec3(-7, -8, 9));  // RAS (7, 8, 9)
    // Voxel (1,1,1): RAS (-0.5 + 7, 1.25 + 8, 2 + 9) = (6.5, 9.25, 11).
    EXPECT_EQ(volume.world_position(1, 1, 1), glm::dvec3(-6.5, -9.25, 11));
    EXPECT_EQ(volume.direction(), glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 1)));

    f.srow = {0, -1.25f, 0, 7, 0.5f, 0, 0, 8, 0, 0, 2, 9};  // 90 degrees about z: i runs along +y, j along -x
    volume = volren::load_volume(write("turn.nii", nifti_header(f) + pattern_bytes(dims, ScalarType::uint8)));
    expect_pattern(volume, dims, ScalarType::uint8);
    EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 1.25, 2));
    // Voxel (1,1,1): RAS (-1.25 + 7, 0.5 + 8, 2 + 9) = (5.75, 8.5, 11).
    EXPECT_EQ(volume.world_position(1, 1, 1), glm::dvec3(-5.75, -8.5, 11));
    // Voxel (1,0,0): RAS (7, 8.5, 9).
    EXPECT_EQ(volume.world_position(1, 0, 0), glm::dvec3(-7, -8.5, 9));
}

TEST_F(VolumeIoTest, NiftiQformWithNegativeQfacFlipsTheThirdAxis) {
    const glm::ivec3 dims(2, 2, 3);
    NiftiFields f = nifti_fields(dims, 2, 8);  // pixdim 0.5, 1.25, 2
    f.pixdim[0] = -1;                          // qfac
    f.qform_code = 1;
    // 180 degrees about x: quaternion (a, b, c, d) = (0, 1, 0, 0), rotation diag(1, -1, -1) (nifti1.h).
    f.quatern = {1, 0, 0, 1, 2, 3};
    const Volume volume = volren::load_volume(write("q.nii", nifti_header(f) + pattern_bytes(dims, ScalarType::uint8)));
    expect_pattern(volume, dims, ScalarType::uint8);
    // RAS = diag(1, -1, -1) diag(0.5, 1.25, 2 * qfac) ijk + (1, 2, 3): voxel (1,1,2) at (1.5, 0.75, 7).
    EXPECT_EQ(volume.world_position(1, 1, 2), glm::dvec3(-1.5, -0.75, 7));
    EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 1.25, 2));
}

TEST_F(VolumeIoTest, NiftiWithoutQformOrSformUsesPixdimAlone) {
    const glm::ivec3 dims(2, 2, 2);
    const Volume volume = volren::load_volume(
        write("p.nii", nifti_header(nifti_fields(dims, 2, 8)) + pattern_bytes(dims, ScalarType::uint8)));
    // nifti1.h Method 1: RAS (0.5 i, 1.25 j, 2 k).
    EXPECT_EQ(volume.world_position(1, 1, 1), glm::dvec3(-0.5, -1.25, 2));
    EXPECT_EQ(volume.origin(), glm::dvec3(0.0));
}

TEST_F(VolumeIoTest, NiftiRejectsShearedSform) {
    NiftiFields f = nifti_fields({2, 2, 2}, 2, 8);
    f.sform_code = 1;
    f.srow = {1, 0.2f, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};  // j leans towards x: a gantry-tilt shear
    const fs::path path = write("shear.nii", nifti_header(f) + std::string(8, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "shear.nii", "sheared", "i and j", "78.690",
                          "resample");
}

TEST_F(VolumeIoTest, NiftiAcceptsFourDimensionsWithOneTimePoint) {
    const glm::ivec3 dims(4, 4, 4);
    NiftiFields f = nifti_fields(dims, 512, 16);
    f.dim[0] = 4;
    expect_pattern(volren::load_volume(write("t1.nii", nifti_header(f) + pattern_bytes(dims, ScalarType::uint16))),
                   dims, ScalarType::uint16);
}

TEST_F(VolumeIoTest, NiftiConvertsFloat64AndAppliesScaling) {
    const glm::ivec3 dims(3, 2, 2);
    NiftiFields f = nifti_fields(dims, 64, 64);
    std::string data;
    for (int n = 0; n < 12; ++n) {
        const double v = n * 1.5;
        data.append(reinterpret_cast<const char*>(&v), 8);
    }
    Volume volume = volren::load_volume(write("d.nii", nifti_header(f) + data));
    EXPECT_EQ(volume.type(), ScalarType::float32);
    EXPECT_EQ(volume.value(2, 1, 1), 11 * 1.5);
    f = nifti_fields(dims, 2, 8);
    f.scl_slope = 2.0f;
    f.scl_inter = -1.0f;
    volume = volren::load_volume(write("s.nii", nifti_header(f) + pattern_bytes(dims, ScalarType::uint8)));
    EXPECT_EQ(volume.type(), ScalarType::float32);
    EXPECT_EQ(volume.value(2, 1, 1), 2.0 * pattern(ScalarType::uint8, 2, 1, 1) - 1.0);
}

TEST_F(VolumeIoTest, NiftiRejectsBadSizeofHdr) {
    NiftiFields f = nifti_fields({2, 2, 2}, 2, 8);
    f.sizeof_hdr = 1000;  // neither NIfTI-1 (348) nor NIfTI-2 (540)
    const fs::path path = write("n2.nii", nifti_header(f) + std::string(8, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "n2.nii", "sizeof_hdr");
}

TEST_F(VolumeIoTest, NiftiRejectsUnsupportedDatatype) {
    const fs::path path = write("c.nii", nifti_header(nifti_fields({2, 2, 2}, 32, 64)) + std::string(64, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "c.nii", "unsupported datatype 32");
}

TEST_F(VolumeIoTest, NiftiTimeSeriesNeedsAFrame) {
    NiftiFields f = nifti_fields({2, 2, 2}, 2, 8);
    f.dim[0] = 4;
    f.dim[4] = 3;
    const fs::path path = write("ts.nii", nifti_header(f) + std::string(24, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "ts.nii", "time series of 3 frames",
                          "volume.time", "0 to 2");
    EXPECT_EQ(volren::time_frame_count(path), 3);
    LoadOptions options;
    options.time_frame = 3;
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path, options); }), "ts.nii", "volume.time = 3",
                          "out of range", "3 frames");
}

// Frame t of a 4D file is the t-th block of dims voxels after vox_offset (nifti1.h: dim[4] is the slowest index).
TEST_F(VolumeIoTest, NiftiReadsTheChosenFrame) {
    const glm::ivec3 dims(5, 4, 3);
    NiftiFields f = nifti_fields(dims, 4, 16);
    f.dim[0] = 4;
    f.dim[4] = 3;
    std::string data;
    for (int frame = 0; frame < 3; ++frame) {
        std::string block = pattern_bytes(dims, ScalarType::int16);
        // Frame t holds the pattern plus 1000 t (the pattern's int16 values stay far from overflow).
        for (std::size_t n = 0; n < block.size(); n += 2) {
            std::int16_t v;
            std::memcpy(&v, block.data() + n, 2);
            v = static_cast<std::int16_t>(v + 1000 * frame);
            std::memcpy(block.data() + n, &v, 2);
        }
        data += block;
    }
    const std::string file = nifti_header(f) + data;
    for (const fs::path& path : {write("t.nii", file), write("t.nii.gz", gzip_stored(file))}) {
        SCOPED_TRACE(path.string());
        EXPECT_EQ(volren::time_frame_count(path), 3);
        for (int frame = 0; frame < 3; ++frame) {
            LoadOptions options;
            options.time_frame = frame;
            const Volume volume = volren::load_volume(path, options);
            ASSERT_EQ(volume.dims(), dims);
            for (int k = 0; k < dims.z; ++k)
                for (int j = 0; j < dims.y; ++j)
                    for (int i = 0; i < dims.x; ++i)
                        ASSERT_EQ(volume.value(i, j, k), pattern(ScalarType::int16, i, j, k) + 1000 * frame);
        }
    }
    // The frames after the chosen one are not needed: a .nii.gz cut inside frame 2 still gives frame 1, and
    // says what is missing for frame 2.
    const std::string stream = gzip_stored(file);
    const fs::path cut = write("cut.nii.gz", stream.substr(0, stream.size() - 70));
    LoadOptions options;
    options.time_frame = 1;
    EXPECT_EQ(volren::load_volume(cut, options).value(4, 3, 2), pattern(ScalarType::int16, 4, 3, 2) + 1000);
    options.time_frame = 2;
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(cut, options); }), "cut.nii.gz", "truncated");
}

TEST_F(VolumeIoTest, AThreeDimensionalFileHasOnlyFrameZero) {
    const glm::ivec3 dims(2, 2, 2);
    const fs::path path =
        write("p.nii", nifti_header(nifti_fields(dims, 2, 8)) + pattern_bytes(dims, ScalarType::uint8));
    LoadOptions options;
    options.time_frame = 0;
    expect_pattern(volren::load_volume(path, options), dims, ScalarType::uint8);
    options.time_frame = 1;
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path, options); }), "p.nii", "volume.time = 1",
                          "1 frame (0)");
    const fs::path nrrd = dir_ / "p.nrrd";
    volren::save_nrrd(make_pattern(dims, ScalarType::uint8), nrrd);
    EXPECT_EQ(volren::time_frame_count(nrrd), 1);
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(nrrd, options); }), "p.nrrd", "volume.time = 1");
}

// A NIfTI-2 header (nifti2.h offsets: int64 dims, double pixdim/srow, int64 vox_offset 544), written big-endian
// so that the byte swapping of every wide field is exercised too.
std::string nifti2_big_endian(glm::ivec3 dims, std::int16_t datatype, std::int16_t bitpix, std::int64_t frames) {
    std::string h(544, '\0');
    const auto put = [&](std::size_t offset, auto value) {
        char raw[sizeof value];
        std::memcpy(raw, &value, sizeof value);
        std::reverse(raw, raw + sizeof value);
        std::memcpy(h.data() + offset, raw, sizeof value);
    };
    put(0, std::int32_t{540});
    std::memcpy(h.data() + 4, "n+2\0\r\n\032\n", 8);
    put(12, datatype);
    put(14, bitpix);
    const std::int64_t dim[8] = {frames > 1 ? 4 : 3, dims.x, dims.y, dims.z, frames, 1, 1, 1};
    for (int n = 0; n < 8; ++n)
        put(16 + 8 * n, dim[n]);
    const double pixdim[8] = {1, 0.5, 1.25, 2, 1, 1, 1, 1};
    for (int n = 0; n < 8; ++n)
        put(104 + 8 * n, pixdim[n]);
    put(168, std::int64_t{544});
    put(176, 2.0);              // scl_slope
    put(184, -1.0);             // scl_inter
    put(348, std::int32_t{1});  // sform_code
    const double srow[12] = {0.5, 0, 0, -3, 0, 1.25, 0, 4, 0, 0, 2, 5};
    for (int n = 0; n < 12; ++n)
        put(400 + 8 * n, srow[n]);
    return h;
}

TEST_F(VolumeIoTest, NiftiTwoLoadsBigEndianWithScalingAndFrames) {
    const glm::ivec3 dims(5, 4, 3);
    const std::string frame0 = pattern_bytes(dims, ScalarType::int16, Endian::big);
    const std::string frame1 = pattern_bytes(dims, ScalarType::uint16, Endian::big);
    const std::string file = nifti2_big_endian(dims, 4, 16, 2) + frame0 + frame1;
    for (const fs::path& path : {write("n2.nii", file), write("n2.nii.gz", gzip_stored(file))}) {
        SCOPED_TRACE(path.string());
        LoadOptions options;
        options.time_frame = 1;
        const Volume volume = volren::load_volume(path, options);
        ASSERT_EQ(volume.type(), ScalarType::float32);  // scaled
        ASSERT_EQ(volume.dims(), dims);
        // Frame 1 holds uint16 pattern bytes read as int16: values 300 v (below 32768 for these dims) unchanged.
        for (int k = 0; k < dims.z; ++k)
            for (int j = 0; j < dims.y; ++j)
                for (int i = 0; i < dims.x; ++i)
                    ASSERT_EQ(volume.value(i, j, k), 2.0 * pattern(ScalarType::uint16, i, j, k) - 1.0);
        EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 1.25, 2));
        EXPECT_EQ(volume.origin(), glm::dvec3(3, -4, 5));                      // RAS (-3, 4, 5)
        EXPECT_EQ(volume.world_position(1, 1, 1), glm::dvec3(2.5, -5.25, 7));  // RAS (-2.5, 5.25, 7)
    }
}

TEST_F(VolumeIoTest, NiftiTwoRejectsAHeaderPair) {
    std::string file = nifti2_big_endian({2, 2, 2}, 2, 8, 1) + std::string(8, 'a');
    file[5] = 'i';  // "ni2": a .hdr/.img pair
    const fs::path path = write("pair.nii", file);
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "pair.nii", "NIfTI-2", ".hdr/.img");
}

TEST_F(VolumeIoTest, NiftiRejectsZeroDimension) {
    const fs::path path = write("z.nii", nifti_header(nifti_fields({2, 0, 2}, 2, 8)));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "z.nii", "must be positive", "dim[2] = 0");
}

TEST_F(VolumeIoTest, NiftiRejectsTruncatedFile) {
    const fs::path path = write("tr.nii", nifti_header(nifti_fields({4, 4, 4}, 4, 16)) + std::string(100, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "tr.nii", "truncated", "needs 480");
}

TEST_F(VolumeIoTest, NiftiRejectsTruncatedGzipFile) {
    const std::string file = nifti_header(nifti_fields({4, 4, 4}, 4, 16)) + pattern_bytes({4, 4, 4}, ScalarType::int16);
    const std::string stream = gzip_stored(file);
    const fs::path path = write("tr.nii.gz", stream.substr(0, stream.size() - 60));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "tr.nii.gz", "truncated");
}

TEST_F(VolumeIoTest, NiftiRejectsTruncatedHeader) {
    const fs::path path = write("h.nii", std::string(100, 'a'));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "h.nii", "truncated");
}

TEST_F(VolumeIoTest, NiftiRejectsVolumeOverMemoryBudget) {
    const fs::path path = write("big.nii", nifti_header(nifti_fields({32000, 32000, 32000}, 16, 32)));
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path); }), "big.nii", "memory budget");
}

// ---------------------------------------------------------------------------------------------------------------
// DICOM series (tests/data/dicom_series, made by tests/data/make_dicom_series.sh)

TEST_F(VolumeIoTest, DicomSeriesLoadsInFileRowOrderAndIncreasingZ) {
    const Volume volume = volren::load_volume(fs::path(VOLREN_TEST_DATA_DIR) / "dicom_series");
    ASSERT_EQ(volume.dims(), glm::ivec3(6, 5, 4));
    EXPECT_EQ(volume.type(), ScalarType::uint16);
    EXPECT_EQ(volume.spacing(), glm::dvec3(0.5, 0.75, 2));
    EXPECT_EQ(volume.origin(), glm::dvec3(-5, 7.5, 10));
    // The script wrote 1000 + 100k + 10j + i with j = 0 the top row of each file and k ranked by z.
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 6; ++i)
                ASSERT_EQ(volume.value(i, j, k), 1000 + 100 * k + 10 * j + i) << i << j << k;
}

TEST_F(VolumeIoTest, DicomSeriesIgnoresOtherFilesInTheDirectory) {
    for (const auto& entry : fs::directory_iterator(fs::path(VOLREN_TEST_DATA_DIR) / "dicom_series"))
        fs::copy_file(entry.path(), dir_ / entry.path().filename());
    write("README.txt", "not a DICOM file\n");
    EXPECT_EQ(volren::load_volume(dir_).value(5, 4, 3), 1000 + 300 + 40 + 5);
}

TEST_F(VolumeIoTest, DicomRejectsMissingDirectory) {
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(dir_ / "no_such_series"); }), "no_such_series",
                          "no such file or directory");
}

TEST_F(VolumeIoTest, DicomRejectsDirectoryWithoutDicomFiles) {
    write("notes.txt", "hello\n");
    write("image.raw", std::string(300, 'x'));
    const std::string directory = dir_.string();
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(dir_); }), directory.c_str(), "no DICOM image files");
}

TEST_F(VolumeIoTest, DicomRejectsATruncatedDicomFile) {
    // The first 140 bytes of a slice: the preamble and "DICM", then the meta header cut short.
    std::ifstream slice(fs::path(VOLREN_TEST_DATA_DIR) / "dicom_series" / "s0.dcm", std::ios::binary);
    std::string start(140, '\0');
    slice.read(start.data(), 140);
    write("cut.dcm", start);
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(dir_); }), "cut.dcm", "File Meta Information");
}

TEST_F(VolumeIoTest, DicomRejectsPixelDataCutShort) {
    // GDCM itself reads a cut native Pixel Data element with the missing voxels zero; the reader's length walk
    // (every element's declared length against the bytes left, before GDCM reads) refuses it first.
    for (const auto& entry : fs::directory_iterator(fs::path(VOLREN_TEST_DATA_DIR) / "dicom_series"))
        fs::copy_file(entry.path(), dir_ / entry.path().filename());
    fs::resize_file(dir_ / "s2.dcm", fs::file_size(dir_ / "s2.dcm") - 2);
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(dir_); }), "s2.dcm", "(7FE0,0010)",
                          "declares 60 bytes, more than the 58 left", "truncated");
}

TEST_F(VolumeIoTest, DicomSeriesOptionNeedsADirectory) {
    LoadOptions options;
    options.dicom_series = "1.2.3";
    const fs::path path = write("volume.nrrd", "NRRD0004\n");
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(path, options); }), "volume.nrrd", "\"series\": 1.2.3",
                          "not one");
}

TEST_F(VolumeIoTest, DicomRejectsSeriesOverMemoryBudget) {
    LoadOptions options;
    options.max_memory_bytes = 100;
    const fs::path series = fs::path(VOLREN_TEST_DATA_DIR) / "dicom_series";
    EXPECT_ERROR_MENTIONS(error_of([&] { volren::load_volume(series, options); }), "dicom_series", "memory budget");
}

}  // namespace
