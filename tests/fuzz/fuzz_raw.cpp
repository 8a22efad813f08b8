// libFuzzer target: load_raw, its layout from the input's first 16 bytes (see fuzz_driver.h).

#include <cstddef>
#include <cstdint>

#include "fuzz_driver.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    volren_fuzz::run(volren_fuzz::Target::raw, {data, size});
    return 0;
}
