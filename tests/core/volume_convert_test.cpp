// volren convert and streamed generation (issue 17): each output is compared with an independent reading of the
// input (load_volume of the input itself) voxel for voxel, with the conversion held to a buffer far below the
// volume, and the method each input takes is the one the header promises (streamed, inflated, loaded whole).

#include <volren/core/volume_convert.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <volren/core/error.h>
#include <volren/core/generators.h>
#include <volren/core/volume_io.h>
#include <volren/core/voxel_file.h>

namespace fs = std::filesystem;
using namespace volren;

namespace {

fs::path scratch() {
    const fs::path directory = fs::temp_directory_path() / ("volren_convert_" + std::to_string(::getpid()));
    fs::create_directories(directory);
    return directory;
}

void expect_same_volume(const Volume& a, const Volume& b) {
    ASSERT_EQ(a.dims(), b.dims());
    ASSERT_EQ(a.type(), b.type());
    EXPECT_EQ(a.spacing(), b.spacing());
    EXPECT_EQ(a.origin(), b.origin());
    EXPECT_EQ(a.direction(), b.direction());
    EXPECT_EQ(std::memcmp(a.bytes().data(), b.bytes().data(), a.size_bytes()), 0);
}

// A gzip NRRD of the volume's little-endian voxels (zlib's gzip wrapper: windowBits 15 + 16).
void write_gzip_nrrd(const Volume& volume, const fs::path& path) {
    const fs::path plain = path.string() + ".plain.nrrd";
    save_nrrd(volume, plain);
    std::ifstream in(plain, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    const std::size_t data = text.find("\n\n") + 2;
    std::string header = text.substr(0, data);
    header.replace(header.find("encoding: raw"), 13, "encoding: gzip");
    z_stream stream{};
    ASSERT_EQ(deflateInit2(&stream, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::vector<unsigned char> out(compressBound(static_cast<uLong>(text.size())) + 64);
    stream.next_in = reinterpret_cast<Bytef*>(text.data() + data);
    stream.avail_in = static_cast<uInt>(text.size() - data);
    stream.next_out = out.data();
    stream.avail_out = static_cast<uInt>(out.size());
    ASSERT_EQ(deflate(&stream, Z_FINISH), Z_STREAM_END);
    out.resize(stream.total_out);
    deflateEnd(&stream);
    std::ofstream file(path, std::ios::binary);
    file << header;
    file.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
}

}  // namespace

TEST(VolumeConvert, UncompressedFilesStreamInPlaceWithinTheBudget) {
    const fs::path directory = scratch();
    GeneratorOptions generator;
    generator.dims = {64, 64, 40};  // 320 KiB of uint16, slices of 8 KiB
    generator.type = ScalarType::uint16;
    generator.spacing = {0.5, 0.75, 1.5};
    const Volume volume = generate("engine_like", generator);
    save_nrrd(volume, directory / "in.nrrd");
    LoadOptions options;
    options.max_memory_bytes = 160u << 10;  // half of it for the slab: 10 slices, 4 slabs
    const ConversionReport report = convert_to_nrrd(directory / "in.nrrd", directory / "out.nrrd", options);
    EXPECT_EQ(report.method, "streamed in place");
    EXPECT_EQ(report.buffer_bytes, 10u * 8192u);
    expect_same_volume(load_volume(directory / "out.nrrd"), volume);
    fs::remove_all(directory);
}

TEST(VolumeConvert, GzipNrrdInflatesAsAStreamInWindowsSmallerThanTheVolume) {
    const fs::path directory = scratch();
    GeneratorOptions options;
    options.dims = {128, 128, 24};  // 768 KiB of uint16: 12 windows of 64 KiB
    options.type = ScalarType::uint16;
    const Volume volume = generate("engine_like", options);
    write_gzip_nrrd(volume, directory / "in.nrrd");
    LoadOptions budget;
    budget.max_memory_bytes = 128u << 10;
    const ConversionReport report = convert_to_nrrd(directory / "in.nrrd", directory / "out.nrrd", budget);
    EXPECT_EQ(report.method, "inflated as a stream");
    EXPECT_EQ(report.buffer_bytes, 64u << 10);  // half the budget
    expect_same_volume(load_volume(directory / "out.nrrd"), load_volume(directory / "in.nrrd"));
    expect_same_volume(load_volume(directory / "out.nrrd"), volume);
    fs::remove_all(directory);
}

TEST(VolumeConvert, OtherFormatsAreLoadedWholeWithinTheBudgetOrRefused) {
    const fs::path directory = scratch();
    const fs::path head = fs::path(VOLREN_SOURCE_DIR) / "datasets" / "mni152_t1_1mm.nii.gz";
    const ConversionReport report = convert_to_nrrd(head, directory / "head.nrrd");
    EXPECT_EQ(report.method, "loaded whole");
    expect_same_volume(load_volume(directory / "head.nrrd"), load_volume(head));
    LoadOptions small;
    small.max_memory_bytes = 1u << 20;
    try {
        convert_to_nrrd(head, directory / "head2.nrrd", small);
        ADD_FAILURE() << "a 8.3 MiB NIfTI converted within 1 MiB";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("more than the memory budget of 1.0 MiB"), std::string::npos)
            << error.what();
    }
    EXPECT_THROW(convert_to_nrrd(head, directory / "head.png"), Error);
    fs::remove_all(directory);
}

TEST(VolumeConvert, GeneratedSlabsEqualTheWholeGeneratedVolume) {
    const fs::path directory = scratch();
    for (const char* name : {"engine_like", "marschner_lobb", "ramp"}) {
        GeneratorOptions options;
        options.dims = {33, 17, 29};
        options.type = ScalarType::float32;
        options.axis = 2;
        // One slice of 33x17 floats (2.2 KiB) per slab: 29 slabs.
        const GeneratedFile written = generate_to_nrrd(name, options, directory / "slabs.nrrd", 3000);
        EXPECT_EQ(written.buffer_bytes, 33u * 17u * 4u);
        EXPECT_EQ(written.dims, options.dims);
        expect_same_volume(load_volume(directory / "slabs.nrrd"), generate(name, options));
    }
    fs::remove_all(directory);
}
