// What many test files need: the path of a shipped scene, and a temporary folder that removes
// itself.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace dmesh::test {

#ifdef DMESH_SCENES_DIR
/// scenes/NAME/NAME.obj of the source tree.
inline std::string scenePath(const std::string& name) {
    return std::string(DMESH_SCENES_DIR) + "/" + name + "/" + name + ".obj";
}
#endif

/// A new, empty folder under the temporary directory ($TMPDIR, else /tmp), made with mkdtemp,
/// and removed with everything in it at the end of the scope.
class TempDir {
public:
    TempDir() {
        const char* base = std::getenv("TMPDIR");
        std::string pattern = std::string(base && *base ? base : "/tmp") + "/dmesh-test-XXXXXX";
        std::vector<char> buf(pattern.begin(), pattern.end());
        buf.push_back('\0');
        if (::mkdtemp(buf.data()) == nullptr)
            throw std::runtime_error("cannot make a temporary folder from " + pattern);
        path = buf.data();
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    /// The path of `name` in the folder (nothing is created).
    std::string file(const std::string& name) const { return (path / name).string(); }

    /// Writes `text` byte for byte to `name` in the folder and returns its path.
    std::string write(const std::string& name, const std::string& text) const {
        std::ofstream out(path / name, std::ios::binary);
        out << text;
        return file(name);
    }

    /// The names of the entries of the folder.
    std::vector<std::string> entries() const {
        std::vector<std::string> names;
        for (const auto& e : std::filesystem::directory_iterator(path))
            names.push_back(e.path().filename().string());
        return names;
    }

    std::filesystem::path path;
};

}  // namespace dmesh::test
