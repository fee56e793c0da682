#pragma once
// JSON text for stdout, results files and HDF5 attributes. Strings that come from user
// input (file names, bytes of a malformed record quoted in an error message) need not be
// UTF-8; nlohmann::json::dump() throws on them, so every JSON the program writes goes
// through json_text, which writes each invalid byte as U+FFFD instead.

#include <string>

#include <nlohmann/json.hpp>

namespace embank {

/// `j` as JSON text: compact for indent < 0, else pretty-printed with `indent` spaces.
/// Never throws for invalid UTF-8.
std::string json_text(const nlohmann::json& j, int indent = -1);

}  // namespace embank
