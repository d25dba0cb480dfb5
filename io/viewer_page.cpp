#include "io/viewer_page.h"

#include "core/atomic_file.h"

namespace dmesh {

namespace {

/// JSON text of `j` with every '<' (which JSON has only inside strings) as \u003c.
std::string scriptSafe(const nlohmann::ordered_json& j) {
    std::string s = j.dump();
    std::string out;
    out.reserve(s.size());
    for (char c : s) {
        if (c == '<')
            out += "\\u003c";
        else
            out += c;
    }
    return out;
}

}  // namespace

std::string base64(const std::string& bytes) {
    static const char* const kAlphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const unsigned v = unsigned((unsigned char)bytes[i]) << 16 |
                           unsigned((unsigned char)bytes[i + 1]) << 8 |
                           unsigned((unsigned char)bytes[i + 2]);
        for (int k = 3; k >= 0; --k) out += kAlphabet[(v >> (6 * k)) & 63];
    }
    if (i < bytes.size()) {
        const bool two = i + 1 < bytes.size();
        const unsigned v = unsigned((unsigned char)bytes[i]) << 16 |
                           (two ? unsigned((unsigned char)bytes[i + 1]) << 8 : 0u);
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += two ? kAlphabet[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

void writeViewerPage(std::ostream& out, const std::string& before, const std::string& after,
                     const PageData& data) {
    out << before << "{\"title\":" << scriptSafe(data.title)
        << ",\"camera\":" << scriptSafe(data.camera) << ",\"meshes\":[";
    for (size_t i = 0; i < data.solutions.size(); ++i) {
        const PageSolution& s = data.solutions[i];
        out << (i ? "," : "") << "{\"name\":" << scriptSafe(s.name)
            << ",\"label\":" << scriptSafe(s.label) << ",\"glb\":\"" << base64(s.glb) << "\"}";
    }
    out << "]}" << after;
}

void writeViewerPage(const std::string& path, const std::string& before, const std::string& after,
                     const PageData& data) {
    AtomicFiles files;
    writeViewerPage(files.open(path), before, after, data);
    files.commit();
}

}  // namespace dmesh
