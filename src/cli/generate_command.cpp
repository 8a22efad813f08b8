#include <iostream>
#include <string>
#include <vector>

#include <volren/core/error.h>
#include <volren/core/generators.h>
#include <volren/core/volume_io.h>

#include "commands.h"
#include "memory_option.h"

namespace volren::cli {

namespace {
struct GenerateArguments {
    std::string name;
    std::string output;
    std::vector<int> dims;
    std::string type = "uint8";
    std::vector<double> spacing;
    std::vector<double> origin;
    double value = 100.0;
    int axis = 0;
    std::string max_memory;
};

int run_generate(const GenerateArguments& arguments) {
    GeneratorOptions options;
    if (!arguments.dims.empty()) options.dims = {arguments.dims[0], arguments.dims[1], arguments.dims[2]};
    const auto type = parse_scalar_type(arguments.type);
    if (!type) throw Error("--type: unknown scalar type '" + arguments.type + "' (use uint8, uint16, int16, float32)");
    options.type = *type;
    if (!arguments.spacing.empty())
        options.spacing = {arguments.spacing[0], arguments.spacing[1], arguments.spacing[2]};
    if (!arguments.origin.empty()) options.origin = {arguments.origin[0], arguments.origin[1], arguments.origin[2]};
    options.value = arguments.value;
    options.axis = arguments.axis;
    const std::filesystem::path output(arguments.output);
    if (output.extension() == ".nrrd") {
        // Slab by slab: a volume larger than memory is written within the budget's buffer (256 MiB by default).
        const std::uint64_t buffer =
            arguments.max_memory.empty() ? std::uint64_t{256} << 20 : parse_memory_size(arguments.max_memory);
        const glm::ivec3 dims = generate_to_nrrd(arguments.name, options, output, buffer).dims;
        std::cout << "wrote " << output.string() << " (" << dims.x << "x" << dims.y << "x" << dims.z << " "
                  << to_string(options.type) << ")\n";
        return 0;
    }
    if (output.extension() != ".raw")
        throw Error(output.string() + ": unsupported output format (use .nrrd, or .raw for headerless data)");
    const Volume volume = generate(arguments.name, options);
    save_raw(volume, output);
    std::cout << "wrote " << output.string() << " (" << volume.dims().x << "x" << volume.dims().y << "x"
              << volume.dims().z << " " << to_string(volume.type()) << ")\n";
    return 0;
}
}  // namespace

Action add_generate_command(CLI::App& app) {
    auto arguments = std::make_shared<GenerateArguments>();
    std::string names;
    for (auto name : generator_names())
        names += (names.empty() ? "" : ", ") + std::string(name);
    CLI::App* command = app.add_subcommand("generate", "Write a synthetic volume (" + names + ")");
    command->add_option("name", arguments->name, "Generator: " + names)->required();
    command->add_option("-o,--output", arguments->output, "Output file, .nrrd (or .raw)")->required();
    command->add_option("--dims", arguments->dims, "Grid size NX NY NZ")->expected(3)->check(CLI::Range(1, 1 << 20));
    command->add_option("--type", arguments->type, "uint8 (default), uint16, int16 or float32");
    command->add_option("--spacing", arguments->spacing, "Voxel spacing SX SY SZ")
        ->expected(3)
        ->check(CLI::PositiveNumber);
    command->add_option("--origin", arguments->origin, "World position of voxel (0,0,0)")->expected(3);
    command->add_option("--value", arguments->value, "The value of 'constant' (default 100)");
    command->add_option("--axis", arguments->axis, "The axis 'ramp' rises along: 0, 1 or 2")->check(CLI::Range(0, 2));
    command->add_option("--max-memory", arguments->max_memory,
                        "The largest slab of voxels held while writing a .nrrd, bytes or K/M/G (default 256M; at "
                        "least one slice is held)");
    return [arguments] { return run_generate(*arguments); };
}

}  // namespace volren::cli
