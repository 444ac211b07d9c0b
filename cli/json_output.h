// JSON pieces every --json command shares, so the schemas stay alike (docs/cli.md).
#pragma once

#include "batch.h"

#include <nlohmann/json.hpp>

#include <cryptomatte/accelerators.h>
#include <cryptomatte/image.h>
#include <cryptomatte/sequence.h>

namespace cryptomatte::cli {

// The frame number, or null for a single file.
nlohmann::ordered_json frame_json(const SequenceFrame& frame);
// {"file", "frame", "error"} for a frame that failed.
nlohmann::ordered_json failure_json(const SequenceFrame& frame, const BatchSummary& summary);
nlohmann::ordered_json box_json(const Box& box);
// [{"accelerator", "file", "used", "decline", "detail"}, ...]: which fast paths a frame took.
nlohmann::ordered_json accelerators_json(const std::vector<AcceleratorReport>& reports);

// The version of every --json schema; raised only when a field changes meaning (fields are
// only ever added).
inline constexpr int kJsonSchemaVersion = 1;

// Prints {"schema_version": 1, "files": [...]} to stdout: each frame's result, or its failure, in frame order.
void print_files_json(const std::vector<SequenceFrame>& frames,
                      const std::vector<std::optional<nlohmann::ordered_json>>& results,
                      const BatchSummary& summary, nlohmann::ordered_json extra = {});

}  // namespace cryptomatte::cli
