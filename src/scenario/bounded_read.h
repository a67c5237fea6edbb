// Private to the scenario layer: every file handsim reads (scenarios, grasp files, URDF
// hands, meshes, logs, summary.json, replay.json) is read through this one function.
#pragma once

#include <cstddef>
#include <string>

namespace handsim::scenario {

// The whole of the file at `path`, at most `max_bytes` of it. The bytes are counted as
// they are read, so that a device or a pipe, whose size the file system gives as 0 (a
// file named /dev/zero), is bounded as a regular file is; a FIFO without a writer reads
// as empty instead of blocking. Throws LoadError, its message starting with `path`:
// cannot open, a directory, more than `max_bytes` bytes, a read error.
std::string read_bounded(const std::string& path, std::size_t max_bytes);

}  // namespace handsim::scenario
