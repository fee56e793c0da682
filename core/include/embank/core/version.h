#pragma once

namespace embank {
/// Release version, e.g. "0.1.0".
const char* version();
/// `git describe --always --dirty` at configure time; identifies results and caches.
const char* git_describe();
}  // namespace embank
