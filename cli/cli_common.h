// Shared pieces of the command line: usage errors, number parsing, terminal progress, and the
// commands implemented outside main.cpp.
#pragma once

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesher/error.h"
#include "mesher/mesh.h"
#include "mesher/mesher.h"
#include "viewer/camera.h"

namespace dmesh::cli {

extern const char* kVersion;
extern const char* kExitCodes;

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

inline double parseNumber(const std::string& opt, const char* text) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE || !std::isfinite(v))
        throw UsageError(opt + " expects a number, got '" + text + "'");
    return v;
}

/// The meshing options shared by `dmesh mesh` and `dmesh check`: applies option `a` to `opt`
/// (taking its value from `value()`) and returns true, or returns false if `a` is not one.
template <class Value>
bool parseMeshOption(const std::string& a, Value&& value, MeshOptions& opt) {
    if (a == "--max-edge") {
        opt.maxEdge = parseNumber(a, value());
        if (opt.maxEdge <= 0) throw UsageError("--max-edge must be positive");
    } else if (a == "--max-edge-rel") {
        opt.maxEdgeRelative = parseNumber(a, value());
        if (opt.maxEdgeRelative <= 0) throw UsageError("--max-edge-rel must be positive");
    } else if (a == "--min-angle") {
        opt.minAngleDegrees = parseNumber(a, value());
        if (opt.minAngleDegrees < 0 || opt.minAngleDegrees > 20.7)
            throw UsageError("--min-angle must be in [0, 20.7]");
    } else if (a == "--min-feature") {
        opt.minFeatureRelative = parseNumber(a, value());
        if (!(opt.minFeatureRelative > 0) || opt.minFeatureRelative > 1)
            throw UsageError("--min-feature must be in (0, 1]");
    } else if (a == "--no-curves") {
        opt.curves = false;
    } else if (a == "--no-refine") {
        opt.refine = false;
    } else if (a == "--max-curves") {
        opt.maxCurves = long(parseNumber(a, value()));
    } else if (a == "--max-vertices") {
        opt.maxVertices = long(parseNumber(a, value()));
    } else if (a == "--eee-tolerance") {
        opt.eeeTolerance = parseNumber(a, value());
        if (!(opt.eeeTolerance > 0)) throw UsageError("--eee-tolerance must be positive");
    } else {
        return false;
    }
    return true;
}

/// Terminal progress: a bar on standard error when it is a terminal, otherwise nothing. It also
/// enforces --time-limit: every long stage reports progress here, and past the limit the run
/// stops with a LimitError naming the stage.
class Progress {
public:
    explicit Progress(bool quiet)
        : quiet_(quiet), tty_(!quiet && ::isatty(2)), start_(std::chrono::steady_clock::now()) {}
    /// Seconds after which stage() throws (0: no limit).
    void setTimeLimit(double seconds) { limit_ = seconds; }
    void stage(const char* name, double fraction) {
        if (limit_ > 0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() > limit_)
            throw LimitError("time limit of " + std::to_string(int(limit_)) + " s reached during " +
                             name + " (--time-limit)");
        if (!tty_) return;
        const int width = 30;
        const int filled = int(fraction * width + 0.5);
        std::fprintf(stderr, "\r  %-14s [%.*s%*s] %3d%%", name, filled,
                     "##############################", width - filled, "", int(fraction * 100));
        if (fraction >= 1.0) std::fprintf(stderr, "\r%60s\r", "");
        std::fflush(stderr);
    }
    void line(const std::string& text) {
        if (!quiet_) std::fprintf(stderr, "%s\n", text.c_str());
    }
    bool quiet() const { return quiet_; }

private:
    bool quiet_, tty_;
    std::chrono::steady_clock::time_point start_;
    double limit_ = 0;
};

inline int parseCount(const std::string& opt, const char* text, long lo, long hi) {
    const double v = parseNumber(opt, text);
    if (v != std::floor(v) || v < lo || v > hi)
        throw UsageError(opt + " expects a whole number in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], got '" + text + "'");
    return int(v);
}

/// `path` relative to the folder of `file` (so that a folder of outputs can move as a whole);
/// `path` unchanged when that is not possible.
inline std::string relativeToFolderOf(const std::string& path, const std::string& file) {
    std::error_code ec;
    namespace fs = std::filesystem;
    const fs::path base = fs::absolute(fs::path(file), ec).parent_path();
    if (ec) return path;
    const fs::path rel = fs::relative(fs::absolute(fs::path(path), ec), base, ec);
    return ec || rel.empty() ? path : rel.string();
}

/// `dmesh view` and `dmesh run` (view.cpp), `dmesh compare` (compare.cpp), with their help texts.
int runView(const std::vector<std::string>& args);
int runRun(const std::vector<std::string>& args);
int runCompare(const std::vector<std::string>& args);
void printViewHelp();
void printRunHelp();
void printCompareHelp();
/// `dmesh check` (check.cpp): the completeness oracle and the mesh invariants.
int runCheck(const std::vector<std::string>& args);
void printCheckHelp();

/// The camera from camera options given as (option, value) pairs (--camera, --eye, --target,
/// --up, --fov, --size), else camera.json in `sceneDir`, else framing `mesh` (when given).
/// `where` names the source. Throws UsageError or SceneError for an unusable camera.
Camera resolveCameraArgs(const std::vector<std::string>& args, const std::string& sceneDir,
                         const DiscontinuityMesh* mesh, std::string& where);

}  // namespace dmesh::cli
