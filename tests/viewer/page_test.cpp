// The viewer page: the base64 and the data object io writes into it, and the template built into
// dmesh (three.js inlined as an import map of data: URLs around the place of the data).
#include "viewer/page.h"
#include "io/viewer_page.h"

#include <catch2/catch.hpp>
#include <sstream>
#include <string>

using namespace dmesh;

TEST_CASE("base64 of the RFC 4648 test vectors", "[page]") {
    CHECK(base64("") == "");
    CHECK(base64("f") == "Zg==");
    CHECK(base64("fo") == "Zm8=");
    CHECK(base64("foo") == "Zm9v");
    CHECK(base64("foob") == "Zm9vYg==");
    CHECK(base64("fooba") == "Zm9vYmE=");
    CHECK(base64("foobar") == "Zm9vYmFy");
    CHECK(base64(std::string("\xff\x00\x80\xfb", 4)) == "/wCA+w==");
}

TEST_CASE("the page data is one object that cannot end its script", "[page]") {
    PageData d;
    d.title = "a</script><b";
    d.camera = {{"eye", {1, 2, 3}}, {"fov", 40}, {"size", {64, 32}}};
    d.solutions.push_back({"uniform", "uniform mesh", "foo"});
    d.solutions.push_back({"discontinuity", "<dm>", std::string("\0\1", 2)});
    std::ostringstream out;
    writeViewerPage(out, "BEFORE ", " AFTER", d);
    CHECK(out.str() ==
          "BEFORE {\"title\":\"a\\u003c/script>\\u003cb\",\"camera\":{\"eye\":[1,2,3],\"fov\":40,"
          "\"size\":[64,32]},\"meshes\":[{\"name\":\"uniform\",\"label\":\"uniform mesh\","
          "\"glb\":\"Zm9v\"},{\"name\":\"discontinuity\",\"label\":\"\\u003cdm>\",\"glb\":"
          "\"AAE=\"}]} AFTER");
}

TEST_CASE("the built-in page template", "[page]") {
    const auto page = viewerPageTemplate();
    if (!page) {
        WARN("this dmesh was built without three.js: no page template");
        return;
    }
    CHECK(page->threeVersion == "0.187.0");
    // The data goes into a classic script before the page's module script.
    const std::string data = "<script>\nwindow.dmeshData = ";
    REQUIRE(page->before.size() > data.size());
    CHECK(page->before.compare(page->before.size() - data.size(), data.size(), data) == 0);
    CHECK(page->after.rfind(";\n</script>\n<script type=\"module\">", 0) == 0);
    // three.js in the import map, its licence in the head; no placeholder left.
    CHECK(page->before.find("<script type=\"importmap\">") != std::string::npos);
    CHECK(page->before.find("\"three\": \"data:text/javascript;base64,") != std::string::npos);
    CHECK(page->before.find("three.js 0.187.0") != std::string::npos);
    CHECK(page->before.find("The MIT License") != std::string::npos);
    for (const char* p : {"@THREE_LICENCE@", "@STYLE@", "@IMPORT_MAP@", "@SCRIPT@", "@DATA@"}) {
        CHECK(page->before.find(p) == std::string::npos);
        CHECK(page->after.find(p) == std::string::npos);
    }
    CHECK(page->before.size() + page->after.size() > 3000000);
}
