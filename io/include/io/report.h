// The JSON reports of every command (mesh, solve, run, compare, check), written through one
// place: one layout (two-space indents, keys in insertion order, a final newline), and files
// that appear whole or not at all.
#pragma once

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace dmesh {

/// Writes `report` to a stream (standard output, or a file already open).
void writeReport(std::ostream& out, const nlohmann::ordered_json& report);

/// Writes `report` as part of a group of files that `files.commit()` puts in place together.
/// Throws OutputError when the file cannot be opened.
void writeReport(AtomicFiles& files, const std::string& path, const nlohmann::ordered_json& report);

/// Writes `report` to `path` atomically: under a temporary name, then renamed. Throws
/// OutputError.
void writeReport(const std::string& path, const nlohmann::ordered_json& report);

}  // namespace dmesh
