#pragma once

#include <cstdint>
#include <string>

namespace volren::cli {

/// "1000", "512K", "64M", "2G" (powers of 1024) -> bytes. Throws volren::Error naming --max-memory.
std::uint64_t parse_memory_size(const std::string& text);

}  // namespace volren::cli
