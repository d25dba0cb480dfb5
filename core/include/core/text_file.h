// Reading text input files (OBJ, MTL, PLY headers): the whole file at once, tokens, numbers.
// Shared by the scene reader and the mesh reader, which differ only in their comment rules.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace dmesh::text {

/// White space between tokens.
inline constexpr const char* kSpace = " \t\f\v\r";

/// Reads a whole file into `text`; on failure sets `error` ("cannot open: No such file or
/// directory", "is a directory, not a file", "is a device, not a file", ...) and returns false.
bool readWholeFile(const std::string& path, std::string& text, std::string& error);

/// Appends the white-space separated tokens of `line` (comments already removed) to `tokens`.
void splitTokens(std::string_view line, std::vector<std::string_view>& tokens);

/// tokens[1..] joined with single spaces: the name of an `o`, `g`, `usemtl` or `newmtl`
/// (exporters differ in the spaces they write around and inside names).
std::string joinArguments(const std::vector<std::string_view>& tokens);

/// Strict number parsing: the whole token must be a number, with strtod's syntax ("nan",
/// "inf" and out-of-range values parse; callers check finiteness), independent of the locale.
bool parseDouble(std::string_view token, double& value);

/// Strict integer parsing: the whole token must be a decimal int.
bool parseInt(std::string_view token, int& value);

}  // namespace dmesh::text
