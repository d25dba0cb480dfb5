// Reading text input files: see text_file.h.
#include "core/text_file.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace dmesh::text {

namespace fs = std::filesystem;

bool readWholeFile(const std::string& path, std::string& text, std::string& error) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        error = "is a directory, not a file";
        return false;
    }
    // A device never ends (/dev/zero) or waits for a terminal: reading it would not return.
    const fs::file_type type = fs::status(path, ec).type();
    if (type == fs::file_type::character || type == fs::file_type::block) {
        error = "is a device, not a file";
        return false;
    }
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) {
        error = std::string("cannot open: ") + std::strerror(errno);
        return false;
    }
    text.clear();
    if (std::fseek(file, 0, SEEK_END) == 0) {
        const long size = std::ftell(file);
        if (size > 0) text.reserve(size_t(size));
        std::rewind(file);
    }
    char buffer[1 << 16];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) text.append(buffer, n);
    const int readErrno = std::ferror(file) ? errno : 0;
    std::fclose(file);
    if (readErrno != 0) {
        error = std::string("cannot read: ") + std::strerror(readErrno);
        return false;
    }
    return true;
}

void splitTokens(std::string_view line, std::vector<std::string_view>& tokens) {
    for (size_t i = line.find_first_not_of(kSpace); i != std::string_view::npos;
         i = line.find_first_not_of(kSpace, i)) {
        const size_t end = std::min(line.find_first_of(kSpace, i), line.size());
        tokens.push_back(line.substr(i, end - i));
        i = end;
    }
}

std::string joinArguments(const std::vector<std::string_view>& tokens) {
    std::string name;
    for (size_t i = 1; i < tokens.size(); ++i) (name += i > 1 ? " " : "") += tokens[i];
    return name;
}

bool parseDouble(std::string_view token, double& value) {
    if (token.empty()) return false;
    // Fast path: std::from_chars, straight from the file buffer (meshes of millions of numbers).
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec == std::errc() && end == token.data() + token.size()) return true;
    // What from_chars refuses but strtod takes: a leading '+', hexadecimal, out of range.
    std::string s(token);  // strtod needs a terminated string
    char* stop = nullptr;
    value = std::strtod(s.c_str(), &stop);
    return stop == s.c_str() + s.size() && !std::isspace(static_cast<unsigned char>(s[0]));
}

bool parseInt(std::string_view token, int& value) {
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    return !token.empty() && ec == std::errc() && end == token.data() + token.size();
}

}  // namespace dmesh::text
