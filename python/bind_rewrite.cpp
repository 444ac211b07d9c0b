// Rewriting Cryptomatte files (cryptomatte/rewrite.h): prune, as `cryptomatte prune` runs it.
#include "bindings.h"

#include <cryptomatte/rewrite.h>


#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

namespace cryptomatte::python {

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
}

}  // namespace cryptomatte::python
