// cryptomatte diff A B: the mattes of two files (or sequences) compared name by name.
// Exit 0 within tolerance, 3 warn-level differences only, 1 fail-level differences, 4 a frame
// could not be compared, 2 usage (docs/cli.md).
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "json_output.h"

#include <cryptomatte/diff.h>
#include <cryptomatte/extract.h>

#include <fmt/format.h>

#include <algorithm>
#include <set>

namespace cryptomatte::cli {

namespace {

struct DiffCommandOptions {
    std::string a;
    std::string b;
    DiffOptions diff;
    std::string output;
    bool json = false;
    OpenOptions open;
    InputOptions input;
};

std::string pixel_text(const CoverageDiff& d) {
    return d.worst_pixel ? fmt::format(" at {},{}", d.worst_pixel->first, d.worst_pixel->second) : "";
}

std::string coverage_line(const CoverageDiff& d, const DiffThresholds& t) {
    // One count when the two thresholds are one (--warn equal to --fail): the same pixels.
    const std::string over_warn =
        t.warn == t.fail ? std::string()
                         : fmt::format(", {} ({:.4g}%) over {:g}", d.pixels_over_warn, d.percent_over_warn, t.warn);
    return fmt::format("    {:<4}  {}: max_abs {:.9g}{}; mean_abs {:.3g}; {} pixels ({:.4g}%) over {:g}{}; sums {:.9g} "
                       "and {:.9g}\n",
                       to_string(d.verdict), d.name, d.max_abs, pixel_text(d), d.mean_abs, d.pixels_over_fail,
                       d.percent_over_fail, t.fail, over_warn, d.sum_a, d.sum_b);
}

// The report as people read it: the verdict, then per type what differs.
std::string report_text(const DiffReport& r, const DiffThresholds& t) {
    std::string out = fmt::format("{} vs {}: {}\n", r.a.string(), r.b.string(), to_string(r.verdict));
    for (const TypeDiff& type : r.types) {
        out += fmt::format("  {}: {}, {} of {} names differ, over {}x{} pixels\n", type.type, to_string(type.verdict),
                           type.differing_names(), type.names.size(), type.region.width(), type.region.height());
        for (const CoverageDiff& d : type.names)
            if (d.verdict != DiffVerdict::Pass) out += coverage_line(d, t);
        if (type.totals.verdict != DiffVerdict::Pass) out += coverage_line(type.totals, t);
        if (!type.only_in_a.empty())
            out += fmt::format("    only in {}: {}\n", r.a.string(), fmt::join(type.only_in_a, ", "));
        if (!type.only_in_b.empty())
            out += fmt::format("    only in {}: {}\n", r.b.string(), fmt::join(type.only_in_b, ", "));
        for (const ManifestDifference& m : type.manifest_differences)
            out += fmt::format("    manifest difference: {} is {} in {}, {} in {}\n", m.name, id_to_hex(m.id_a),
                               r.a.string(), id_to_hex(m.id_b), r.b.string());
        for (const StructureDifference& s : type.structure)
            out += fmt::format("    structure (no failure): {}: {} / {}\n", s.what, s.a, s.b);
    }
    if (!r.types_only_in_a.empty())
        out += fmt::format("  types only in {}: {}\n", r.a.string(), fmt::join(r.types_only_in_a, ", "));
    if (!r.types_only_in_b.empty())
        out += fmt::format("  types only in {}: {}\n", r.b.string(), fmt::join(r.types_only_in_b, ", "));
    return out;
}

// The frames to compare and B's path for each: a sequence on either side gives the union of
// the frames on disk of both (or --frames), so a frame missing on one side fails, never vanishes.
struct Pairs {
    std::vector<SequenceFrame> frames;  // A's paths
    SequencePattern b;
    bool any_sequence = false;
};

Pairs pair_inputs(const DiffCommandOptions& o) {
    const SequencePattern a = SequencePattern::for_input(o.a);
    Pairs pairs{{}, SequencePattern::for_input(o.b), a.is_sequence() || SequencePattern::for_input(o.b).is_sequence()};
    if (!pairs.any_sequence) {
        if (!o.input.frames.empty()) throw UsageError("--frames needs a sequence pattern for A or B");
        pairs.frames.push_back({std::nullopt, a.path_for(0)});
        return pairs;
    }
    std::vector<int> frames;
    if (!o.input.frames.empty()) {
        frames = FrameRange::parse(o.input.frames).frames();
    } else {
        std::optional<Error> first_error;
        for (const SequencePattern* p : {&a, static_cast<const SequencePattern*>(&pairs.b)}) {
            if (!p->is_sequence()) continue;
            try {
                const FrameRange found = discover_frames(*p);
                frames.insert(frames.end(), found.frames().begin(), found.frames().end());
            } catch (const Error& e) {
                if (!first_error) first_error = e;
            }
        }
        if (frames.empty() && first_error) throw *first_error;
        frames = FrameRange::of(frames).frames();
    }
    for (int f : frames) pairs.frames.push_back({f, a.path_for(f)});
    return pairs;
}

struct Compared {
    DiffVerdict verdict = DiffVerdict::Pass;
    nlohmann::ordered_json json;
};

// The options and flags of `diff`, into `o`.
CLI::App* add_diff_options(CLI::App& app, DiffCommandOptions& o) {
    CLI::App* cmd = app.add_subcommand(
        "diff", "Compare the mattes of two files or sequences name by name (exit 0 pass, 3 warn, 1 fail)");
    cmd->add_option("A", o.a, "Cryptomatte EXR or sequence pattern")->required();
    cmd->add_option("B", o.b, "Cryptomatte EXR or sequence pattern to compare with")->required();
    cmd->add_option("-l,--layer,--type", o.diff.type, "Compare only this Cryptomatte type (default: every type both hold)");
    cmd->add_option("-s,--select", o.diff.selection,
                    "Compare only the names this matte list selects (docs/matte-list.md)");
    DiffThresholds& t = o.diff.thresholds;
    cmd->add_option("--warn", t.warn, "Warn threshold: a pixel's absolute coverage difference")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    cmd->add_option("--fail", t.fail, "Failure threshold: a pixel's absolute coverage difference")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    cmd->add_option("--warnpercent", t.warn_percent, "Allow this percentage of pixels over --warn")
        ->check(CLI::Range(0.0, 100.0))
        ->capture_default_str();
    cmd->add_option("--failpercent", t.fail_percent, "Allow this percentage of pixels over --fail")
        ->check(CLI::Range(0.0, 100.0))
        ->capture_default_str();
    cmd->add_option("--hardwarn", t.hard_warn, "Warn if any one pixel differs by more (default: infinity)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--hardfail", t.hard_fail, "Fail if any one pixel differs by more (default: infinity)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--json", o.json, "Print JSON (schema in docs/cli.md)");
    cmd->add_option("-o,--output", o.output,
                    "Diff image: max_abs and the name index per pixel (.exr, .tif; .png: max_abs only); with "
                    "{name}, one file per differing name");
    add_open_options(cmd, o.open);
    add_input_options(cmd, o.input);
    return cmd;
}

// One pair of frames compared: the report printed (or kept as JSON) and the diff image written.
Compared compare_frame(const DiffCommandOptions& o, const Pairs& pairs, const std::filesystem::path& output,
                       bool per_name, FrameContext& context) {
    const std::filesystem::path b_path = context.input.frame ? pairs.b.path_for(*context.input.frame)
                                                             : pairs.b.path_for(0);
    const CryptomatteFile a = context.open(o.open);
    OpenOptions b_options = o.open;
    b_options.threads = context.threads;
    const CryptomatteFile b = CryptomatteFile::open(b_path, b_options);
    DiffOptions diff_options = o.diff;
    diff_options.image = !o.output.empty() && !per_name;
    const DiffReport report = diff(a, b, diff_options, context.threads);
    context.warn(report.warnings);  // before any output: --strict makes them errors
    std::vector<std::filesystem::path> written;
    if (!o.output.empty()) written = write_diff(a, b, report, output, {}, context.threads);
    Compared compared{report.verdict, {}};
    if (o.json) {
        compared.json = {{"file", a.path().string()}, {"frame", frame_json(context.input)}};
        const nlohmann::ordered_json fields = nlohmann::ordered_json::parse(to_json(report));
        for (const auto& [key, value] : fields.items()) compared.json[key] = value;
        std::vector<std::string> files;
        for (const auto& p : written) files.push_back(p.string());
        compared.json["outputs"] = files;
    } else {
        std::string text = report_text(report, o.diff.thresholds);
        if (per_name && written.empty()) text += "  no name differs: no diff image written\n";
        for (const auto& p : written) text += fmt::format("  wrote {}\n", p.string());
        context.out(text);
    }
    return compared;
}

// The verdict over every frame: the summary printed, and the exit code.
int finish_diff(const DiffCommandOptions& o, const Inputs& inputs, const BatchResult<Compared>& batch) {
    std::size_t counts[3] = {0, 0, 0};
    DiffVerdict overall = DiffVerdict::Pass;
    std::vector<std::optional<nlohmann::ordered_json>> results;
    for (const auto& r : batch.results) {
        if (r) {
            ++counts[static_cast<int>(r->verdict)];
            overall = std::max(overall, r->verdict);
            results.emplace_back(r->json);
        } else {
            results.emplace_back();
        }
    }
    if (o.json) {
        print_files_json(inputs.frames, results, batch.summary,
                         {{"verdict", batch.summary.ok() ? to_string(overall) : "error"},
                          {"summary",
                           {{"pass", counts[0]}, {"warn", counts[1]}, {"fail", counts[2]},
                            {"errors", batch.summary.failures.size() + batch.summary.not_run}}}});
    } else if (inputs.frames.size() > 1) {
        fmt::print("{} frames: {} pass, {} warn, {} fail, {} not compared\n", inputs.frames.size(), counts[0],
                   counts[1], counts[2], batch.summary.failures.size() + batch.summary.not_run);
    }
    if (!batch.summary.ok()) return static_cast<int>(kNotCompared);
    if (overall == DiffVerdict::Fail) return static_cast<int>(kFailure);
    if (overall == DiffVerdict::Warn) return static_cast<int>(kWarningsOnly);
    return static_cast<int>(kSuccess);
}

}  // namespace

Command add_diff_command(CLI::App& app) {
    auto options = std::make_shared<DiffCommandOptions>();
    CLI::App* cmd = add_diff_options(app, *options);
    return {cmd, [options] {
        const DiffCommandOptions& o = *options;
        const bool per_name = !o.output.empty() && is_per_channel_pattern(o.output);
        if (!o.output.empty()) check_output_option(o.output, "diff", {1});
        std::optional<Pairs> paired;
        try {
            paired = pair_inputs(o);
        } catch (const Error& e) {  // no frame to compare (a pattern matching nothing)
            print_error(e);
            return static_cast<int>(kNotCompared);
        }
        const Pairs& pairs = *paired;
        const Inputs inputs{pairs.frames, pairs.any_sequence};
        std::vector<std::filesystem::path> outputs(inputs.frames.size());
        if (!o.output.empty()) {
            try {
                outputs = resolve_outputs(o.output, inputs);
            } catch (const Error& e) {  // -o without a frame token for a sequence, or an input
                throw UsageError(e);
            }
        }
        const auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            return compare_frame(o, pairs, outputs[context.index], per_name, context);
        }, batch_options(o.input, inputs, "diff"));
        return finish_diff(o, inputs, batch);
    }};
}

}  // namespace cryptomatte::cli
