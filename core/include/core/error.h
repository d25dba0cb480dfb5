// Errors and warnings shared by every stage.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <vector>

namespace dmesh {

/// A place in an input file; line 0 means "the file as a whole".
struct SourceLocation {
    std::string file;
    int line = 0;

    /// "file:line" (or "file" when line is 0).
    std::string str() const { return line > 0 ? file + ":" + std::to_string(line) : file; }
};

/// Bad input: what() is "file:line: message". Thrown as one of the subclasses below, which
/// name the kind of input that failed; the command line maps them all to exit code 2.
class InputError : public std::runtime_error {
public:
    InputError(SourceLocation where, const std::string& message)
        : std::runtime_error(where.str() + ": " + message),
          where_(std::move(where)),
          message_(message) {}
    const SourceLocation& where() const { return where_; }
    const std::string& message() const { return message_; }

private:
    SourceLocation where_;
    std::string message_;
};

/// A scene (OBJ/MTL) that cannot be read or used.
class SceneError : public InputError {
public:
    using InputError::InputError;
};

/// A mesh file (the mesher's OBJ export, read back) that cannot be read or used.
class MeshFileError : public InputError {
public:
    using InputError::InputError;
};

/// A solution file (PLY with its JSON report) that cannot be read or does not fit its mesh.
class SolutionFileError : public InputError {
public:
    using InputError::InputError;
};

/// An image file that cannot be read.
class ImageFileError : public InputError {
public:
    using InputError::InputError;
};

/// A camera (a camera JSON file or camera options) that cannot be used.
class CameraError : public InputError {
public:
    using InputError::InputError;
};

/// An output file could not be written.
class OutputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A resource bound was reached; what() names the bound and the option that raises it.
class LimitError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Collects warnings ("file:line: message"), each printed once through `sink` when set. A
/// scene with thousands of bad faces gives thousands of distinct warnings: duplicates are found
/// with a hash set (not a scan of the list), and past kMaxPrinted warnings the sink gets one
/// notice instead of the rest (all are kept in `warnings`).
struct Diagnostics {
    static constexpr size_t kMaxPrinted = 1000;
    std::vector<std::string> warnings;
    std::function<void(const std::string&)> sink;

    void warn(const SourceLocation& where, const std::string& message) {
        // A warning about no file in particular (the solve, the render) has no location.
        const std::string at = where.str().empty() ? "" : where.str() + ": ";
        std::string text = at + "warning: " + message;
        if (!seen_.insert(text).second) return;
        warnings.push_back(text);
        if (!sink) return;
        if (warnings.size() <= kMaxPrinted)
            sink(text);
        else if (warnings.size() == kMaxPrinted + 1)
            sink(at + "warning: more than " + std::to_string(kMaxPrinted) +
                 " warnings; the rest are not printed");
    }

private:
    std::unordered_set<std::string> seen_;
};

}  // namespace dmesh
