// The command line's options, declared with CLI11: value checks with one-line messages, the
// help layout, and the option groups that several commands share (output, limits, meshing,
// camera, rendering). Each group is defined once here and added to every command that uses it;
// its help shows the defaults of the option structs it writes into.
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mesher/mesher.h"
#include "viewer/camera.h"
#include "viewer/renderer.h"

namespace dmesh::cli {

/// The values a number option accepts.
struct Bounds {
    double lo = -HUGE_VAL, hi = HUGE_VAL;
    bool loOpen = false;  ///< lo itself is excluded
    bool whole = false;   ///< a whole number
};
inline Bounds anyNumber() { return {}; }
inline Bounds positive() { return {0, HUGE_VAL, true, false}; }
inline Bounds atLeast(double lo) { return {lo, HUGE_VAL, false, false}; }
inline Bounds between(double lo, double hi, bool loOpen = false) { return {lo, hi, loOpen, false}; }
inline Bounds wholeIn(double lo, double hi) { return {lo, hi, false, true}; }

inline std::string showNumber(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.15g", v);
    return buf;
}

/// The number in `text`, when it is one (the whole text, finite).
inline std::optional<double> readNumber(const std::string& text) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
    return v;
}

/// What is wrong with `text` as a value within `b` ("must be positive, got '-1'"), or "".
/// CLI11 puts the option's name in front.
inline std::string numberProblem(const std::string& text, const Bounds& b) {
    const std::optional<double> v = readNumber(text);
    const std::string got = ", got '" + text + "'";
    if (b.whole) {
        if (!v || *v != std::floor(*v) || *v < b.lo || *v > b.hi)
            return "expects a whole number in [" + std::to_string((long long)b.lo) + ", " +
                   std::to_string((long long)b.hi) + "]" + got;
        return "";
    }
    if (!v) return "expects a number" + got;
    const bool low = b.loOpen ? !(*v > b.lo) : *v < b.lo;
    if (!low && *v <= b.hi) return "";
    if (b.lo == 0 && b.loOpen && b.hi == HUGE_VAL) return "must be positive" + got;
    if (b.hi == HUGE_VAL) return "must be at least " + showNumber(b.lo) + got;
    return "must be in " + std::string(b.loOpen ? "(" : "[") + showNumber(b.lo) + ", " +
           showNumber(b.hi) + "]" + got;
}

/// A number option writing into `target` (the last value given counts). Unless `showDefault`
/// is false, the help appends the target's value when declared: the option struct's default.
template <class T>
CLI::Option* addNumber(CLI::App* app, const std::string& names, T& target,
                       const std::string& metavar, std::string desc, Bounds b,
                       bool showDefault = true) {
    static_assert(std::is_arithmetic_v<T>);
    if (showDefault)
        desc += " (default " +
                (std::is_integral_v<T> ? std::to_string(target) : showNumber(double(target))) + ")";
    CLI::Option* o = app->add_option_function<std::string>(
        names, [&target](const std::string& s) { target = T(std::strtod(s.c_str(), nullptr)); },
        desc);
    o->type_name(metavar)->check(
        CLI::Validator([b](std::string& s) { return numberProblem(s, b); }, ""));
    return o;
}

/// An option taking one of `choices`; `set` receives the value.
inline CLI::Option* addChoice(CLI::App* app, const std::string& names, const std::string& metavar,
                              const std::string& desc, std::vector<std::string> choices,
                              std::function<void(const std::string&)> set) {
    std::string list;
    for (size_t k = 0; k < choices.size(); ++k)
        list += (k == 0 ? "" : k + 1 == choices.size() ? " or " : ", ") + choices[k];
    CLI::Option* o = app->add_option_function<std::string>(names, std::move(set), desc);
    o->type_name(metavar)->check(CLI::Validator(
        [choices, list](std::string& s) {
            for (const std::string& c : choices)
                if (s == c) return std::string();
            return "expects " + list + ", got '" + s + "'";
        },
        ""));
    return o;
}

/// A flag that runs `set` when given.
inline CLI::Option* addFlag(CLI::App* app, const std::string& names, const std::string& desc,
                            std::function<void()> set) {
    return app->add_flag_callback(names, std::move(set), desc);
}

/// The help layout: option descriptions wrapped beside a 28-column left side, a command's
/// description wrapped paragraph by paragraph, and in the list of commands only the first
/// line of each description.
class HelpFormatter : public CLI::Formatter {
public:
    static constexpr size_t kWidth = 92, kColumn = 28;
    HelpFormatter() { column_width(kColumn); }

    /// `text` wrapped at `width`, keeping its line breaks.
    static std::string wrap(const std::string& text, size_t width) {
        std::string out, line, word;
        auto flushWord = [&] {
            if (word.empty()) return;
            if (!line.empty() && line.size() + 1 + word.size() > width) {
                out += line + "\n";
                line.clear();
            }
            line += (line.empty() ? "" : " ") + word;
            word.clear();
        };
        for (char c : text) {
            if (c == ' ') {
                flushWord();
            } else if (c == '\n') {
                flushWord();
                out += line + "\n";
                line.clear();
            } else {
                word += c;
            }
        }
        flushWord();
        return out + line;
    }
    std::string make_option_desc(const CLI::Option* opt) const override {
        return wrap(opt->get_description(), kWidth - kColumn);
    }
    /// "dmesh mesh: SUMMARY", then the rest of the description (its first line is the summary
    /// shown in the list of commands).
    std::string make_description(const CLI::App* app) const override {
        const std::string& d = app->get_description();
        if (d.empty() || !app->get_parent()) return d.empty() ? d : wrap(d, kWidth) + "\n\n";
        const size_t nl = d.find('\n');
        std::string out = "dmesh " + app->get_name() + ": " + d.substr(0, nl) + "\n\n";
        if (nl != std::string::npos) out += wrap(d.substr(nl + 1), kWidth) + "\n\n";
        return out;
    }
    /// Description, usage, positionals, the option groups (one blank line between them), the
    /// commands, the footer (the exit codes).
    std::string make_help(const CLI::App* app, std::string name,
                          CLI::AppFormatMode mode) const override {
        std::string out = make_description(app) + make_usage(app, name) + make_positionals(app);
        for (const std::string& group : app->get_groups()) {
            const std::vector<const CLI::Option*> opts =
                app->get_options([&group](const CLI::Option* opt) {
                    return opt->get_group() == group && opt->nonpositional();
                });
            if (!group.empty() && !opts.empty()) out += make_group(group, false, opts);
        }
        return out + make_subcommands(app, mode) + "\n" + make_footer(app);
    }
    std::string make_subcommand(const CLI::App* sub) const override {
        const std::string& d = sub->get_description();
        std::stringstream out;
        CLI::detail::format_help(out, sub->get_display_name(true), d.substr(0, d.find('\n')),
                                 column_width_);
        return out.str();
    }
};

// ---- option groups ----------------------------------------------------------------------

inline const char* kGroupOutput = "Output";
inline const char* kGroupLimits = "Limits";
inline const char* kGroupMeshing = "Meshing";
inline const char* kGroupCamera = "Camera";
inline const char* kGroupRendering = "Rendering";

/// The input file: the command's one positional argument, required.
inline CLI::Option* addInput(CLI::App* app, std::string& path, const std::string& name,
                             const std::string& desc) {
    return app->add_option(name, path, desc)->required()->type_name("");
}

/// The scene files: the command's positional arguments, one or more (merged into one scene).
inline CLI::Option* addInputs(CLI::App* app, std::vector<std::string>& paths,
                              const std::string& name, const std::string& desc) {
    return app->add_option(name, paths, desc)->required()->type_name("");
}

/// What the scene positional says in --help.
inline const char* kSceneFilesHelp =
    "the scene: one or more files, merged (OBJ with its MTL, read by dmesh; glTF 2.0 .gltf/.glb, "
    "PLY, COLLADA, 3DS, FBX and the other formats Assimp reads); camera.json is looked for "
    "beside the first";

/// -o/--output PATH (required) and -q/--quiet.
struct OutputArgs {
    std::string path;
    bool quiet = false;
};
inline void addOutput(CLI::App* app, OutputArgs& out, const std::string& metavar,
                      const std::string& desc, bool withPath = true,
                      const std::string& quietDesc = "print errors only") {
    if (withPath)
        app->add_option("-o,--output", out.path, desc)
            ->required()
            ->type_name(metavar)
            ->group(kGroupOutput);
    app->add_flag("-q,--quiet", out.quiet, quietDesc)->group(kGroupOutput);
}

/// --time-limit S and --threads N.
struct Limits {
    double timeLimit = 0;  ///< seconds; 0: none
    int threads = 0;       ///< 0: every core
};
inline void addLimits(CLI::App* app, Limits& limits, const std::string& threadsDesc) {
    addNumber(app, "--time-limit", limits.timeLimit, "S",
              "stop (exit code 4) when a stage is still running after S seconds", positive(), false)
        ->group(kGroupLimits);
    addNumber(app, "--threads", limits.threads, "N", threadsDesc + ", 0 for every core",
              wholeIn(0, 4096))
        ->group(kGroupLimits);
}

/// The options of the discontinuity mesher (MeshOptions), with --max-curves and
/// --max-vertices among the limits.
inline void addMeshOptions(CLI::App* app, MeshOptions& opt) {
    addNumber(app, "--max-edge", opt.maxEdge, "L",
              "longest mesh edge in scene units (default: --max-edge-rel times the scene's "
              "bounding-box diagonal)",
              positive(), false)
        ->group(kGroupMeshing);
    addNumber(app, "--max-edge-rel", opt.maxEdgeRelative, "F",
              "longest edge relative to the scene's diagonal", positive())
        ->group(kGroupMeshing);
    addNumber(app, "--min-angle", opt.minAngleDegrees, "DEG",
              "smallest triangle angle of the refinement, at most 20.7", between(0, 20.7))
        ->group(kGroupMeshing);
    addNumber(app, "--min-feature", opt.minFeatureRelative, "F",
              "size floor of the angle refinement, relative to the longest edge: shorter "
              "triangles are not split for their angle",
              between(0, 1, true))
        ->group(kGroupMeshing);
    addFlag(app, "--no-refine", "no quality refinement: the bare constrained triangulation",
            [&opt] { opt.refine = false; })
        ->group(kGroupMeshing);
    addFlag(app, "--no-curves",
            "outlines only, no curves (the size of the same receivers refined with nothing to "
            "follow)",
            [&opt] { opt.curves = false; })
        ->group(kGroupMeshing);
    addNumber(app, "--eee-tolerance", opt.eeeTolerance, "F",
              "largest deviation of an EEE polyline from its conic, relative to the receiver's "
              "diagonal",
              positive())
        ->group(kGroupMeshing);
    addNumber(app, "--max-curves", opt.maxCurves, "N", "stop (exit code 4) past N curves",
              wholeIn(0, 1e12))
        ->group(kGroupLimits);
    addNumber(app, "--max-vertices", opt.maxVertices, "N",
              "stop (exit code 4) past N mesh vertices", wholeIn(0, 1e12))
        ->group(kGroupLimits);
}

/// Camera options of view, run and compare (resolved in view.cpp).
struct CameraArgs {
    std::string file;
    std::optional<Vec3d> eye, target, up;
    std::optional<double> fov;
    std::optional<std::pair<int, int>> size;

    /// The camera: --camera FILE, else --eye/--target, else camera.json in `sceneDir`, else a
    /// view framing `mesh` (when given); then the individual options override. `where` names
    /// its source. Throws UsageError or CameraError for an unusable camera.
    Camera resolve(const std::string& sceneDir, const DiscontinuityMesh* mesh,
                   std::string& where) const;
};

/// "x,y,z" as a point, when it is one.
inline std::optional<Vec3d> readVec(const std::string& text) {
    Vec3d v{};
    size_t start = 0;
    for (int k = 0; k < 3; ++k) {
        const size_t comma = text.find(',', start);
        if ((k < 2) != (comma != std::string::npos)) return std::nullopt;
        const auto x = readNumber(text.substr(start, comma - start));
        if (!x) return std::nullopt;
        v[k] = *x;
        start = comma + 1;
    }
    return v;
}

/// "WxH" as a size in pixels, each in [1, 16384], when it is one.
inline std::optional<std::pair<int, int>> readSize(const std::string& text) {
    const size_t x = text.find('x');
    if (x == std::string::npos) return std::nullopt;
    const auto w = readNumber(text.substr(0, x)), h = readNumber(text.substr(x + 1));
    auto ok = [](const std::optional<double>& v) {
        return v && *v == std::floor(*v) && *v >= 1 && *v <= 16384;
    };
    if (!ok(w) || !ok(h)) return std::nullopt;
    return std::make_pair(int(*w), int(*h));
}

inline void addCameraOptions(CLI::App* app, CameraArgs& cam) {
    const Camera d;
    app->add_option("--camera", cam.file,
                    "camera file: {\"eye\", \"target\", \"up\", \"fov\", \"size\"} (default: the "
                    "options below, else camera.json beside the scene, else a view framing the "
                    "scene)")
        ->type_name("FILE.json")
        ->group(kGroupCamera);
    auto vec = [app](const std::string& name, std::optional<Vec3d>& target,
                     const std::string& desc) {
        app->add_option_function<std::string>(
               name, [&target](const std::string& s) { target = readVec(s); }, desc)
            ->type_name("X,Y,Z")
            ->check(CLI::Validator(
                [](std::string& s) {
                    return readVec(s) ? std::string() : "expects x,y,z, got '" + s + "'";
                },
                ""))
            ->group(kGroupCamera);
    };
    vec("--eye", cam.eye, "camera position (with --target)");
    vec("--target", cam.target, "point looked at (with --eye)");
    vec("--up", cam.up, "up direction");
    app->add_option_function<double>(
           "--fov", [&cam](const double& v) { cam.fov = v; },
           "vertical field of view in degrees (default " + showNumber(d.fovDegrees) + ")")
        ->type_name("DEG")
        ->check(CLI::Validator([](std::string& s) { return numberProblem(s, anyNumber()); }, ""))
        ->group(kGroupCamera);
    app->add_option_function<std::string>(
           "--size", [&cam](const std::string& s) { cam.size = readSize(s); },
           "image size in pixels (default " + std::to_string(d.width) + "x" +
               std::to_string(d.height) + ")")
        ->type_name("WxH")
        ->check(CLI::Validator(
            [](std::string& s) {
                return readSize(s)
                           ? std::string()
                           : "expects WxH, each a whole number in [1, 16384], got '" + s + "'";
            },
            ""))
        ->group(kGroupCamera);
}

/// Rendering options of view and run (and --spp, --error-scale of compare).
struct ViewArgs {
    RenderOptions render;
    std::optional<double> exposure;
};
inline void addRenderOptions(CLI::App* app, ViewArgs& v, bool all) {
    addNumber(app, "--spp", v.render.samples, "N", "samples per pixel, multi-jittered",
              wholeIn(1, 4096))
        ->group(kGroupRendering);
    addNumber(app, "--edge-spp", v.render.edgeSamples, "N",
              "samples per pixel, multi-jittered, in place of the --spp ones where those see "
              "different polygons or shaded values more than 5% apart (silhouettes, creases, "
              "contacts, sharp shadows); at most --spp: none",
              wholeIn(0, 4096))
        ->group(kGroupRendering);
    addNumber(app, "--error-scale", v.render.errorScale, "F",
              "error mode: relative error at the top of the colour bar", positive())
        ->group(kGroupRendering);
    if (!all) return;
    app->add_option_function<double>(
           "--exposure", [&v](const double& x) { v.exposure = x; },
           "PNG exposure in stops (default: the 99th percentile of the lit receivers maps to "
           "0.9)")
        ->type_name("STOPS")
        ->check(CLI::Validator([](std::string& s) { return numberProblem(s, anyNumber()); }, ""))
        ->group(kGroupRendering);
    addNumber(app, "--line-width", v.render.lineWidth, "PX", "wire mode: line width", positive())
        ->group(kGroupRendering);
    addFlag(app, "--no-legend", "no legend or colour bar", [&v] {
        v.render.legend = false;
    })->group(kGroupRendering);
}

}  // namespace dmesh::cli
