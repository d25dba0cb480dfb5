// Shared pieces of the command line: usage errors, terminal progress, the output checks, and
// the commands (each adds itself to the CLI11 application; options.h declares their options).
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/mesh.h"
#include "exit_codes.h"
#include "mesher/mesher.h"
#include "viewer/camera.h"

namespace CLI {
class App;
}

namespace dmesh::cli {

extern const char* kVersion;

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Files and folders that a command has created and must remove if it stops (guarded by
/// outputMutex(); see OutputFolder).
inline std::vector<std::string>& createdOutputs() {
    static std::vector<std::string> v;
    return v;
}

/// Stops the process at once with exit code 4 after removing every file being written
/// (pendingOutputs()) and every file and folder the command created (createdOutputs(), newest
/// first). Holding outputMutex() until the end, so that no group of files is half renamed.
[[noreturn]] inline void stopNow(const std::string& message) {
    outputMutex().lock();  // never unlocked: the process ends here
    for (const std::string& f : pendingOutputs()) std::remove(f.c_str());
    for (auto it = createdOutputs().rbegin(); it != createdOutputs().rend(); ++it)
        std::remove(it->c_str());  // a folder only goes if empty
    std::fprintf(stderr, "dmesh: %s\n", message.c_str());
    std::fflush(stderr);
    std::_Exit(kExitLimit);
}

/// Terminal progress: a bar on standard error when it is a terminal, otherwise nothing. It also
/// enforces --time-limit. Every long stage reports progress here often, and past the limit
/// stage() throws a LimitError naming the stage, which unwinds cleanly. A stage that cannot
/// report (one call into a library that runs for seconds) is stopped by a watchdog thread
/// shortly after the limit, which removes the partial output and ends the process with the same
/// message and exit code.
class Progress {
public:
    explicit Progress(bool quiet)
        : quiet_(quiet), tty_(!quiet && ::isatty(2)), start_(std::chrono::steady_clock::now()) {}
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;
    ~Progress() { disarm(); }

    /// Seconds after which stage() throws (0: no limit), and the watchdog a little later.
    void setTimeLimit(double seconds) {
        limit_ = seconds;
        if (seconds <= 0 || watchdog_.joinable()) return;
        // The cooperative stop comes first; the watchdog is the backstop, within 10% of the
        // limit and at most half a second after it.
        const double grace = std::min(0.1 * seconds, 0.5);
        const auto deadline =
            start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(seconds + grace));
        watchdog_ = std::thread([this, deadline] {
            std::unique_lock<std::mutex> lock(watch_);
            if (disarmed_.wait_until(lock, deadline, [this] { return done_; })) return;
            stopNow(limitMessage(currentStage()));
        });
    }
    /// Ends the watchdog: the command's work and output are complete.
    void disarm() {
        {
            std::lock_guard<std::mutex> lock(watch_);
            done_ = true;
        }
        disarmed_.notify_all();
        if (watchdog_.joinable()) watchdog_.join();
    }
    /// Seconds since the command started (the Progress was made right after parsing options).
    double elapsed() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }
    /// Reports `fraction` of stage `name` done (from any thread); throws LimitError past the
    /// time limit.
    void stage(const char* name, double fraction) {
        const double now = elapsed();
        {
            std::lock_guard<std::mutex> lock(stageMutex_);
            if (stage_ != name) {
                addStageTime(now);
                stage_ = name;
            }
        }
        if (limit_ > 0 && now > limit_) throw LimitError(limitMessage(name));
        // Stages report often, some from worker threads: one thread draws, at most 20 times a
        // second; the others go on.
        if (!tty_) return;
        std::unique_lock<std::mutex> lock(drawing_, std::try_to_lock);
        if (!lock.owns_lock()) return;
        if (now - drawn_ < 0.05 && fraction < 1.0 && name == drawnName_) return;
        drawn_ = now;
        drawnName_ = name;
        fraction = std::min(std::max(fraction, 0.0), 1.0);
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
    /// The message of a stop at the time limit, with the seconds each stage took so far (in
    /// the order they started; a stage that came back counts all its times): without a
    /// terminal there are no progress lines, and a stopped command writes no report.
    std::string limitMessage(const std::string& stage) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%g", limit_);
        std::string msg =
            std::string("time limit of ") + buf + " s reached during " + stage + " (--time-limit)";
        std::lock_guard<std::mutex> lock(stageMutex_);
        addStageTime(elapsed());
        msg += "; seconds by stage:";
        for (size_t i = 0; i < stageSeconds_.size(); ++i) {
            std::snprintf(buf, sizeof buf, "%s %s %.2f", i ? "," : "",
                          stageSeconds_[i].first.c_str(), stageSeconds_[i].second);
            msg += buf;
        }
        return msg;
    }
    /// Adds the time since the last stage change to the current stage (stageMutex_ held).
    void addStageTime(double now) {
        auto it = std::find_if(stageSeconds_.begin(), stageSeconds_.end(),
                               [&](const auto& e) { return e.first == stage_; });
        if (it == stageSeconds_.end())
            it = stageSeconds_.insert(stageSeconds_.end(), {stage_, 0.0});
        it->second += now - stageSince_;
        stageSince_ = now;
    }
    std::string currentStage() {
        std::lock_guard<std::mutex> lock(stageMutex_);
        return stage_;
    }

    bool quiet_, tty_;
    std::chrono::steady_clock::time_point start_;
    double limit_ = 0;
    std::mutex stageMutex_;
    std::string stage_ = "start-up";                            ///< the last stage reported
    double stageSince_ = 0;                                     ///< when it was first reported
    std::vector<std::pair<std::string, double>> stageSeconds_;  ///< seconds per stage so far
    std::mutex drawing_;
    double drawn_ = -1;                ///< when the bar was last drawn
    const char* drawnName_ = nullptr;  ///< the stage it showed
    std::mutex watch_;
    std::condition_variable disarmed_;
    bool done_ = false;
    std::thread watchdog_;
};

/// Diagnostics that print each warning on stderr as it comes, unless `quiet`.
inline Diagnostics printingDiagnostics(bool quiet) {
    Diagnostics diag;
    diag.sink = [quiet](const std::string& w) {
        if (!quiet) std::fprintf(stderr, "%s\n", w.c_str());
    };
    return diag;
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

/// Each scene file relative to the folder of `file` (the reports' "scenes" list).
inline std::vector<std::string> relativeScenePaths(const std::vector<std::string>& scenes,
                                                   const std::string& file) {
    std::vector<std::string> out;
    for (const std::string& s : scenes) out.push_back(relativeToFolderOf(s, file));
    return out;
}

/// The scene files as the terminal shows them: "a.glb + lights.obj".
inline std::string sceneFilesText(const std::vector<std::string>& scenes) {
    std::string text;
    for (const std::string& s : scenes) text += (text.empty() ? "" : " + ") + s;
    return text;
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
    const std::string probe = (shown / (".dmesh-probe-" + std::to_string(::getpid()))).string();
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
        if (fs::is_directory(f, ec)) throw OutputError("cannot write " + f + ": it is a folder");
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
        std::lock_guard<std::mutex> lock(outputMutex());
        createdOutputs().clear();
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
                    throw OutputError("cannot write " + dir_ + ": cannot create " + it->string() +
                                      ": " + ec.message());
                created_.push_back(*it);
                std::lock_guard<std::mutex> lock(outputMutex());
                createdOutputs().push_back(it->string());
            }
            made_ = true;
        }
        const std::string path = (fs::path(dir_) / name).string();
        std::error_code ec;
        if (!fs::exists(fs::symlink_status(path, ec))) {
            fresh_.push_back(path);
            std::lock_guard<std::mutex> lock(outputMutex());
            createdOutputs().push_back(path);
        }
        return path;
    }
    /// The run succeeded: keep everything.
    void commit() {
        std::lock_guard<std::mutex> lock(outputMutex());
        createdOutputs().clear();
        committed_ = true;
    }
    const std::string& path() const { return dir_; }

private:
    std::string dir_;
    std::vector<std::filesystem::path> created_;
    std::vector<std::string> fresh_;  ///< files that did not exist before this run
    bool made_ = false, committed_ = false;
};

/// A command: its CLI11 subcommand, and the work to do once the command line is parsed. The
/// work returns normally on success and throws otherwise (main() maps the exceptions to exit
/// codes: UsageError 1, InputError 2, OutputError 3, LimitError 4, InternalError 70).
struct Command {
    CLI::App* app = nullptr;
    std::function<void()> run;
};

Command addMeshCommand(CLI::App& dmesh);     // main.cpp
Command addSolveCommand(CLI::App& dmesh);    // main.cpp
Command addViewCommand(CLI::App& dmesh);     // view.cpp
Command addRunCommand(CLI::App& dmesh);      // view.cpp
Command addCompareCommand(CLI::App& dmesh);  // compare.cpp
Command addCheckCommand(CLI::App& dmesh);    // check.cpp
Command addExportCommand(CLI::App& dmesh);   // export.cpp

}  // namespace dmesh::cli
