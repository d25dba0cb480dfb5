// Shared helpers of the libFuzzer targets: a private scratch folder and input splitting.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace dmesh::fuzz {

/// The line that splits an input into its OBJ part (before) and its MTL part (after).
constexpr std::string_view kMtlMarker = "\n#--mtl--\n";

/// A scratch folder of this process (made once, under $TMPDIR or /tmp), holding only the files
/// the current input writes, so that an `mtllib` name reaches nothing but them.
inline const std::string& scratchDir() {
    static const std::string dir = [] {
        const char* tmp = std::getenv("TMPDIR");
        std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/dmesh-fuzz-XXXXXX";
        if (!mkdtemp(pattern.data())) {
            std::perror("mkdtemp");
            std::abort();
        }
        return pattern;
    }();
    return dir;
}

/// Writes `bytes` to `path` whole (aborts on failure: the harness, not the code under test).
inline void writeFile(const std::string& path, std::string_view bytes) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size() || std::fclose(f)) {
        std::perror(path.c_str());
        std::abort();
    }
}

/// Writes the input as OBJ_NAME (and, after the marker, as MTL_NAME; without a marker the MTL
/// file is removed, so a missing MTL is exercised too). Returns the OBJ path.
inline std::string writeObjAndMtl(const uint8_t* data, size_t size, const char* objName,
                                  const char* mtlName) {
    std::string_view in(reinterpret_cast<const char*>(data), size);
    const std::string obj = scratchDir() + "/" + objName, mtl = scratchDir() + "/" + mtlName;
    const size_t at = in.find(kMtlMarker);
    writeFile(obj, in.substr(0, at));
    if (at == std::string_view::npos)
        std::remove(mtl.c_str());
    else
        writeFile(mtl, in.substr(at + kMtlMarker.size()));
    return obj;
}

}  // namespace dmesh::fuzz
