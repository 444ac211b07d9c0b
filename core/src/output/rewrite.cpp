#include <cryptomatte/rewrite.h>

#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/image_io.h>

#include "exr/exr_access.h"
#include "output/atomic_write.h"
#include "type_name.h"

#include <ImfDeepScanLineInputPart.h>
#include <ImfDeepScanLineOutputPart.h>
#include <ImfDeepTiledInputPart.h>
#include <ImfDeepTiledOutputPart.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <ImfTiledInputPart.h>
#include <ImfTiledOutputPart.h>

#include <fmt/format.h>

#include <algorithm>
#include <memory>

namespace cryptomatte {

namespace fs = std::filesystem;

IdSet held_ids(const CryptomatteFile& file, const CryptomatteType& type, int threads) {
    // The whole data window: a name only in the overscan is still in the file's pixels.
    const CoverageStats stats = coverage_stats(file, type, type.data_window, threads);
    IdSet ids;
    ids.reserve(stats.ids.size());
    for (const IdFigures& f : stats.ids) ids.insert(f.id);
    return ids;
}

Manifest keep_ids(const Manifest& manifest, const IdSet& ids) {
    Manifest kept;
    for (const ManifestEntry& e : manifest.entries())
        if (ids.count(e.id)) kept.add(e.name, e.id);
    return kept;
}

namespace {

// A type's new manifest as the headers take it: attributes set where a part holds them, others
// dropped, and a sidecar to write.
struct Planned {
    std::vector<std::string> set;   // attribute names, under each metadata prefix
    std::string value;
    std::vector<std::string> drop;  // a manif_file beside a replaced embedded manifest
    std::optional<fs::path> sidecar;  // written with the manifest's JSON
    std::string json;
};

// The same field of a type under both spellings of the metadata prefix.
std::vector<std::string> spellings(const CryptomatteType& type, const std::string& field) {
    return {"cryptomatte/" + type.metadata.key + "/" + field, "exr/cryptomatte/" + type.metadata.key + "/" + field};
}

std::vector<fs::path> with_sidecars(const CryptomatteFile& file, std::vector<fs::path> paths) {
    paths.push_back(file.path());
    for (const CryptomatteType& t : file.types())
        if (!t.sidecar_path.empty()) paths.push_back(t.sidecar_path);
    return paths;
}

const CryptomatteType& type_by_key(const CryptomatteFile& file, const std::string& key) {
    for (const CryptomatteType& t : file.types())
        if (t.metadata.key == key) return t;
    throw Error(file.path().string(), key, "no Cryptomatte type with this metadata key in the file");
}

Planned plan(const CryptomatteFile& file, const fs::path& output, const ManifestRewrite& rewrite,
             const std::vector<fs::path>& protected_paths) {
    const CryptomatteType& type = type_by_key(file, rewrite.key);
    Planned planned;
    planned.json = rewrite.manifest.to_json({output.string(), type.name()});
    switch (type.manifest_source) {
        case ManifestSource::Embedded:
            planned.set = spellings(type, "manifest");
            planned.value = planned.json;
            planned.drop = spellings(type, "manif_file");
            return planned;
        case ManifestSource::Sidecar: {
            const std::string sidecar_name = output.stem().string() + "." + type.name() + ".json";
            if (sidecar_name.find('/') != std::string::npos)
                throw Error(output.string(), type.name(), "a type name with '/' cannot name a sidecar manifest");
            planned.sidecar = output.parent_path() / sidecar_name;
            check_output_path(*planned.sidecar, WriteOptions{protected_paths});
            planned.set = spellings(type, "manif_file");
            planned.value = sidecar_name;
            return planned;
        }
        case ManifestSource::None: break;
    }
    throw Error(file.path().string(), type.name(), "the type has no manifest to rewrite");
}

// `header` without the attributes `names`: OpenEXR 3.1's Header::erase leaks what it removes.
Imf::Header without(const Imf::Header& header, const std::vector<std::string>& names) {
    Imf::Header kept;  // its defaults are all required attributes, which the copy overwrites
    for (auto it = header.begin(); it != header.end(); ++it)
        if (std::find(names.begin(), names.end(), it.name()) == names.end()) kept.insert(it.name(), it.attribute());
    return kept;
}

// Copies every part's chunks as they are, into headers that differ only in attributes.
void copy_parts(Imf::MultiPartInputFile& in, const fs::path& temporary, const std::vector<Imf::Header>& headers) {
    Imf::MultiPartOutputFile out(temporary.c_str(), headers.data(), static_cast<int>(headers.size()));
    for (int p = 0; p < in.parts(); ++p) {
        const std::string type = in.header(p).hasType() ? in.header(p).type() : Imf::SCANLINEIMAGE;
        if (type == Imf::TILEDIMAGE) {
            Imf::TiledInputPart from(in, p);
            Imf::TiledOutputPart(out, p).copyPixels(from);
        } else if (type == Imf::DEEPSCANLINE) {
            Imf::DeepScanLineInputPart from(in, p);
            Imf::DeepScanLineOutputPart(out, p).copyPixels(from);
        } else if (type == Imf::DEEPTILE) {
            Imf::DeepTiledInputPart from(in, p);
            Imf::DeepTiledOutputPart(out, p).copyPixels(from);
        } else {
            Imf::InputPart from(in, p);
            Imf::OutputPart(out, p).copyPixels(from);
        }
    }
}

}  // namespace

void write_with_manifests(const CryptomatteFile& file, const fs::path& output,
                          const std::vector<ManifestRewrite>& rewrites, const std::vector<fs::path>& inputs) {
    const std::string name = file.path().string();
    const std::vector<fs::path> protected_paths = with_sidecars(file, inputs);
    check_output_path(output, WriteOptions{protected_paths});
    if (!file.incomplete_parts().empty())
        throw Error(name, {}, incomplete_part_message(file.incomplete_parts().front()) + "; refused");

    std::vector<Planned> planned;
    for (const ManifestRewrite& rewrite : rewrites) {
        planned.push_back(plan(file, output, rewrite, protected_paths));
        for (std::size_t i = 0; i + 1 < planned.size(); ++i)
            if (planned.back().sidecar && planned[i].sidecar == planned.back().sidecar)
                throw Error(planned.back().sidecar->string(), {},
                            "two types of one name would write this sidecar manifest; prune them one at a time");
    }

    const detail::ExrInput in = detail::open_exr(file);
    std::vector<Imf::Header> headers;
    for (int p = 0; p < in->parts(); ++p) {
        Imf::Header header = in->header(p);
        // Multi-part writers repeat the metadata in every part: each copy gets the new value.
        std::vector<std::string> dropped;
        for (const Planned& change : planned) {
            for (const std::string& attribute : change.set)
                if (header.findTypedAttribute<Imf::StringAttribute>(attribute))
                    header.insert(attribute, Imf::StringAttribute(change.value));
            for (const std::string& attribute : change.drop)
                if (header.find(attribute) != header.end()) dropped.push_back(attribute);
        }
        if (!dropped.empty()) header = without(header, dropped);
        headers.push_back(std::move(header));
    }

    detail::OutputGroup outputs;
    for (const Planned& change : planned)
        if (change.sidecar) outputs.add(*change.sidecar);
    const detail::AtomicOutput& exr = outputs.add(output);
    outputs.write([&] {
        std::size_t at = 0;
        for (const Planned& change : planned)
            if (change.sidecar) detail::write_text(outputs.temporary(at++), change.json);
        copy_parts(*in, exr.temporary(), headers);
    });
}

std::vector<const CryptomatteType*> prunable_types(const CryptomatteFile& file, const std::string& type) {
    const std::string name = file.path().string();
    if (!file.incomplete_parts().empty())
        throw Error(name, {}, incomplete_part_message(file.incomplete_parts().front()) +
                                  ": what its pixels hold is not known; refused");
    std::vector<const CryptomatteType*> types;
    if (!type.empty()) {
        types.push_back(&file.type(type));
    } else {
        for (const CryptomatteType& t : file.types())
            if (t.usable() && t.manifest_source != ManifestSource::None) types.push_back(&t);
        if (types.empty()) throw Error(name, {}, "no usable Cryptomatte type with a manifest to prune");
    }
    for (const CryptomatteType* t : types) {
        require_usable(file, *t);
        if (t->manifest_source == ManifestSource::None)
            throw Error(name, t->name(), "the type has no manifest to prune");
        if (t->layout.has_half_ranks)
            throw Error(name, t->name(), "rank channels are half float: their IDs cannot be matched to the "
                                         "manifest's, so what the pixels hold is not known; refused", "half-ranks");
        if (!t->manifest->unreadable_reason().empty())
            throw Error(name, t->name(), fmt::format("its manifest cannot be read ({}): pruning would write an "
                                                     "empty one; refused",
                                                     t->manifest->unreadable_reason()));
    }
    return types;
}

void check_rewrite_outputs(const std::vector<fs::path>& inputs, const std::vector<fs::path>& outputs,
                           std::string_view command) {
    if (inputs.size() != outputs.size())
        throw Error(fmt::format("{} inputs but {} outputs: give one output per input", inputs.size(), outputs.size()));
    for (std::size_t i = 0; i < outputs.size(); ++i) {
        check_output_format(outputs[i], command, OutputContent{0, true});
        for (std::size_t j = 0; j < i; ++j)
            if (fs::absolute(outputs[i]).lexically_normal() == fs::absolute(outputs[j]).lexically_normal())
                throw Error(outputs[i].string(), {}, "given as the output of two inputs");
        check_output_path(outputs[i], WriteOptions{inputs});
    }
}

std::vector<PrunedType> prune_frame(const CryptomatteFile& file, const fs::path& output,
                                    const std::map<std::string, IdSet>& held, const std::string& type,
                                    const std::vector<fs::path>& inputs) {
    static const IdSet kNone;
    std::vector<ManifestRewrite> rewrites;
    std::vector<PrunedType> pruned;
    for (const CryptomatteType* t : prunable_types(file, type)) {
        const auto ids = held.find(t->metadata.key);
        Manifest kept = keep_ids(*t->manifest, ids == held.end() ? kNone : ids->second);
        pruned.push_back({t->name(), t->metadata.key, t->manifest->size(), kept.size()});
        rewrites.push_back({t->metadata.key, std::move(kept)});
    }
    write_with_manifests(file, output, rewrites, inputs);
    return pruned;
}

}  // namespace cryptomatte
