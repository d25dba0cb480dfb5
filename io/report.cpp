#include "io/report.h"

namespace dmesh {

void writeReport(std::ostream& out, const nlohmann::ordered_json& report) {
    out << report.dump(2) << "\n";
}

void writeReport(AtomicFiles& files, const std::string& path,
                 const nlohmann::ordered_json& report) {
    writeReport(files.open(path), report);
}

void writeReport(const std::string& path, const nlohmann::ordered_json& report) {
    AtomicFiles files;
    writeReport(files, path, report);
    files.commit();
}

}  // namespace dmesh
