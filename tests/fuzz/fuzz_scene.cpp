// libFuzzer target: volren::parse_scene with --set overrides (see fuzz_driver.h).

#include <cstddef>
#include <cstdint>

#include "fuzz_driver.h"
#include <volren/core/scene_file.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    volren_fuzz::run(volren_fuzz::Target::scene, {data, size});
    return 0;
}
