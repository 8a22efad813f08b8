// Replays the fuzzers' inputs through the main (gcc) build: every file in tests/fuzz/regressions/TARGET/ (inputs
// that once crashed a loader or the scene parser) and tests/fuzz/corpus/TARGET/ (the seeds, valid_* and broken_*)
// goes through exactly the code the libFuzzer target runs (tests/fuzz/fuzz_driver.h). Passing means no crash, no
// exception other than volren::Error, and an error message of one line; the seeds must also load (valid_*) or be
// refused (broken_*).

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/resource.h>

#include "../fuzz/fuzz_driver.h"

namespace fs = std::filesystem;

namespace {

const fs::path fuzz_dir = fs::path(VOLREN_SOURCE_DIR) / "tests" / "fuzz";

std::vector<fs::path> files_in(const fs::path& directory) {
    std::vector<fs::path> files;
    std::error_code error;
    if (!fs::is_directory(directory, error)) return files;
    for (const auto& entry : fs::directory_iterator(directory))
        if (entry.is_regular_file()) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

std::vector<std::uint8_t> read_bytes(const fs::path& path) {
    std::ifstream file(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

enum class Expect { anything, loads, refused };

// Runs every file of a folder; returns how many there were.
std::size_t replay(const std::string& target_name, const fs::path& directory, bool seeds) {
    const auto target = volren_fuzz::target_from_name(target_name);
    EXPECT_TRUE(target.has_value()) << target_name;
    if (!target) return 0;
    const auto files = files_in(directory);
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.string());
        const std::string name = file.filename().string();
        Expect expect = Expect::anything;
        if (seeds && name.starts_with("valid_")) expect = Expect::loads;
        if (seeds && name.starts_with("broken_")) expect = Expect::refused;
        bool loaded = false;
        std::string message;
        // volren::Error is the expected outcome; anything else escaping is the bug this test guards against.
        EXPECT_NO_THROW({
            try {
                volren_fuzz::run_target(*target, read_bytes(file));
                loaded = true;
            } catch (const volren::Error& error) {
                message = error.what();
            }
        });
        // The contract's other half: the error is one non-empty line.
        if (!loaded) {
            EXPECT_FALSE(message.empty());
            EXPECT_EQ(message.find_first_of("\r\n"), std::string::npos) << "not one line: " << message;
        }
        if (expect == Expect::loads) {
            EXPECT_TRUE(loaded) << "a valid seed was refused";
        } else if (expect == Expect::refused) {
            EXPECT_FALSE(loaded) << "a broken seed was accepted";
        }
    }
    return files.size();
}

class FuzzInputs : public testing::TestWithParam<std::string> {};

TEST_P(FuzzInputs, RegressionsNeverCrash) {
    // A target may have no regressions yet (nothing crashed it); the folder is then absent or empty.
    replay(GetParam(), fuzz_dir / "regressions" / GetParam(), false);
}

TEST_P(FuzzInputs, SeedsLoadOrAreRefusedCleanly) {
    EXPECT_GT(replay(GetParam(), fuzz_dir / "corpus" / GetParam(), true), 0u) << "no seed corpus";
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzInputs,
                         testing::Values("raw", "nrrd", "metaimage", "nifti", "scene", "vti", "dicom"),
                         [](const testing::TestParamInfo<std::string>& info) { return info.param; });

// The regressions found so far, each pinned to the one-line error it must now give.
std::string error_of(const std::string& target_name, const fs::path& file) {
    try {
        volren_fuzz::run_target(*volren_fuzz::target_from_name(target_name), read_bytes(file));
    } catch (const volren::Error& error) {
        return error.what();
    }
    return "(no error)";
}

TEST(FuzzRegressions, NiftiHugeVoxOffsetIsRefused) {
    // vox_offset 1.09e29 was converted to uint64 (undefined behaviour, UBSan float-cast-overflow).
    EXPECT_NE(error_of("nifti", fuzz_dir / "regressions/nifti/vox_offset_1e29_float_cast_overflow.nii")
                  .find("bad vox_offset"),
              std::string::npos);
}

TEST(FuzzRegressions, VtiCompressionHeaderBlockCountIsRefusedBeforeVtkAllocates) {
    // A 1.3 KiB file whose compressed array header claims 3.1e9 blocks made vtkXMLDataParser allocate 12 GB
    // (found by fuzz_vti); the block list must fit in the file, checked before VTK reads. The found file's header
    // also holds stray bytes, refused first since 2026-12-18; the same file with its header made valid base64
    // ("u7u7u7u7": 0xbbbbbbbb blocks) still reaches the block-count check.
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/compression_header_block_count_oom.vti")
                  .find("a compressed DataArray's header holds a byte that is not base64"),
              std::string::npos);
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/compression_header_block_count_valid_base64.vti")
                  .find("header claims 3149642683 blocks"),
              std::string::npos);
}

TEST(FuzzRegressions, VtiCompressionHeaderThatIsNotBase64IsRefused) {
    // A 1.2 KiB file whose appended base64 header holds one stray byte (0xef) made vtkXMLDataParser allocate 14 GB
    // (found by fuzz_vti on 2026-12-18, 38,077 executions in): the check decoded up to the stray byte and let VTK
    // read a count of its own making. Such a header is refused now.
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/compression_header_not_base64_oom.vti")
                  .find("a compressed DataArray's header holds a byte that is not base64"),
              std::string::npos);
}

TEST(FuzzRegressions, VtiPieceOutsideTheWholeExtentIsRefusedBeforeVtkReads) {
    // A <Piece Extent> starting at x = 0 in a WholeExtent of x 4 .. 6 made VTK 9.1's XML reader fail on the piece
    // and leak the arrays it had made for it (found by fuzz_vti, LeakSanitizer; the same file with the piece
    // inside the whole extent reads without a leak). The message must name the bound and the whole extent.
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/piece_extent_outside_whole_extent_leak.vti")
                  .find("a <Piece Extent> bound 0 on x lies outside the WholeExtent's 4 .. 6"),
              std::string::npos);
}

TEST(FuzzRegressions, VtiPieceThatDoesNotCoverTheWholeExtentIsRefusedBeforeVtkReads) {
    // One <Piece Extent="5 6 ..."> in a WholeExtent of x 0 .. 6: VTK 9.1 reads the piece, leaves the rest of the
    // output unread and leaks the arrays it had made (found by fuzz_vti, LeakSanitizer, 27,901 executions into the
    // run after the fix above). The pieces must cover the whole extent.
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/piece_not_covering_whole_extent_leak.vti")
                  .find("the <Piece Extent>s (1) do not cover the WholeExtent 0 6 0 5 0 4"),
              std::string::npos);
}

TEST(FuzzRegressions, VtiPieceTextInsideTheAppendedDataIsNotAPiece) {
    // The piece check read a `<Piece Extent="0 6 ...">` that the fuzzer had copied into the base64 appended data as
    // a second piece, covering the whole extent, so the real piece (x 1 .. 6) passed and VTK leaked (found by
    // fuzz_vti, 46,171 executions into its fourth run). Only the XML before <AppendedData> holds pieces.
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/piece_extent_text_in_appended_data_leak.vti")
                  .find("the <Piece Extent>s (1) do not cover the WholeExtent 0 6 0 5 0 4"),
              std::string::npos);
}

TEST(FuzzRegressions, VtiCompressedBlockSizesBeyondTheArrayAreRefused) {
    // An appended array's compression header with "DataArray" spliced into it (still valid base64): its sizes
    // decode to a block inflating to 50 MB and a compressed block of 2.9 GB for an array of 420 bytes, which VTK
    // allocated before reading (found by fuzz_vti, 2,017 executions into its third run). The sizes are checked
    // against the array's own bytes and the file's.
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/compressed_block_size_oom.vti")
                  .find("a compressed point-data array's header claims 1 block(s) inflating to 50332068 bytes, not "
                        "its 420 bytes of data"),
              std::string::npos);
}

TEST(FuzzRegressions, VtiOneBlockHeaderIsCheckedThroughItsBase64Padding) {
    // A valid VTK-written file (the seed valid_aligned.vti) with its array's one-block header changed to say the
    // block inflates to 8 MB. VTK base64-encodes such a 16-byte header on its own, ending in "==": the check once
    // stopped at the padding with 15 bytes and passed the header unchecked (found in review, not by the fuzzer).
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/one_block_header_inflating_beyond_the_array.vti")
                  .find("a compressed point-data array's header claims 1 block(s) inflating to 8388607 bytes, not "
                        "its 420 bytes of data"),
              std::string::npos);
}

TEST(FuzzRegressions, VtiCompressedArrayWithTooFewBlocksIsRefusedBeforeVtkReads) {
    // One changed byte made a point-data array's header claim 0 blocks for its 420 bytes: VTK 9.1 then read a
    // block list that is not there and crashed on a null pointer (SIGSEGV in vtkXMLDataParser::ReadBlock; found by
    // fuzz_vti, 386,364 executions into its fifth run). A point-data array's blocks must inflate to exactly its
    // bytes.
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/zero_blocks_segv.vti")
                  .find("a compressed point-data array's header claims 0 block(s) inflating to 0 bytes, not its 420 "
                        "bytes of data"),
              std::string::npos);
}

TEST(FuzzRegressions, VtiBase64HeaderCutShortByItsPaddingIsRefused) {
    // An appended array's offset landing on "=" (the previous array's padding): the check decoded nothing and left
    // the header to VTK, which decoded past the padding and asked for 10.6 GB (found by fuzz_vti, 230,708
    // executions into its sixth run; volren info peaked at 10.5 GB). A base64 header cut short is refused.
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/appended_header_starting_with_padding_oom.vti")
                  .find("a compressed DataArray's header is cut short (0 of at least 12 bytes before its base64 ends)"),
              std::string::npos);
}

TEST(FuzzRegressions, VtiWholeExtentBeyondAnIntIsRefused) {
    // A WholeExtent of 31 digits made std::stoll throw std::out_of_range, which escaped the reader as something
    // other than volren::Error (found by fuzz_vti; the CLI printed "volren: error: stoll", naming no file).
    EXPECT_NE(error_of("vti", fuzz_dir / "regressions/vti/whole_extent_beyond_long_long.vti")
                  .find("outside the range of an int"),
              std::string::npos);
}

TEST(FuzzRegressions, DicomElementLengthBeyondTheFileIsRefusedBeforeGdcmAllocates) {
    // Two ~1 KiB files whose elements declare more bytes than the file holds made GDCM allocate 2.4 GB (found by
    // fuzz_dicom); every declared length is now checked against the bytes left before GDCM reads.
    // Since the VR check (fix 10 in docs/robustness.md) the same element is refused one step earlier, for its
    // corrupt VR ('D?' read as a short-form VR gave the 36751-byte length this test first pinned).
    EXPECT_NE(error_of("dicom", fuzz_dir / "regressions/dicom/element_length_beyond_file_oom.bin")
                  .find("data element (0028,1053) at byte 814 has VR 'D?'"),
              std::string::npos);
}

TEST(FuzzRegressions, DicomWithoutAPreambleIsWalkedInTheEncodingGdcmReadsItIn) {
    // A 21-byte file without preamble or meta group, which GDCM reads as explicit VR big endian (its first tag has
    // parts above 0xff and a known VR, "OB"), declared a 2.3 GB element, and GDCM allocated it before reading (found
    // by fuzz_dicom). The walk now follows GDCM's choice for such files and passes the file over before GDCM sees
    // it. The message alone was the same before (the folder holds no readable image), so the test measures the
    // process's peak memory: this test runs in its own process (gtest_discover_tests), and the load may raise the
    // peak by far less than the 2.3 GB GDCM took (the threshold leaves 10x the ~50 MB a DICOM read costs here).
    rusage before{};
    getrusage(RUSAGE_SELF, &before);
    EXPECT_NE(error_of("dicom", fuzz_dir / "regressions/dicom/no_preamble_big_endian_element_oom.bin")
                  .find("no DICOM image files"),
              std::string::npos);
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 500L * 1024) << "peak resident kB grew by this much";
}

TEST(FuzzRegressions, DicomElementWithAnInvalidVrIsRefusedBeforeGdcmsFallbackReadings) {
    // A fuzzed pair of files, one with "@N" for PN's VR: GDCM fell back to other readings of the element and
    // allocated 1.8 GB while reading (found by fuzz_dicom within seconds of the previous fix).
    rusage before{};
    getrusage(RUSAGE_SELF, &before);
    EXPECT_NE(error_of("dicom", fuzz_dir / "regressions/dicom/invalid_vr_fallback_oom.bin")
                  .find("has VR '@N', which is not a DICOM VR"),
              std::string::npos);
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 500L * 1024) << "peak resident kB grew by this much";
}

TEST(FuzzRegressions, DicomUndefinedLengthGdcmWouldAssertOnIsRefused) {
    // An element (E07F,0010) with VR OB and an undefined length: GDCM asserts that only UN may be so (its
    // assertions are kept in Debian's build, so the process aborted; found by fuzz_dicom in a 300 s run).
    EXPECT_NE(error_of("dicom", fuzz_dir / "regressions/dicom/undefined_length_on_ob_gdcm_assert.bin")
                  .find("has an undefined length, which VR OB cannot have"),
              std::string::npos);
}

TEST(FuzzRegressions, DicomUnknownPhotometricInterpretationIsRefused) {
    // "MON\x??\x??\x??\x??OME2 ": GDCM asserts on a Photometric Interpretation it does not know, which aborted the
    // process (found by fuzz_dicom in a 240 s run).
    EXPECT_NE(error_of("dicom", fuzz_dir / "regressions/dicom/unknown_photometric_gdcm_assert.bin")
                  .find("Photometric Interpretation 'MON????OME2 ' is not one DICOM defines"),
              std::string::npos);
}

// What Debian's GDCM (3.0.21, assertions kept) asserted on, so that the process aborted, in a 1238 s fuzz_dicom run
// (200,887 executions, 440 crashing inputs in 14 assertion sites): each input now ends in a clean one-line error
// before GDCM reads it, or (a file without a preamble that is not readable) is passed over like any file that is not
// a DICOM image. The expected text is the reader's message for the file at fault.
struct GdcmAssertCase {
    const char* file;
    const char* expected;
};

class DicomGdcmAssertions : public testing::TestWithParam<GdcmAssertCase> {};

TEST_P(DicomGdcmAssertions, EndInAnErrorBeforeGdcmReads) {
    const std::string error = error_of("dicom", fuzz_dir / "regressions/dicom" / GetParam().file);
    EXPECT_NE(error.find(GetParam().expected), std::string::npos) << error;
}

INSTANTIATE_TEST_SUITE_P(
    FuzzRegressions, DicomGdcmAssertions,
    testing::Values(
        // File Meta Information (gdcmFileMetaInformation.cxx: Read{Explicit,Implicit}DataElement).
        GdcmAssertCase{"meta_group_sequence_gdcm_assert.bin", "has a sequence (SQ)"},
        GdcmAssertCase{"meta_group_undefined_length_gdcm_assert.bin", "has an element of undefined length"},
        GdcmAssertCase{"meta_group_value_past_end_gdcm_assert.bin", "cut inside its File Meta Information"},
        // Files without a preamble that GDCM reads as a meta group: not readable, passed over.
        GdcmAssertCase{"meta_group_no_preamble_tag_cut_gdcm_assert.bin", "no DICOM image files"},
        GdcmAssertCase{"meta_group_implicit_tag_cut_gdcm_assert.bin", "no DICOM image files"},
        GdcmAssertCase{"meta_group_implicit_length_cut_gdcm_assert.bin", "no DICOM image files"},
        GdcmAssertCase{"meta_group_implicit_value_past_end_gdcm_assert.bin", "no DICOM image files"},
        // SV has a 4-byte length (PS3.5 Table 7.1-1): read as 2 bytes, the walk missed the 2.6 MB GDCM read (now
        // refused a step earlier: Samples per Pixel must be US, gdcm::Attribute asserts so).
        GdcmAssertCase{"sv_long_length_read_short_gdcm_assert.bin", "has VR SV, but DICOM defines it as US"},
        // gdcmPixelFormat.h: SetSamplesPerPixel asserts 1, 3 or 4.
        GdcmAssertCase{"samples_per_pixel_33_gdcm_assert.bin", "Samples per Pixel is 33"},
        GdcmAssertCase{"samples_per_pixel_0_gdcm_assert.bin", "Samples per Pixel is 0"},
        // *DataElement::ReadPreValue: a complete tag whose VR or length the file's end cuts off.
        GdcmAssertCase{"header_cut_after_tag_gdcm_assert.bin", "ends inside the header of data element (3300,0000)"},
        GdcmAssertCase{"header_cut_after_tag_2_gdcm_assert.bin", "ends inside the header of data element (008C,008F)"},
        GdcmAssertCase{"implicit_length_cut_gdcm_assert.bin", "ends inside the header of data element (0000,0055)"},
        // Not an assertion but an out-of-memory of the same run (2.97 GB peak): a preamble, then no group 0002;
        // GDCM reads such a file in ReadCompat's encoding (big endian for this first tag), which the walk did not
        // follow after a preamble, only without one.
        GdcmAssertCase{"preamble_then_compat_big_endian_oom.bin", "declares 2852126720 bytes"},
        // A second 900 s run after these fixes (2,100 executions/s): gdcm::Attribute asserts that an element's VR
        // is compatible with the dictionary's (36 inputs); two more out-of-memory inputs, 4.4 and 1.9 GB.
        GdcmAssertCase{"attribute_vr_incompatible_gdcm_assert.bin",
                       "(0028,0103) at byte 686 has VR UL, but DICOM defines it as US"},
        GdcmAssertCase{"delimiter_length_oom.bin", "(FFFE,E0DD) at byte 984 declares 4278190080 bytes"},
        GdcmAssertCase{"fragment_tag_not_item_oom.bin", "(FFFE,6000) at byte 852 is in group FFFE but not an item"},
        // And two crashes in GDCM's RLE decoder (SIGFPE: it divides by the segment count; SIGSEGV).
        GdcmAssertCase{"rle_zero_segments_sigfpe.bin", "RLE fragment at byte 852 has 0 segments, not 1 to 15"},
        GdcmAssertCase{"rle_segment_count_sigsegv.bin", "RLE fragment at byte 854 has 21250 segments"},
        // A deflated data set (PS3.5 A.5) with corrupt elements: GDCM inflated it and allocated 2.2 GB; the walk now
        // inflates it too and walks what it holds.
        GdcmAssertCase{"deflated_data_set_corrupt_oom.bin", "has VR 'xx', which is not a DICOM VR"},
        // A third run (with the fixes above): GDCM's stream left failed by a file too short for an element, by a
        // cut tag after the last element, or by an item that runs past its sequence, then asserted on.
        GdcmAssertCase{"four_byte_file_gdcm_assert.bin", "no DICOM image files"},
        GdcmAssertCase{"meta_group_then_five_bytes_gdcm_assert.bin", "no DICOM image files"},
        // A stray byte after the last element is no problem for GDCM (what looked like one was an empty
        // functional-group sequence, below): a valid file with one still loads.
        GdcmAssertCase{"valid_with_a_stray_trailing_byte.bin", "(no error)"},
        GdcmAssertCase{"item_past_sequence_end_gdcm_assert.bin", "past the end of the sequence or item holding it"},
        GdcmAssertCase{"element_past_item_end_gdcm_assert.bin", "past the end of the sequence or item holding it"},
        // Run 4: a file that begins with (0000,0000) of length 4 and then an element ReadCompat does not read as
        // implicit little endian (gdcmFileMetaInformation.cxx:694 asserts that it does); without a preamble it is
        // passed over.
        GdcmAssertCase{"command_group_length_first_gdcm_assert.bin", "no DICOM image files"},
        // Run 4: (0028,9145) of length 0 in the shared functional groups; GDCM's ImageHelper asserts that it is a
        // sequence and reads its first item unchecked.
        GdcmAssertCase{"empty_functional_group_sequence_gdcm_assert.bin", "(0028,9145) at byte 828 holds no item"}));

TEST(FuzzRegressions, DicomValidDeflatedDataSetStillLoads) {
    // The inflating walk must not refuse a good deflated file (the seed written by pydicom, 7 x 6 int16).
    EXPECT_EQ(error_of("dicom", fuzz_dir / "corpus/dicom/valid_deflate_1.bin"), "(no error)");
}

TEST(FuzzRegressions, DicomDataSetAfterAMetaGroupWithoutPreambleIsWalked) {
    // A file without a preamble that begins with group 0002 (read by GDCM as a meta group, then a data set): its
    // data set was left to GDCM unwalked, and an element cut by the file's end made GDCM assert. The series' other
    // files are readable: the fuzzed one is passed over and the volume loads.
    EXPECT_EQ(error_of("dicom", fuzz_dir / "regressions/dicom/no_preamble_meta_then_data_set_cut_gdcm_assert.bin"),
              "(no error)");
}

TEST(FuzzRegressions, NiftiZeroExtraDimIsRefused) {
    // dim[0] = 7 with dim[5..7] = 0 crashed vtkNIFTIImageReader (SEGV in RequestData).
    EXPECT_NE(error_of("nifti", fuzz_dir / "regressions/nifti/dim5_zero_vtk_segv.nii").find("dim[5] = 0"),
              std::string::npos);
}

TEST(FuzzRegressions, MetaImageHugeSizesAreRefused) {
    // HeaderSize = 1e30 and CompressedDataSize = 1e30 were converted to integers (undefined behaviour).
    EXPECT_NE(error_of("metaimage", fuzz_dir / "regressions/metaimage/headersize_1e30_float_cast_overflow.mha")
                  .find("bad HeaderSize"),
              std::string::npos);
    EXPECT_NE(error_of("metaimage", fuzz_dir / "regressions/metaimage/compresseddatasize_1e30_float_cast_overflow.mha")
                  .find("bad CompressedDataSize"),
              std::string::npos);
}

TEST(FuzzRegressions, ControlCharactersInErrorsAreEscaped) {
    // A "\n" or "\u0000" inside a JSON string, or a CR inside a NRRD header value, went into the message as is:
    // two lines on stderr, or a message cut short at the NUL.
    EXPECT_EQ(error_of("scene", fuzz_dir / "regressions/scene/newline_in_generator_name_two_line_error.json"),
              "fuzz/scene.json: volume.generate: unknown generator 'sp\\nhere'");
    EXPECT_NE(error_of("scene", fuzz_dir / "regressions/scene/nul_newline_in_key_truncated_error.json")
                  .find("a\\x00b\\nc: unknown key"),
              std::string::npos);
    EXPECT_NE(error_of("nrrd", fuzz_dir / "regressions/nrrd/carriage_return_in_type_value.nrrd")
                  .find("unsupported type 'ui\\rnt8'"),
              std::string::npos);
}

TEST(FuzzRegressions, GeneratorDefaultDimsRespectTheBudget) {
    // Found with tests/fuzz/bad_inputs.sh: without "dims" the generator's own size (engine_like: 256x256x110
    // uint8, 7 MiB) bypassed --max-memory.
    volren::LoadOptions options;
    options.max_memory_bytes = 1 << 20;
    volren::VolumeFromGenerator generated;
    generated.name = "engine_like";
    EXPECT_THROW(volren::load_scene_volume(generated, options), volren::Error);
    generated.options.dims = glm::ivec3(8);
    EXPECT_NO_THROW(volren::load_scene_volume(generated, options));
}

}  // namespace
