// The process exit codes of dmesh: defined once, listed in every help text and README.md. The
// libraries throw typed exceptions (mesher/error.h); only main() maps them to these codes.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

namespace dmesh::cli {

enum ExitCode : int {
    kExitOk = 0,
    kExitUsage = 1,     ///< bad command line (CLI11 parse errors, UsageError)
    kExitInput = 2,     ///< unreadable or malformed input file, or an unusable scene (InputError)
    kExitOutput = 3,    ///< an output file could not be written (OutputError)
    kExitLimit = 4,     ///< a resource bound was reached (LimitError, out of memory)
    kExitInternal = 70  ///< a bug: an invariant of dmesh itself failed (InternalError)
};

struct ExitCodeInfo {
    ExitCode code;
    const char* meaning;
};

/// Every code main() can return, in order, with its meaning for the help texts.
inline constexpr ExitCodeInfo kExitCodes[] = {
    {kExitOk, "success"},
    {kExitUsage,
     "bad command line: an unknown command or option, a bad value (including an "
     "unusable camera given as options)"},
    {kExitInput,
     "bad input: unreadable or malformed scene, mesh, solution or camera file, or a "
     "scene with no light"},
    {kExitOutput,
     "an output file could not be written (checked before any work starts; "
     "nothing partial is left behind)"},
    {kExitLimit,
     "a resource bound was reached (--max-curves, --max-vertices, --time-limit, out "
     "of memory)"},
    {kExitInternal, "internal error (a bug in dmesh: please report it with the scene)"},
};

/// The "Exit codes:" block of the help texts: one line per code, wrapped to `width` columns.
inline std::string exitCodesHelp(size_t width = 80) {
    std::string out = "Exit codes:\n";
    for (const ExitCodeInfo& e : kExitCodes) {
        char code[16];
        std::snprintf(code, sizeof code, "  %-4d", int(e.code));
        std::string line = code;
        const std::string indent(line.size(), ' ');
        std::string word;
        const std::string text = std::string(e.meaning) + " ";
        for (char c : text) {
            if (c != ' ') {
                word += c;
                continue;
            }
            if (line.size() + word.size() > width && line.size() > indent.size()) {
                out += line.substr(0, line.find_last_not_of(' ') + 1) + "\n";
                line = indent;
            }
            line += word + " ";
            word.clear();
        }
        out += line.substr(0, line.find_last_not_of(' ') + 1) + "\n";
    }
    return out;
}

/// A bug in dmesh found at run time (a failed exact mesh invariant): exit code 70.
struct InternalError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace dmesh::cli
