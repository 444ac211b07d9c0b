#include "json_output.h"

#include "console.h"

#include <iostream>

namespace cryptomatte::cli {

nlohmann::ordered_json frame_json(const SequenceFrame& frame) {
    return frame.frame ? nlohmann::ordered_json(*frame.frame) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json failure_json(const SequenceFrame& frame, const BatchSummary& summary) {
    std::string reason = "not run (fail-fast)";
    std::string code = "not-run";
    for (const FrameFailure& f : summary.failures)
        if (f.path == frame.path && f.frame == frame.frame) {
            reason = f.error.reason() + hint_text(f.error);
            code = f.code;
        }
    return {{"file", frame.path.string()}, {"frame", frame_json(frame)}, {"error", reason}, {"error_code", code}};
}

void print_files_json(const std::vector<SequenceFrame>& frames,
                      const std::vector<std::optional<nlohmann::ordered_json>>& results,
                      const BatchSummary& summary, nlohmann::ordered_json extra) {
    nlohmann::ordered_json files = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < frames.size(); ++i)
        files.push_back(results[i] ? *results[i] : failure_json(frames[i], summary));
    nlohmann::ordered_json out = {{"schema_version", kJsonSchemaVersion}, {"files", files}};
    if (extra.is_object())
        for (auto& [key, value] : extra.items()) out[key] = value;
    // Names and paths are bytes: invalid UTF-8 is shown as U+FFFD rather than failing the dump.
    std::cout << out.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << '\n';
}

nlohmann::ordered_json box_json(const Box& b) { return {b.xmin, b.ymin, b.xmax, b.ymax}; }

nlohmann::ordered_json accelerators_json(const std::vector<AcceleratorReport>& reports) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const AcceleratorReport& r : reports)
        list.push_back({{"accelerator", r.accelerator},
                        {"file", r.file},
                        {"used", r.used()},
                        {"decline", r.used() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.decline)},
                        {"detail", r.detail}});
    return list;
}

}  // namespace cryptomatte::cli
