// Shared pieces of the command line: usage errors, number parsing, terminal progress, and the
// commands implemented outside main.cpp.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

/// Throws OutputError unless a file can be created in `folder`: it must exist, be a folder,
/// and take a probe file (created and removed at once; access() would say yes to root on a
/// read-only mount or an immutable folder). `target` is the path named in the message.
inline void checkWritableFolder(const std::filesystem::path& folder, const std::string& target) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path shown = folder.empty() ? fs::path(".") : folder;
    const fs::file_status st = fs::status(shown, ec);
    if (!fs::exists(st))
        throw OutputError("cannot write " + target + ": folder " + shown.string() +
                          " does not exist");
    if (!fs::is_directory(st))
        throw OutputError("cannot write " + target + ": " + shown.string() + " is not a folder");
    const std::string probe =
        (shown / (".dmesh-probe-" + std::to_string(::getpid()))).string();
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0)
        throw OutputError("cannot write " + target + ": folder " + shown.string() +
                          " is not writable (" + std::strerror(errno) + ")");
    ::close(fd);
    ::unlink(probe.c_str());
}

/// Checks, before any work starts, that every file in `files` can be written: its folder is a
/// writable folder and the file is not a folder itself. Throws OutputError naming the path.
inline void checkOutputFiles(const std::vector<std::string>& files) {
    namespace fs = std::filesystem;
    for (const std::string& f : files) {
        std::error_code ec;
        if (fs::is_directory(f, ec))
            throw OutputError("cannot write " + f + ": it is a folder");
        checkWritableFolder(fs::path(f).parent_path(), f);
    }
}

/// `path` with its extension replaced (or added): OUT.obj -> OUT.json.
inline std::string withExtension(const std::string& path, const char* ext) {
    return std::filesystem::path(path).replace_extension(ext).string();
}

/// The output folder of `dmesh run` and `dmesh compare`. Checked when constructed, before any
/// work: the folder, or the nearest existing folder above it, must be a writable folder.
/// Created (with its missing parents) when the first file is written. A run that fails leaves
/// nothing behind: unless commit() was called, the destructor removes the files that this run
/// created (those named through file() that did not exist before) and the folders it created.
class OutputFolder {
public:
    explicit OutputFolder(const std::string& dir) : dir_(dir) {
        namespace fs = std::filesystem;
        std::error_code ec;
        fs::path existing = fs::absolute(fs::path(dir), ec);
        if (ec) throw OutputError("cannot write " + dir + ": " + ec.message());
        while (!fs::exists(fs::symlink_status(existing, ec)) && existing.has_relative_path())
            existing = existing.parent_path();
        if (fs::exists(existing, ec) && !fs::is_directory(existing, ec))
            throw OutputError("cannot write " + dir + ": " + existing.string() +
                              " is not a folder");
        checkWritableFolder(existing, dir);
    }
    OutputFolder(const OutputFolder&) = delete;
    OutputFolder& operator=(const OutputFolder&) = delete;
    ~OutputFolder() {
        if (committed_) return;
        std::error_code ec;
        for (const std::string& f : fresh_) std::filesystem::remove(f, ec);
        for (auto it = created_.rbegin(); it != created_.rend(); ++it)
            std::filesystem::remove(*it, ec);  // only if empty: nothing of anyone else's
    }

    /// The path of `name` in the folder, creating the folder first if it is missing.
    std::string file(const std::string& name) {
        namespace fs = std::filesystem;
        if (!made_) {
            std::vector<fs::path> missing;
            std::error_code ec;
            for (fs::path p = fs::absolute(fs::path(dir_), ec);
                 !fs::exists(fs::symlink_status(p, ec)) && p.has_relative_path();
                 p = p.parent_path())
                missing.push_back(p);
            for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
                if (!fs::create_directory(*it, ec) && ec)
                    throw OutputError("cannot write " + dir_ + ": cannot create " +
                                      it->string() + ": " + ec.message());
                created_.push_back(*it);
            }
            made_ = true;
        }
        const std::string path = (fs::path(dir_) / name).string();
        std::error_code ec;
        if (!fs::exists(fs::symlink_status(path, ec))) fresh_.push_back(path);
        return path;
    }
    /// The run succeeded: keep everything.
    void commit() { committed_ = true; }
    const std::string& path() const { return dir_; }

private:
    std::string dir_;
    std::vector<std::filesystem::path> created_;
    std::vector<std::string> fresh_;  ///< files that did not exist before this run
    bool made_ = false, committed_ = false;
};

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
