// Rewriting Cryptomatte files (cryptomatte/rewrite.h, repack.h, merge.h): prune, repack and merge,
// as the commands of those names run them.
#include "bindings.h"

#include <cryptomatte/merge.h>
#include <cryptomatte/repack.h>
#include <cryptomatte/rewrite.h>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <optional>

namespace cryptomatte::python {

namespace {

// What a rewrite did to one type, as repack and merge return it.
py::dict rewritten_type(const RepackedType& t) {
    py::object worst = py::none();
    if (t.dropped_id_max_at) worst = py::make_tuple(t.dropped_id_max_at->first, t.dropped_id_max_at->second);
    return py::dict(py::arg("type") = t.type, py::arg("name") = t.name, py::arg("ranks_in") = t.ranks_in,
                    py::arg("ranks_out") = t.ranks_out, py::arg("reordered_pixels") = t.reordered_pixels,
                    py::arg("names") = t.names,
                    py::arg("sidecar") = t.sidecar.empty() ? py::object(py::none()) : py::object(py::str(t.sidecar.string())),
                    py::arg("dropped_coverage") = t.dropped_coverage, py::arg("dropped_pixels") = t.dropped_pixels,
                    py::arg("dropped_pixel_max") = t.dropped_pixel_max, py::arg("dropped_id_max") = t.dropped_id_max,
                    py::arg("dropped_id_max_at") = worst, py::arg("dropped_non_finite") = t.dropped_non_finite);
}

}  // namespace

void bind_rewrite(py::module_& m) {
    m.def(
        "prune",
        [](const std::vector<std::filesystem::path>& inputs, const std::vector<std::filesystem::path>& outputs,
           const std::string& type, int threads) {
            check_rewrite_outputs(inputs, outputs);
            std::vector<std::vector<PrunedType>> pruned;
            {
                py::gil_scoped_release release;
                // The union over every frame first, then each frame written with it.
                std::map<std::string, IdSet> held;
                OpenOptions open;
                open.threads = threads;
                for (const std::filesystem::path& input : inputs) {
                    const CryptomatteFile file = CryptomatteFile::open(input, open);
                    for (const CryptomatteType* t : prunable_types(file, type))
                        held[t->metadata.key].merge(held_ids(file, *t, threads));
                }
                for (std::size_t i = 0; i < inputs.size(); ++i)
                    pruned.push_back(prune_frame(CryptomatteFile::open(inputs[i], open), outputs[i], held, type, inputs));
            }
            py::list result;
            for (std::size_t i = 0; i < pruned.size(); ++i) {
                py::list types;
                for (const PrunedType& p : pruned[i])
                    types.append(py::dict(py::arg("type") = p.type, py::arg("names") = p.names, py::arg("kept") = p.kept,
                                          py::arg("dropped") = p.names - p.kept));
                result.append(py::dict(py::arg("output") = outputs[i].string(), py::arg("types") = types));
            }
            return result;
        },
        py::arg("inputs"), py::arg("outputs"), py::arg("type") = "", py::arg("threads") = 0,
        "Writes each input (one file, or a sequence's frames) to its output with every type's manifest "
        "keeping only the names some pixel of any input holds (one manifest for a sequence); every other "
        "byte is copied as it is. `type`: prune only this type. Returns, per output, "
        "{'output', 'types': [{'type', 'names', 'kept', 'dropped'}]}. Raises cryptomatte.Error before "
        "anything is written for outputs that are not one .exr per input, alike, or an input, and for "
        "what `cryptomatte prune` refuses (missing chunks, half-float ranks, an unreadable manifest).");

    m.def(
        "repack",
        [](const std::filesystem::path& input, const std::filesystem::path& output, const std::string& type,
           bool sidecar, const std::string& preview, bool nuke_names, int ranks, const std::string& compression,
           int threads) {
            RepackOptions options;
            options.type = type;
            options.sidecar_manifests = sidecar;
            const std::optional<PreviewChoice> choice = parse_preview_choice(preview);
            if (!choice) throw Error(output.string(), {}, "preview must be 'keep', 'drop' or 'make', not '" + preview + "'");
            options.preview = *choice;
            options.nuke_names = nuke_names;
            options.ranks = ranks;
            options.compression = compression;
            RepackResult result;
            {
                py::gil_scoped_release release;
                OpenOptions open;
                open.threads = threads;
                result = repack(CryptomatteFile::open(input, open), output, options, threads);
            }
            py::list types;
            for (const RepackedType& t : result.types) types.append(rewritten_type(t));
            return py::dict(py::arg("output") = output.string(), py::arg("compression") = result.compression,
                            py::arg("channels") = result.channels, py::arg("parts_in") = result.parts_in,
                            py::arg("types") = types);
        },
        py::arg("input"), py::arg("output"), py::arg("type") = "", py::arg("sidecar") = false,
        py::arg("preview") = "keep", py::arg("nuke_names") = false, py::arg("ranks") = 0,
        py::arg("compression") = "", py::arg("threads") = 0,
        "Writes `input` to `output` in the form every host reads, as `cryptomatte repack` does: one part, "
        "float ranks <Type>NN.RGBA sorted in every pixel, the manifest embedded (or a sidecar with "
        "`sidecar`); every other channel and attribute unchanged. `type`: repack only this type; "
        "`preview`: 'keep', 'drop' or 'make'; `ranks`: keep the top N; `compression`: a lossless one "
        "(default the input's). Returns {'output', 'compression', 'channels', 'parts_in', 'types': "
        "[{'type', 'name', 'ranks_in', 'ranks_out', 'reordered_pixels', 'names', 'sidecar', "
        "'dropped_coverage', 'dropped_pixels', 'dropped_pixel_max', 'dropped_id_max', "
        "'dropped_id_max_at'}]}. Raises cryptomatte.Error, having written nothing, for what repack "
        "refuses (half-float or lossy ranks, deep or mip-mapped parts, a lossy compression, the input "
        "as output).");

    m.def(
        "merge",
        [](const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& output, const std::string& mode,
           const std::optional<std::filesystem::path>& beauty, const std::string& type, int ranks, bool sidecar,
           const std::string& preview, const std::string& compression, int threads) {
            MergeOptions options;
            const std::optional<MergeMode> chosen = parse_merge_mode(mode);
            if (!chosen) throw Error(output.string(), {}, "mode must be 'objects' or 'tiles', not '" + mode + "'");
            options.mode = *chosen;
            if (preview != "drop" && preview != "make")
                throw Error(output.string(), {}, "preview must be 'drop' or 'make', not '" + preview + "'");
            options.preview = *parse_preview_choice(preview);
            options.type = type;
            options.ranks = ranks;
            options.sidecar_manifests = sidecar;
            options.compression = compression;
            if (inputs.empty()) throw Error(output.string(), {}, "merge takes two inputs or more, not 0");
            MergeResult result;
            {
                py::gil_scoped_release release;
                OpenOptions open;
                open.threads = threads;
                std::vector<CryptomatteFile> files;
                for (const std::filesystem::path& input : inputs) files.push_back(CryptomatteFile::open(input, open));
                std::vector<const CryptomatteFile*> pointers;
                for (const CryptomatteFile& f : files) pointers.push_back(&f);
                result = cryptomatte::merge(pointers, beauty.value_or(inputs.front()), output, options, threads);
            }
            py::list types;
            for (const MergedType& t : result.types) {
                py::dict d = rewritten_type(t.figures);
                d["inputs"] = t.inputs;
                types.append(d);
            }
            return py::dict(py::arg("output") = output.string(), py::arg("compression") = result.compression,
                            py::arg("channels") = result.channels, py::arg("types") = types);
        },
        py::arg("inputs"), py::arg("output"), py::arg("mode") = "objects", py::arg("beauty") = py::none(),
        py::arg("type") = "", py::arg("ranks") = 0, py::arg("sidecar") = false, py::arg("preview") = "drop",
        py::arg("compression") = "", py::arg("threads") = 0,
        "Joins renders of one shot into `output`, as `cryptomatte merge` does: mode 'objects' (objects "
        "split between the renders: ranks joined, one ID's coverage added) or 'tiles' (parts of the frame: "
        "windows joined, overlaps must agree). The beauty and other channels come from `beauty` (default "
        "the first input). Returns {'output', 'compression', 'channels', 'types': [{'type', 'inputs', "
        "'ranks_in', 'ranks_out', 'names', 'sidecar', 'dropped_coverage', ...}]}. Raises cryptomatte.Error, "
        "having written nothing, for manifests that disagree, other display windows, half-float or lossy "
        "ranks, and tiles that differ where they overlap.");
}

}  // namespace cryptomatte::python
