#include "study/leak_compare.h"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace dmesh {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}
}  // namespace

CompareResult compareScene(const Scene& scene, const CompareOptions& opt, Diagnostics& diag,
                           const pipeline::Hooks& hooks, const ProgressFn& progress) {
    CompareResult r;
    auto say = [&](const std::string& s) {
        if (hooks.log) hooks.log(s);
    };
    r.discontinuity = pipeline::run(scene, opt.run, diag, progress, hooks);
    const pipeline::RunResult& dm = r.discontinuity;
    r.interreflection = opt.run.solve.maxBounces > 0;
    r.discontinuityEntry.name = "discontinuity";
    r.discontinuityEntry.secondsMesh = dm.seconds.mesh;  // a posteriori refinement included
    r.discontinuityEntry.secondsSolve = dm.seconds.solve;
    r.discontinuityEntry.nodes = long(dm.mesh.nodes.size());
    r.discontinuityEntry.triangles = long(dm.mesh.triangles.size());
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "discontinuity mesh: %ld nodes, %ld triangles (%.2f s + solve %.2f s)",
                  r.discontinuityEntry.nodes, r.discontinuityEntry.triangles,
                  r.discontinuityEntry.secondsMesh, r.discontinuityEntry.secondsSolve);
    say(buf);

    std::vector<DiscontinuityMesh> uniforms;
    std::vector<Solution> uniformSolutions;
    for (double budget : opt.budgets) {
        CompareEntry e;
        char name[64];
        std::snprintf(name, sizeof name, budget == 1 ? "uniform" : "uniform x%g", budget);
        e.name = name;
        e.budget = budget;
        auto t0 = Clock::now();
        UniformMeshOptions uo;
        uo.targetNodes = std::max(1L, std::lround(budget * r.discontinuityEntry.nodes));
        DiscontinuityMesh u = uniformMesh(scene, uo, diag, &e.elementSize);
        e.secondsMesh = since(t0);
        t0 = Clock::now();
        if (progress) progress("uniform mesh", 1.0);
        Solution s = solveRadiosity(u, opt.run.solve, diag, progress);
        e.secondsSolve = since(t0);
        e.nodes = long(u.nodes.size());
        e.triangles = long(u.triangles.size());
        std::snprintf(buf, sizeof buf, "%s mesh: %ld nodes, %ld triangles (%.2f s + solve %.2f s)",
                      e.name.c_str(), e.nodes, e.triangles, e.secondsMesh, e.secondsSolve);
        say(buf);
        r.uniformEntries.push_back(e);
        uniforms.push_back(std::move(u));
        uniformSolutions.push_back(std::move(s));
    }
    // The samples: at least the per-element minimum of the finer mesh at the first budget.
    long elements = r.discontinuityEntry.triangles;
    if (!r.uniformEntries.empty()) elements = std::max(elements, r.uniformEntries[0].triangles);
    const auto t0 = Clock::now();
    r.reference =
        referenceSamples(dm.mesh, dm.solution, opt.run.solve.maxBounces > 0, elements, opt.metrics);
    std::snprintf(buf, sizeof buf,
                  "reference: %zu samples, %lld exact direct-light evaluations (%.2f s)",
                  r.reference.samples.size(), (long long)r.reference.backprojections, since(t0));
    say(buf);
    // The shadow leak band: one element of the uniform mesh at the first budget.
    if (!r.uniformEntries.empty())
        markShadowBand(r.reference, r.uniformEntries[0].elementSize, opt.metrics);
    r.discontinuityEntry.metrics =
        measureMesh(dm.mesh, dm.solution.radiosity, r.reference, opt.metrics);
    for (size_t i = 0; i < uniforms.size(); ++i)
        r.uniformEntries[i].metrics =
            measureMesh(uniforms[i], uniformSolutions[i].radiosity, r.reference, opt.metrics);
    if (!uniforms.empty()) {
        r.uniform = std::move(uniforms[0]);
        r.uniformSolution = std::move(uniformSolutions[0]);
    }
    return r;
}

}  // namespace dmesh
