#include <cryptomatte/rewrite.h>

#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/image_io.h>

#include "exr/exr_access.h"
#include "output/atomic_write.h"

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

// A type's new manifest as the header takes it: an attribute's new value, or a sidecar to write.
struct Planned {
    std::string attribute;  // "<prefix><key>/manifest" or ".../manif_file"
    std::string value;
    std::optional<fs::path> sidecar;  // written with the manifest's JSON
    std::string json;
};

Planned plan(const CryptomatteFile& file, const fs::path& output, const ManifestRewrite& rewrite,
             const std::vector<fs::path>& inputs) {
    const std::string name = file.path().string();
    const CryptomatteType* type = file.find_type(rewrite.type);
    if (!type) throw Error(name, rewrite.type, "no such Cryptomatte type in the file");
    const std::string base = type->metadata.prefix + type->metadata.key + "/";
    Planned planned;
    planned.json = rewrite.manifest.to_json({output.string(), type->name()});
    switch (type->manifest_source) {
        case ManifestSource::Embedded:
            planned.attribute = base + "manifest";
            planned.value = planned.json;
            return planned;
        case ManifestSource::Sidecar: {
            const std::string sidecar_name = output.stem().string() + "." + type->name() + ".json";
            if (sidecar_name.find('/') != std::string::npos)
                throw Error(output.string(), type->name(), "a type name with '/' cannot name a sidecar manifest");
            planned.sidecar = output.parent_path() / sidecar_name;
            std::vector<fs::path> protected_paths = inputs;
            protected_paths.push_back(file.path());
            for (const CryptomatteType& t : file.types())
                if (!t.sidecar_path.empty()) protected_paths.push_back(t.sidecar_path);
            check_output_path(*planned.sidecar, WriteOptions{protected_paths});
            planned.attribute = base + "manif_file";
            planned.value = sidecar_name;
            return planned;
        }
        case ManifestSource::None: break;
    }
    throw Error(name, type->name(), "the type has no manifest to rewrite");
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
    std::vector<fs::path> protected_paths = inputs;
    protected_paths.push_back(file.path());
    check_output_path(output, WriteOptions{protected_paths});
    if (!file.incomplete_parts().empty())
        throw Error(name, {}, incomplete_part_message(file.incomplete_parts().front()) + "; refused");

    std::vector<Planned> planned;
    for (const ManifestRewrite& rewrite : rewrites) planned.push_back(plan(file, output, rewrite, inputs));

    const detail::ExrInput in = detail::open_exr(file);
    std::vector<Imf::Header> headers;
    for (int p = 0; p < in->parts(); ++p) {
        Imf::Header header = in->header(p);
        // Multi-part writers repeat the metadata in every part: each copy gets the new value.
        for (const Planned& change : planned)
            if (header.findTypedAttribute<Imf::StringAttribute>(change.attribute))
                header.insert(change.attribute, Imf::StringAttribute(change.value));
        headers.push_back(std::move(header));
    }

    std::vector<std::unique_ptr<detail::AtomicOutput>> outputs;
    for (const Planned& change : planned)
        if (change.sidecar) outputs.push_back(std::make_unique<detail::AtomicOutput>(*change.sidecar));
    outputs.push_back(std::make_unique<detail::AtomicOutput>(output));
    const auto failure = [&](const auto& e) {
        Error error = outputs.back()->failure(e);
        for (const auto& o : outputs)
            error = error.with_reason(detail::hide_temporary(error.reason(), o->temporary(), o->target()));
        return error;
    };
    try {
        std::size_t at = 0;
        for (const Planned& change : planned)
            if (change.sidecar) detail::write_text(outputs[at++]->temporary(), change.json);
        copy_parts(*in, outputs.back()->temporary(), headers);
    } catch (const Error& e) {
        throw failure(e);  // every temporary is removed by its output
    } catch (const std::exception& e) {
        throw failure(e);
    }
    // The EXR last, so it never names a sidecar that is not there yet.
    for (const auto& o : outputs) o->commit();
}

std::vector<const CryptomatteType*> prunable_types(const CryptomatteFile& file, const std::string& type) {
    if (!type.empty()) {
        const CryptomatteType& chosen = file.type(type);
        if (chosen.manifest_source == ManifestSource::None)
            throw Error(file.path().string(), chosen.name(), "the type has no manifest to prune");
        return {&chosen};
    }
    std::vector<const CryptomatteType*> types;
    for (const CryptomatteType& t : file.types())
        if (t.usable() && t.manifest_source != ManifestSource::None) types.push_back(&t);
    if (types.empty()) throw Error(file.path().string(), {}, "no usable Cryptomatte type with a manifest to prune");
    return types;
}

std::vector<PrunedType> prune_frame(const CryptomatteFile& file, const fs::path& output,
                                    const std::map<std::string, IdSet>& held, const std::string& type,
                                    const std::vector<fs::path>& inputs) {
    static const IdSet kNone;
    std::vector<ManifestRewrite> rewrites;
    std::vector<PrunedType> pruned;
    for (const CryptomatteType* t : prunable_types(file, type)) {
        const auto ids = held.find(t->name());
        Manifest kept = keep_ids(*t->manifest, ids == held.end() ? kNone : ids->second);
        pruned.push_back({t->name(), t->manifest->size(), kept.size()});
        rewrites.push_back({t->name(), std::move(kept)});
    }
    write_with_manifests(file, output, rewrites, inputs);
    return pruned;
}

}  // namespace cryptomatte
