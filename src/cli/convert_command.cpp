#include <iostream>
#include <string>

#include <volren/core/volume_convert.h>
#include <volren/core/volume_io.h>

#include "commands.h"
#include "memory_option.h"

namespace volren::cli {

namespace {
struct ConvertArguments {
    std::string input;
    std::string output;
    std::string max_memory;
    int time = -1;
    std::string series;
};

int run_convert(const ConvertArguments& arguments) {
    LoadOptions options;
    if (!arguments.max_memory.empty()) options.max_memory_bytes = parse_memory_size(arguments.max_memory);
    options.time_frame = arguments.time;
    options.dicom_series = arguments.series;
    const ConversionReport report = convert_to_nrrd(arguments.input, arguments.output, options);
    std::cout << "wrote " << arguments.output << " (" << report.dims.x << "x" << report.dims.y << "x" << report.dims.z
              << " " << to_string(report.type) << ", " << report.method << ", buffer of " << report.buffer_bytes
              << " bytes)\n";
    return 0;
}
}  // namespace

Action add_convert_command(CLI::App& app) {
    auto arguments = std::make_shared<ConvertArguments>();
    CLI::App* command =
        app.add_subcommand("convert",
                           "Convert a volume to an uncompressed NRRD, which renders read in place when it exceeds "
                           "--max-memory");
    command->add_option("input", arguments->input, "Volume file or DICOM directory")->required();
    command->add_option("output", arguments->output, "Output .nrrd (raw encoding, little-endian)")->required();
    command->add_option("--max-memory", arguments->max_memory,
                        "Memory budget, bytes or K/M/G (default: half of physical memory): uncompressed and gzip "
                        "NRRD and MetaImage inputs stream within it; other formats must fit it");
    command->add_option("--time", arguments->time, "The frame of a time series (0-based)")
        ->check(CLI::NonNegativeNumber);
    command->add_option("--series", arguments->series, "The SeriesInstanceUID of a DICOM directory holding several");
    return [arguments] { return run_convert(*arguments); };
}

}  // namespace volren::cli
