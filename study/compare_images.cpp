#include "study/compare_images.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

namespace dmesh {

namespace {

/// Copies `src` into `dst` with its top-left corner at (x, y).
void blit(Image& dst, const Image& src, int x, int y) {
    for (int j = 0; j < src.height; ++j)
        for (int i = 0; i < src.width; ++i)
            if (x + i < dst.width && y + j < dst.height) dst.at(x + i, y + j) = src.at(i, j);
}

void drawLine(Image& img, double x0, double y0, double x1, double y1, Rgb c, int width) {
    const int steps = int(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
    for (int s = 0; s <= steps; ++s) {
        const double t = double(s) / steps;
        fillRect(img, int(x0 + t * (x1 - x0)) - width / 2, int(y0 + t * (y1 - y0)) - width / 2,
                 width, width, c);
    }
}

/// Draws `text` in white on a black box at the bottom-left corner of the tile at x.
void labelTile(Image& side, int x, int H, int sc, const char* text) {
    fillRect(side, x, H - textHeight(sc) - 6 * sc, textWidth(text, sc) + 8 * sc,
             textHeight(sc) + 6 * sc, {0, 0, 0});
    drawText(side, x + 4 * sc, H - textHeight(sc) - 3 * sc, text, {1, 1, 1}, sc);
}

}  // namespace

Image errorPlot(const CompareResult& r, const std::string& title) {
    const int W = 640, H = 420, left = 80, right = 20, top = 40, bottom = 60;
    Image img(W, H, {1, 1, 1});
    std::vector<std::pair<double, double>> pts;
    for (const auto& e : r.uniformEntries) pts.push_back({double(e.nodes), e.metrics.all.l1});
    const auto& d = r.discontinuityEntry;
    double xmin = d.nodes, xmax = d.nodes, ymin = d.metrics.all.l1, ymax = d.metrics.all.l1;
    for (const auto& [x, y] : pts) {
        xmin = std::min(xmin, x), xmax = std::max(xmax, x);
        ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    }
    const double lx0 = std::floor(std::log10(xmin)), lx1 = std::ceil(std::log10(xmax) + 1e-9);
    const double ly0 = std::floor(std::log10(std::max(ymin, 1e-12))),
                 ly1 = std::ceil(std::log10(std::max(ymax, 1e-12)) + 1e-9);
    auto X = [&](double x) {
        return left + (std::log10(x) - lx0) / std::max(1e-9, lx1 - lx0) * (W - left - right);
    };
    auto Y = [&](double y) {
        return H - bottom -
               (std::log10(std::max(y, 1e-12)) - ly0) / std::max(1e-9, ly1 - ly0) *
                   (H - top - bottom);
    };
    const Rgb black{0, 0, 0}, grey{0.8f, 0.8f, 0.8f}, blue{0.1f, 0.3f, 0.9f},
        red{0.85f, 0.1f, 0.1f};
    for (double e = lx0; e <= lx1 + 1e-9; ++e) {
        drawLine(img, X(std::pow(10, e)), top, X(std::pow(10, e)), H - bottom, grey, 1);
        char b[16];
        std::snprintf(b, sizeof b, "1e%d", int(e));
        drawText(img, int(X(std::pow(10, e))) - textWidth(b) / 2, H - bottom + 6, b, black);
    }
    for (double e = ly0; e <= ly1 + 1e-9; ++e) {
        drawLine(img, left, Y(std::pow(10, e)), W - right, Y(std::pow(10, e)), grey, 1);
        char b[16];
        std::snprintf(b, sizeof b, "1e%d", int(e));
        drawText(img, left - textWidth(b) - 6, int(Y(std::pow(10, e))) - 3, b, black);
    }
    drawLine(img, left, H - bottom, W - right, H - bottom, black, 1);
    drawLine(img, left, top, left, H - bottom, black, 1);
    for (size_t i = 0; i + 1 < pts.size(); ++i)
        drawLine(img, X(pts[i].first), Y(pts[i].second), X(pts[i + 1].first), Y(pts[i + 1].second),
                 blue, 2);
    for (const auto& [x, y] : pts) fillRect(img, int(X(x)) - 4, int(Y(y)) - 4, 9, 9, blue);
    fillRect(img, int(X(d.nodes)) - 5, int(Y(d.metrics.all.l1)) - 5, 11, 11, red);
    drawText(img, left, 4, title, black, 2);
    drawText(img, (W - textWidth("nodes")) / 2, H - 24, "nodes", black);
    drawText(img, 8, top - 12, "relative L1 error", black);
    fillRect(img, W - 220, top + 10, 9, 9, blue);
    drawText(img, W - 205, top + 11, "uniform mesh", black);
    fillRect(img, W - 220, top + 26, 9, 9, red);
    drawText(img, W - 205, top + 27, "discontinuity mesh", black);
    return img;
}

CompareImages compareImages(const CompareResult& r, const RenderOptions& render,
                            const std::string& title) {
    const pipeline::Images& dm = r.discontinuity.images;
    const Camera& camera = r.discontinuity.camera;
    CompareImages out;
    const SceneView uview(r.uniform, r.uniformSolution.radiosity, r.uniformSolution.irradiance);
    RenderOptions ro = render;
    ro.mode = RenderMode::Shaded;
    const Image uShaded = uview.render(camera, ro);
    out.errorUniform = errorImage(uShaded, dm.reference, ro.errorScale, true);
    out.errorDiscontinuity = dm.error;
    ro.mode = RenderMode::Wire;
    ro.autoExposure = false;
    ro.exposure = dm.exposure;
    const Image uWire = uview.render(camera, ro);
    const int W = camera.width, H = camera.height;
    Image& side = out.sideBySide = Image(3 * W, 2 * H);
    blit(side, exposeForDisplay(uShaded, dm.exposure), 0, 0);
    blit(side, exposeForDisplay(dm.shaded, dm.exposure), W, 0);
    blit(side, exposeForDisplay(dm.reference, dm.exposure), 2 * W, 0);
    blit(side, uWire, 0, H);
    blit(side, dm.wire, W, H);
    const int sc = std::max(1, (std::min(W, H) + 300) / 600);
    char label[160];
    std::snprintf(label, sizeof label, "uniform, %ld nodes", r.uniformEntries.front().nodes);
    labelTile(side, 0, H, sc, label);
    std::snprintf(label, sizeof label, "discontinuity, %ld nodes", r.discontinuityEntry.nodes);
    labelTile(side, W, H, sc, label);
    labelTile(side, 2 * W, H, sc,
              r.interreflection ? "reference: exact direct + indirect" : "reference: exact direct");
    if (r.uniformEntries.size() > 1) out.errorVsNodes = errorPlot(r, title);
    return out;
}

}  // namespace dmesh
