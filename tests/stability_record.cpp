// stability_record: renders every case of tests/support/stability.h against its committed
// reference and writes the errors to a JSON file (tests/data/references/stability_recorded.json,
// through tools/accuracy/record-stability.sh), with the margins tests/stability_test.cpp allows.
// The numbers are never typed by hand: re-record after a deliberate change of the method.
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "gpu/context.h"
#include "scene/json_output.h"
#include "stability.h"

using namespace stepmap;

namespace {
int fail(const std::string& message) {
    std::fprintf(stderr, "stability_record: error: %s\n", message.c_str());
    return 1;
}
} // namespace

int main(int argc, char** argv) {
    if (argc != 2 || std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help") {
        std::fprintf(stderr, "usage: stability_record OUT.json\n");
        return argc == 2 ? 0 : 2;
    }
    auto ctx = gpu::createContext(gpu::ContextOptions{});
    if (!ctx) return fail(ctx.error().message);
    nlohmann::json cases = nlohmann::json::object();
    int code = 0;
    for (const test::StabilityCase& c : test::stabilityCases()) {
        auto scene = test::loadReferenceScene(c.scene, c.resolution, test::calibrationByName(c.calibration));
        auto ref = test::loadReferenceImage(c.scene);
        if (!scene || !ref) {
            code = fail(c.scene + ": " + (!scene ? scene.error().message : ref.error().message));
            break;
        }
        auto result = test::renderScene(**ctx, *scene);
        if (!result) {
            code = fail(test::caseKey(c) + ": " + result.error().message);
            break;
        }
        test::ReferenceMetrics m = test::compareToReference(*ref, result->rgba);
        cases[test::caseKey(c)] = {{"rel_mse", m.relMse}, {"ratio", m.ratio}, {"mean_test", m.meanTest},
                                   {"mean_reference", m.meanReference}, {"pixels", m.pixels}};
        std::fprintf(stderr, "%-40s relMSE %.5g  mean %.5g / reference %.5g = %.4f\n", test::caseKey(c).c_str(), m.relMse,
                     m.meanTest, m.meanReference, m.ratio);
    }
    std::string device = (*ctx)->properties.deviceName;
    gpu::destroyContext(*ctx);
    if (code) return code;
    nlohmann::json doc = {
        {"_doc", "Written by tests/stability_record (tools/accuracy/record-stability.sh); do not edit. "
                 "tests/stability_test.cpp fails when a case's relMSE exceeds rel_mse * (1 + margin.rel_mse) + "
                 "margin.rel_mse_abs, or its mean radiance ratio (stepmap / reference) moves by more than "
                 "margin.ratio * ratio."},
        {"device", device},
        {"margin", {{"rel_mse", 0.05}, {"rel_mse_abs", 1e-6}, {"ratio", 0.02}}},
        {"cases", cases}};
    Status s = writeJsonFile(argv[1], doc);
    if (!s) return fail(s.error().message);
    std::fprintf(stderr, "stability_record: wrote %s (%zu cases)\n", argv[1], cases.size());
    return 0;
}
