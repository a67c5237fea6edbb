#include "base64.h"

#include <algorithm>

namespace handsim::scenario {

void append_base64(std::string& out, const void* data, std::size_t size) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const unsigned char*>(data);
  const std::size_t start = out.size();
  out.resize(start + base64_size(size));
  char* o = out.data() + start;
  for (std::size_t i = 0; i < size; i += 3, o += 4) {
    const std::size_t n = std::min<std::size_t>(3, size - i);
    unsigned v = 0;
    for (std::size_t k = 0; k < 3; ++k) v = v << 8 | (k < n ? bytes[i + k] : 0u);
    for (std::size_t k = 0; k < 4; ++k) o[k] = k <= n ? kDigits[(v >> (18 - 6 * k)) & 63] : '=';
  }
}

}  // namespace handsim::scenario
