// cryptomatte lint FILE...: graded findings; exit 0 clean, 3 warnings only, 1 errors.
#include "commands.h"
#include "console.h"
#include "inputs.h"
#include "json_output.h"

#include <cryptomatte/lint.h>

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace cryptomatte::cli {

namespace {


// The key "layer" holds the type's name: kept for the scripts that read it (docs/cli.md).
nlohmann::ordered_json finding_json(const Finding& f) {
    return {{"severity", to_string(f.severity)}, {"code", f.code}, {"layer", f.type}, {"message", f.message}};
}

std::string finding_text(const std::string& file, const Finding& f) {
    return fmt::format("{}: {}{}: {} [{}]\n", file, f.type.empty() ? "" : f.type + ": ",
                       to_string(f.severity), f.message, f.code);
}

}  // namespace

Command add_lint_command(CLI::App& app) {
    struct Options {
        std::vector<std::string> files;
        bool json = false;
        LintOptions lint;
        InputOptions input;
    };
    auto options = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "lint", "Validate files; exit 0 clean, 3 warnings only, 1 errors (docs/cli.md)");
    cmd->add_option("FILE", options->files, "Cryptomatte EXRs or sequence patterns")->required();
    cmd->add_flag("--json", options->json, "Print JSON (schema in docs/cli.md)");
    cmd->add_option("--ignore", options->lint.ignore, "Leave out findings with this code (repeatable)");
    cmd->add_option("--coverage-tolerance", options->lint.coverage_tolerance,
                    "How far above 1 coverage may sum before coverage-above-one (Blender: 0.2)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    add_input_options(cmd, options->input);

    return {cmd, [options] {
        const Inputs inputs = resolve_inputs(options->files, options->input, false);  // its own finding
        options->lint.strict = options->input.strict;
        struct Linted {
            std::vector<Finding> findings;
            std::map<std::string, std::size_t> ranks;
        };
        BatchOptions batch_opts = batch_options(options->input, inputs, "lint");
        auto batch = run_batch(inputs.frames, [&](FrameContext& context) {
            const CryptomatteFile file = context.open();
            Linted linted{lint_file(file, options->lint, context.threads), {}};
            for (const CryptomatteType& t : file.types()) linted.ranks[t.name()] = t.rank_count();
            if (!options->json) {
                std::string text;
                bool clean = true;
                for (const Finding& f : linted.findings) {
                    text += finding_text(context.input.path.string(), f);
                    clean = clean && f.severity == Severity::Info;
                }
                // Infos are said, and do not stop a file from being clean.
                if (clean) text += fmt::format("{}: clean\n", context.input.path.string());
                context.out(text);
            }
            return linted;
        }, batch_opts);

        // Across each sequence: rank counts that change between frames.
        std::vector<int> frames;
        std::vector<std::map<std::string, std::size_t>> ranks;
        for (std::size_t i = 0; i < inputs.frames.size(); ++i)
            if (batch.results[i] && inputs.frames[i].frame) {
                frames.push_back(*inputs.frames[i].frame);
                ranks.push_back(batch.results[i]->ranks);
            }
        std::vector<Finding> across = lint_rank_counts(frames, ranks);
        // Frames of a sequence on disk with gaps; with --frames, a missing frame already fails.
        if (inputs.any_sequence && options->input.frames.empty() && options->files.size() == 1) {
            std::vector<int> found;
            for (const SequenceFrame& f : inputs.frames)
                if (f.frame) found.push_back(*f.frame);
            for (Finding& f : lint_missing_frames(found))
                if (std::find(options->lint.ignore.begin(), options->lint.ignore.end(), f.code) == options->lint.ignore.end())
                    across.push_back(std::move(f));
        }

        std::size_t counts[3] = {0, 0, 0};
        std::vector<std::optional<nlohmann::ordered_json>> results;
        for (std::size_t i = 0; i < inputs.frames.size(); ++i) {
            if (!batch.results[i]) {
                results.emplace_back();
                continue;
            }
            nlohmann::ordered_json findings = nlohmann::ordered_json::array();
            for (const Finding& f : batch.results[i]->findings) {
                ++counts[static_cast<int>(f.severity)];
                findings.push_back(finding_json(f));
            }
            results.push_back(nlohmann::ordered_json{{"file", inputs.frames[i].path.string()},
                                                     {"frame", frame_json(inputs.frames[i])},
                                                     {"findings", findings}});
        }
        nlohmann::ordered_json sequence = nlohmann::ordered_json::array();
        for (const Finding& f : across) {
            ++counts[static_cast<int>(f.severity)];
            sequence.push_back(finding_json(f));
            if (!options->json) fmt::print("{}", finding_text(options->files.front(), f));
        }
        counts[static_cast<int>(Severity::Error)] += batch.summary.failures.size();
        if (options->json)
            print_files_json(inputs.frames, results, batch.summary,
                             {{"sequence", sequence},
                              {"summary", {{"errors", counts[2]}, {"warnings", counts[1]}, {"infos", counts[0]}}}});
        if (counts[2] > 0 || !batch.summary.ok()) return static_cast<int>(kFailure);
        if (counts[1] > 0) return options->input.strict ? static_cast<int>(kFailure) : kWarningsOnly;
        return static_cast<int>(kSuccess);
    }};
}

}  // namespace cryptomatte::cli
