// Rewriting Cryptomatte files (cryptomatte/rewrite.h): prune, as `cryptomatte prune` runs it.
#include "bindings.h"

#include <cryptomatte/rewrite.h>

#include <fmt/format.h>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

namespace cryptomatte::python {

void bind_rewrite(py::module_& m) {
    m.def(
        "prune",
        [](const std::vector<std::filesystem::path>& inputs, const std::vector<std::filesystem::path>& outputs,
           const std::string& type, int threads) {
            if (inputs.size() != outputs.size())
                throw Error(fmt::format("prune: {} inputs but {} outputs; give one output per input", inputs.size(),
                                        outputs.size()));
            std::vector<std::vector<PrunedType>> pruned;
            {
                py::gil_scoped_release release;
                // The union over every frame first, then each frame written with it.
                std::map<std::string, IdSet> held;
                OpenOptions open;
                open.threads = threads;
                for (const std::filesystem::path& input : inputs) {
                    const CryptomatteFile file = CryptomatteFile::open(input, open);
                    for (const CryptomatteType* t : prunable_types(file, type)) held[t->name()].merge(held_ids(file, *t, threads));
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
        "{'output', 'types': [{'type', 'names', 'kept', 'dropped'}]}. Raises cryptomatte.Error "
        "(nothing written) for an output equal to an input, a file with missing chunks, a type "
        "without a manifest.");
}

}  // namespace cryptomatte::python
