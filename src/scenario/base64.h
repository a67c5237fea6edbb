// Base64 (RFC 4648, with padding) for what the run's page inlines: images and the 3D
// replay's arrays.
#pragma once

#include <cstddef>
#include <string>

namespace handsim::scenario {

// Appends the base64 text of `bytes` bytes at `data` to `out`.
void append_base64(std::string& out, const void* data, std::size_t bytes);
inline std::size_t base64_size(std::size_t bytes) { return (bytes + 2) / 3 * 4; }
inline std::string base64(const std::string& bytes) {
  std::string out;
  append_base64(out, bytes.data(), bytes.size());
  return out;
}

}  // namespace handsim::scenario
