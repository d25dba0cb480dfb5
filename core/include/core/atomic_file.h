// Output files that appear whole or not at all: written under a temporary name, then renamed.
#pragma once

#include <unistd.h>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"

namespace dmesh {

/// Guards the files being written by this process and every rename into place, so that a
/// process that must stop at once (the command line's time-limit watchdog) can remove what is
/// half written, and never stops between two renames of one group of files.
inline std::mutex& outputMutex() {
    static std::mutex m;
    return m;
}

/// The temporary files being written now (guarded by outputMutex()).
inline std::set<std::string>& pendingOutputs() {
    static std::set<std::string> s;
    return s;
}

/// A group of output files committed together: if any write fails, none of them appears.
class AtomicFiles {
public:
    AtomicFiles() = default;
    AtomicFiles(const AtomicFiles&) = delete;
    AtomicFiles& operator=(const AtomicFiles&) = delete;
    ~AtomicFiles() {
        std::lock_guard<std::mutex> lock(outputMutex());
        for (auto& f : files_) {
            f.stream.reset();
            std::remove(f.temp.c_str());
            pendingOutputs().erase(f.temp);
        }
    }

    /// Opens `path` for writing (under a temporary name). Throws OutputError.
    std::ofstream& open(const std::string& path) {
        File f;
        f.path = path;
        f.temp = path + ".tmp" + std::to_string(::getpid());
        {
            std::lock_guard<std::mutex> lock(outputMutex());
            pendingOutputs().insert(f.temp);
        }
        f.stream = std::make_unique<std::ofstream>(f.temp, std::ios::binary | std::ios::trunc);
        const int openErrno = errno;
        files_.push_back(std::move(f));  // removed by the destructor from here on
        if (!*files_.back().stream)
            throw OutputError("cannot write " + path + ": " + std::strerror(openErrno));
        return *files_.back().stream;
    }

    /// Closes every file and renames it into place. Throws OutputError.
    void commit() {
        for (auto& f : files_) {
            f.stream->flush();
            if (!*f.stream) throw OutputError("cannot write " + f.path + ": write failed");
            f.stream->close();
        }
        std::lock_guard<std::mutex> lock(outputMutex());
        for (auto& f : files_) {
            if (std::rename(f.temp.c_str(), f.path.c_str()) != 0)
                throw OutputError("cannot write " + f.path + ": " + std::strerror(errno));
            pendingOutputs().erase(f.temp);
        }
        files_.clear();
    }

private:
    struct File {
        std::string path, temp;
        std::unique_ptr<std::ofstream> stream;
    };
    std::vector<File> files_;
};

}  // namespace dmesh
