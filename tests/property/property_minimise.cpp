// Shrinks a failing scene to a few faces: removes faces (in halves, quarters, ... single faces)
// as long as the scene still fails the property checks with a failure line containing TEXT.
// Each check runs in a child process (checkSceneIsolated), so that a crash or a hang can be
// minimised too.
//
//   property_minimise SCENE.obj OUT.obj [--match TEXT|crash|timeout] [--no-solve]
//                     [--timeout SECONDS]
//   property_minimise SCENE.obj --check [--no-solve]
//
// --match crash: the check dies of a signal (SIGSEGV, SIGABRT, ...); --match timeout: it takes
// longer than --timeout (default 120) seconds. Exit 0 with OUT.obj (+ .mtl) written; 1 on a bad
// command line; 2 if SCENE.obj does not fail. --check only checks SCENE.obj, in this process (to
// run it under a debugger), and prints the failures: exit 0 if it passes, 2 if not.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "io/scene_obj.h"
#include "property_checks.h"
#include "random_scene.h"

using namespace dmesh;

namespace {

/// The scene with only the faces `keep` (in order), unused positions and materials removed
/// (material 0 stays material 0).
Scene subset(const Scene& scene, const std::vector<size_t>& keep) {
    Scene out;
    out.path = scene.path;
    std::vector<char> usedPos(scene.positions.size(), 0), usedMat(scene.materials.size(), 0);
    usedMat[0] = 1;
    for (size_t f : keep) {
        for (int v : scene.faces[f].vertices) usedPos[size_t(v)] = 1;
        usedMat[size_t(scene.faces[f].material)] = 1;
    }
    std::vector<int> posIndex(scene.positions.size(), -1), matIndex(scene.materials.size(), -1);
    for (size_t v = 0; v < scene.positions.size(); ++v)
        if (usedPos[v]) {
            posIndex[v] = int(out.positions.size());
            out.positions.push_back(scene.positions[v]);
        }
    for (size_t m = 0; m < scene.materials.size(); ++m)
        if (usedMat[m]) {
            matIndex[m] = int(out.materials.size());
            out.materials.push_back(scene.materials[m]);
        }
    for (size_t f : keep) {
        Face face = scene.faces[f];
        for (int& v : face.vertices) v = posIndex[size_t(v)];
        face.material = matIndex[size_t(face.material)];
        out.faces.push_back(std::move(face));
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    std::string in, out, match;
    unsigned timeout = 120;
    bool checkOnly = false;
    property::CheckOptions options;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--match" && i + 1 < argc)
            match = argv[++i];
        else if (a == "--no-solve")
            options.solve = false;
        else if (a == "--check")
            checkOnly = true;
        else if (a == "--timeout" && i + 1 < argc)
            timeout = unsigned(std::strtoul(argv[++i], nullptr, 10));
        else if (in.empty())
            in = a;
        else if (out.empty())
            out = a;
        else
            in.clear(), i = argc;
    }
    if (checkOnly && !in.empty() && out.empty()) {  // one check, in this process (for gdb)
        Diagnostics diag;
        LoadOptions lo;
        lo.requireLight = false;
        const property::Outcome o = property::checkScene(loadScene(in, diag, lo), options);
        std::cout << in << ": " << (o.ok() ? "passes" : "fails:") << property::joined(o.failures)
                  << "\n";
        return o.ok() ? 0 : 2;
    }
    if (in.empty() || out.empty()) {
        std::cerr << "usage: property_minimise SCENE.obj OUT.obj [--match TEXT|crash|timeout]\n"
                     "                         [--no-solve] [--timeout SECONDS]\n"
                     "       property_minimise SCENE.obj --check [--no-solve]\n";
        return 1;
    }
    Diagnostics diag;
    LoadOptions lo;
    lo.requireLight = false;
    const Scene scene = loadScene(in, diag, lo);

    auto fails = [&](const Scene& s, std::vector<std::string>* lines) {
        const property::Outcome o = property::checkSceneIsolated(s, options, timeout);
        bool hit = false;
        for (const std::string& f : o.failures) hit = hit || f.find(match) != std::string::npos;
        if (hit && lines) *lines = o.failures;
        return hit;
    };

    std::vector<size_t> keep;
    for (size_t f = 0; f < scene.faces.size(); ++f) keep.push_back(f);
    std::vector<std::string> failures;
    if (!fails(scene, &failures)) {
        std::cerr << in << ": does not fail" << (match.empty() ? "" : " with '" + match + "'")
                  << "\n";
        return 2;
    }
    std::cerr << in << ": " << keep.size() << " faces, fails:" << property::joined(failures)
              << "\n";
    // ddmin on the face list: try removing each chunk; on success keep the chunk size.
    for (size_t chunk = keep.size() / 2; chunk >= 1;) {
        bool removed = false;
        for (size_t start = 0; start < keep.size();) {
            std::vector<size_t> trial(keep.begin(), keep.begin() + long(start));
            trial.insert(trial.end(), keep.begin() + long(std::min(keep.size(), start + chunk)),
                         keep.end());
            if (!trial.empty() && fails(subset(scene, trial), &failures)) {
                keep = trial;
                removed = true;
                std::cerr << "  " << keep.size() << " faces\n";
            } else {
                start += chunk;
            }
        }
        if (!removed) {
            if (chunk == 1) break;
            chunk /= 2;
        } else {
            chunk = std::min(chunk, std::max<size_t>(1, keep.size() / 2));
        }
    }
    const Scene small = subset(scene, keep);
    property::writeSceneObj(small, out,
                            "minimised by property_minimise from " + in + " (" +
                                std::to_string(scene.faces.size()) + " faces) to " +
                                std::to_string(small.faces.size()) +
                                " faces; fails:" + property::joined(failures));
    std::cerr << out << ": " << small.faces.size() << " faces, fails:" << property::joined(failures)
              << "\n";
    return 0;
}
