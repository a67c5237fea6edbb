// Reading a run's summary.json back (the page, the criteria of a run's files).
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

namespace handsim::scenario {

// summary.json, at most 1 MiB and 16 levels deep, with the type of every key the page
// reads checked. Throws OutputError naming the file and the key.
nlohmann::ordered_json read_summary(const std::filesystem::path& file);

}  // namespace handsim::scenario
