#pragma once
// What every fuzz target does with one input, shared by the libFuzzer targets in this folder (built with clang
// by build_and_run.sh) and by tests/core/fuzz_regression_test.cpp (built with the main build), so a crashing
// input found by the fuzzer replays through exactly the same code in the ordinary test suite.
//
// The contract under test (include/volren/core/error.h, docs/formats.md): bad input throws volren::Error and
// nothing else. run() lets volren::Error through as the expected outcome (it returns false); anything else
// (another exception, a crash, a sanitizer report) escapes and is a bug.
//
// Loaders read files, so each input is written to a per-process scratch directory (under /dev/shm when it
// exists) with the extension that selects the loader. The memory budget is small (64 MiB) so that a header
// asking for a huge volume is refused by the budget check instead of allocating.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <variant>
#include <vector>

#include <unistd.h>

#include <volren/core/camera.h>
#include <volren/core/error.h>
#include <volren/core/generators.h>
#include <volren/core/scene.h>
#include <volren/core/scene_file.h>
#include <volren/core/volume.h>
#include <volren/core/volume_io.h>

namespace volren_fuzz {

enum class Target { raw, nrrd, metaimage, nifti, scene, vti, dicom };

inline constexpr std::uint64_t memory_budget = std::uint64_t{64} << 20;

inline volren::LoadOptions load_options() {
    volren::LoadOptions options;
    options.max_memory_bytes = memory_budget;
    return options;
}

/// A directory of this process's own, removed when the process exits normally.
class ScratchDirectory {
public:
    ScratchDirectory() {
        std::error_code error;
        const std::filesystem::path shm("/dev/shm");
        const std::filesystem::path base =
            std::filesystem::is_directory(shm, error) ? shm : std::filesystem::temp_directory_path();
        path_ = base / ("volren-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(path_, error);
    }
    ~ScratchDirectory() {
        std::error_code error;
        std::filesystem::remove_all(path_, error);
    }
    ScratchDirectory(const ScratchDirectory&) = delete;
    ScratchDirectory& operator=(const ScratchDirectory&) = delete;
    const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

inline const std::filesystem::path& scratch() {
    static const ScratchDirectory directory;
    return directory.path();
}

inline std::filesystem::path write_file(const std::string& name, std::span<const std::uint8_t> bytes) {
    const std::filesystem::path path = scratch() / name;
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    return path;
}

// Touches every voxel, so a volume whose storage does not match its dims shows up under ASan.
inline void use(const volren::Volume& volume) {
    const volren::VolumeStatistics statistics = volume.statistics();
    (void)statistics;
    const glm::ivec3 d = volume.dims();
    (void)volume.value(d.x - 1, d.y - 1, d.z - 1);
}

/// Raw: the first 16 bytes describe the layout, the rest is the file.
///   0..5   dims, three little-endian int16 (zero and negative on purpose)
///   6      type: uint8, uint16, int16, float32 (value % 4)
///   7      bit 0: big-endian; bit 1: the offset's high 32 bits are all ones (an offset past any file)
///   8..11  header offset, little-endian uint32
///   12..15 spacing of every axis, a little-endian float32 (NaN, zero and negative on purpose)
inline constexpr std::size_t raw_layout_bytes = 16;

inline volren::RawVolumeDescription raw_description(std::span<const std::uint8_t> layout) {
    const auto u16 = [&](std::size_t at) {
        return static_cast<std::uint16_t>(layout[at] | (static_cast<unsigned>(layout[at + 1]) << 8));
    };
    volren::RawVolumeDescription description;
    for (int axis = 0; axis < 3; ++axis)
        description.dims[axis] = static_cast<std::int16_t>(u16(2 * static_cast<std::size_t>(axis)));
    constexpr volren::ScalarType types[] = {volren::ScalarType::uint8, volren::ScalarType::uint16,
                                            volren::ScalarType::int16, volren::ScalarType::float32};
    description.type = types[layout[6] % 4];
    description.endian = (layout[7] & 1) ? volren::Endian::big : volren::Endian::little;
    description.offset = static_cast<std::uint64_t>(u16(8)) | (static_cast<std::uint64_t>(u16(10)) << 16);
    if (layout[7] & 2) description.offset |= std::uint64_t{0xffffffff} << 32;
    std::uint32_t bits = static_cast<std::uint32_t>(u16(12)) | (static_cast<std::uint32_t>(u16(14)) << 16);
    float spacing = 0.0f;
    std::memcpy(&spacing, &bits, sizeof spacing);
    description.spacing = glm::dvec3(static_cast<double>(spacing));
    return description;
}

inline void run_raw(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < raw_layout_bytes) return;
    volren::RawVolumeDescription description = raw_description(bytes.first(raw_layout_bytes));
    description.path = write_file("input.raw", bytes.subspan(raw_layout_bytes));
    use(volren::load_raw(description, load_options()));
}

// NRRD and MetaImage: the input is written as the attached file and, byte for byte, as data.raw beside it, so a
// header that names "data file: data.raw" (NRRD) or "ElementDataFile = data.raw" (MetaImage) reads its detached
// data from the same bytes (its byte skip / HeaderSize picking the offset).
inline void run_nrrd(std::span<const std::uint8_t> bytes) {
    write_file("data.raw", bytes);
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    // .nhdr for a detached header (same reader, the other name it is dispatched under).
    const bool detached = text.find("data file") != std::string_view::npos;
    use(volren::load_volume(write_file(detached ? "input.nhdr" : "input.nrrd", bytes), load_options()));
}

inline void run_metaimage(std::span<const std::uint8_t> bytes) {
    write_file("data.raw", bytes);
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    const bool detached = text.find("data.raw") != std::string_view::npos;
    use(volren::load_volume(write_file(detached ? "input.mhd" : "input.mha", bytes), load_options()));
}

// NIfTI: a gzip stream (magic 1f 8b) is written as .nii.gz, anything else as .nii.
inline void run_nifti(std::span<const std::uint8_t> bytes) {
    const bool gzip = bytes.size() >= 2 && bytes[0] == 0x1f && bytes[1] == 0x8b;
    use(volren::load_volume(write_file(gzip ? "input.nii.gz" : "input.nii", bytes), load_options()));
}

// VTI: the input is the .vti file (the pre-read check, then VTK's XML reader behind it).
inline void run_vti(std::span<const std::uint8_t> bytes) {
    use(volren::load_volume(write_file("input.vti", bytes), load_options()));
}

/// DICOM: a folder of one to three files cut from the input, read as a series (GDCM behind it).
///   0       the file count, 1 + value % 3
///   then    for each file but the last, its length as a little-endian uint32 (cut to what is left), then its
///           bytes; the last file is the rest
/// A fixed folder, emptied before each input, so no file of an earlier input stays in the series.
inline constexpr std::size_t dicom_max_files = 3;

inline void run_dicom(std::span<const std::uint8_t> bytes) {
    if (bytes.empty()) return;
    const std::size_t count = 1 + bytes[0] % dicom_max_files;
    const std::filesystem::path folder = scratch() / "series";
    std::error_code error;
    std::filesystem::remove_all(folder, error);
    std::filesystem::create_directories(folder, error);
    std::span<const std::uint8_t> rest = bytes.subspan(1);
    for (std::size_t n = 0; n < count; ++n) {
        std::size_t length = rest.size();
        if (n + 1 < count) {
            if (rest.size() < 4) break;
            length = std::min<std::size_t>(rest.size() - 4, static_cast<std::size_t>(rest[0]) |
                                                                (static_cast<std::size_t>(rest[1]) << 8) |
                                                                (static_cast<std::size_t>(rest[2]) << 16) |
                                                                (static_cast<std::size_t>(rest[3]) << 24));
            rest = rest.subspan(4);
        }
        write_file("series/IM" + std::to_string(n), rest.first(length));
        rest = rest.subspan(length);
    }
    use(volren::load_volume(folder, load_options()));
}

/// Scene: leading lines "--set key.path=value" are overrides (as `volren render --set` passes them), the rest
/// is the scene JSON, parsed as if read from a fixed path. A generated volume of at most 4096 voxels is then
/// generated and the camera resolved and turned into rays (files are never loaded: the paths are the fuzzer's).
inline void run_scene(std::span<const std::uint8_t> bytes) {
    std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    std::vector<std::string> overrides;
    constexpr std::string_view set = "--set ";
    while (text.starts_with(set) && overrides.size() < 8) {
        const std::size_t end = text.find('\n');
        overrides.emplace_back(
            text.substr(set.size(), end == std::string_view::npos ? std::string_view::npos : end - set.size()));
        text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    }
    volren::Scene scene = volren::parse_scene(text, "fuzz/scene.json", overrides);
    for (double value : {-1e30, -1.0, 0.0, 0.5, 1.0, 100.0, 1e30})
        (void)scene.transfer_function.evaluate(value);
    if (const auto* generated = std::get_if<volren::VolumeFromGenerator>(&scene.volume_source)) {
        const glm::ivec3 d = generated->options.dims;
        if (d != glm::ivec3(0) &&
            static_cast<std::uint64_t>(d.x) * static_cast<std::uint64_t>(d.y) * static_cast<std::uint64_t>(d.z) <=
                4096) {
            volren::LoadOptions options;
            options.max_memory_bytes = 1 << 20;
            scene.volume =
                std::make_shared<const volren::Volume>(volren::load_scene_volume(scene.volume_source, options));
            use(*scene.volume);
        }
    }
    if (scene.volume || std::holds_alternative<volren::Camera>(scene.camera)) {
        const volren::Camera camera = volren::resolve_camera(scene);
        const volren::CameraRays rays(camera, scene.image.width, scene.image.height);
        (void)rays.pixel_ray(0, 0);
        (void)rays.pixel_ray(scene.image.width - 1, scene.image.height - 1);
    }
}

/// Runs one input through a target; throws what the library throws.
inline void run_target(Target target, std::span<const std::uint8_t> bytes) {
    switch (target) {
    case Target::raw: run_raw(bytes); break;
    case Target::nrrd: run_nrrd(bytes); break;
    case Target::metaimage: run_metaimage(bytes); break;
    case Target::nifti: run_nifti(bytes); break;
    case Target::scene: run_scene(bytes); break;
    case Target::vti: run_vti(bytes); break;
    case Target::dicom: run_dicom(bytes); break;
    }
}

/// Runs one input through a target. True: it loaded (or parsed); false: volren::Error, the expected outcome
/// for bad input. Any other exception propagates: that is a bug.
inline bool run(Target target, std::span<const std::uint8_t> bytes) {
    try {
        run_target(target, bytes);
        return true;
    } catch (const volren::Error& error) {
        // The contract's other half: the error is one non-empty line. A fuzzer counts anything else as a crash.
        const std::string_view message = error.what();
        if (message.empty() || message.find_first_of("\r\n") != std::string_view::npos) {
            std::fprintf(stderr, "volren_fuzz: the error is not one line: %s\n", error.what());
            std::abort();
        }
        return false;
    }
}

inline std::optional<Target> target_from_name(std::string_view name) {
    if (name == "raw") return Target::raw;
    if (name == "nrrd") return Target::nrrd;
    if (name == "metaimage") return Target::metaimage;
    if (name == "nifti") return Target::nifti;
    if (name == "scene") return Target::scene;
    if (name == "vti") return Target::vti;
    if (name == "dicom") return Target::dicom;
    return std::nullopt;
}

}  // namespace volren_fuzz
