// Base64 (RFC 4648, with padding) for what the run's page inlines: images and the 3D
// replay's arrays.
#pragma once

#include <cstddef>
#include <string>

namespace handsim::scenario {

std::string base64(const void* data, std::size_t bytes);
inline std::string base64(const std::string& bytes) { return base64(bytes.data(), bytes.size()); }

}  // namespace handsim::scenario
