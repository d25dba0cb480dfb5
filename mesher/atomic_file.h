// Output files that appear whole or not at all: written under a temporary name, then renamed.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include "error.h"

namespace dmesh {

/// A group of output files committed together: if any write fails, none of them appears.
class AtomicFiles {
public:
    AtomicFiles() = default;
    AtomicFiles(const AtomicFiles&) = delete;
    AtomicFiles& operator=(const AtomicFiles&) = delete;
    ~AtomicFiles() {
        for (auto& f : files_) std::remove(f.temp.c_str());
    }

    /// Opens `path` for writing (under a temporary name). Throws OutputError.
    std::ofstream& open(const std::string& path) {
        File f;
        f.path = path;
        f.temp = path + ".tmp" + std::to_string(::getpid());
        f.stream = std::make_unique<std::ofstream>(f.temp, std::ios::binary | std::ios::trunc);
        if (!*f.stream) throw OutputError("cannot write " + path + ": " + std::strerror(errno));
        files_.push_back(std::move(f));
        return *files_.back().stream;
    }

    /// Closes every file and renames it into place. Throws OutputError.
    void commit() {
        for (auto& f : files_) {
            f.stream->flush();
            if (!*f.stream) throw OutputError("cannot write " + f.path + ": write failed");
            f.stream->close();
        }
        for (auto& f : files_)
            if (std::rename(f.temp.c_str(), f.path.c_str()) != 0)
                throw OutputError("cannot write " + f.path + ": " + std::strerror(errno));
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
