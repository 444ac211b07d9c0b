#include <cryptomatte/image_io.h>
#include "metadata.h"
#include "output/exr_layouts.h"
#include <cryptomatte/parallel.h>
#include <cryptomatte/writer.h>

#include "output/atomic_write.h"
#include "exr/compression.h"
#include "exr/exr_access.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>

#include <fmt/format.h>
#include <half.h>

#include <array>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <type_traits>

namespace cryptomatte {

namespace fs = std::filesystem;

namespace {

// Two digits per layer number, two ranks per layer.
constexpr std::size_t kMaxRanks = 200;

std::array<const char*, 4> suffix_names(ChannelSuffixes suffixes) {
    switch (suffixes) {
        case ChannelSuffixes::LowerLetters: return {"r", "g", "b", "a"};
        case ChannelSuffixes::Words: return {"red", "green", "blue", "alpha"};
        case ChannelSuffixes::UpperLetters: break;
    }
    return {"R", "G", "B", "A"};
}

// The manifest as written: the spec's float bits, or Blender's raw hash for names whose ID is
// their own hash (anything else, e.g. a hand-made ID, keeps its bits: there is no raw hash).
std::string manifest_json(const Manifest& manifest, ManifestHex hex, const Location& where) {
    if (hex == ManifestHex::FloatBits) return manifest.to_json(where);
    Manifest raw;
    for (const ManifestEntry& entry : manifest.entries()) {
        const std::uint32_t hash = murmur3_32(entry.name);
        raw.add(entry.name, apply_exponent_fix(hash) == entry.id ? hash : entry.id);
    }
    return raw.to_json(where);
}

// A channel's pixels as OpenEXR wants them: floats in place, or a half copy kept alive here.
class Planes {
public:
    void insert(Imf::Header& header, Imf::FrameBuffer& frame_buffer, const std::string& channel,
                const float* pixels, const Box& window, bool as_half) {
        const std::size_t count =
            static_cast<std::size_t>(window.width()) * static_cast<std::size_t>(window.height());
        const Imf::PixelType type = as_half ? Imf::HALF : Imf::FLOAT;
        const void* base = pixels;
        std::size_t size = sizeof(float);
        if (as_half) {
            halves_.emplace_back(pixels, pixels + count);
            base = halves_.back().data();
            size = sizeof(half);
        }
        header.channels().insert(channel, Imf::Channel(type));
        frame_buffer.insert(channel,
                            Imf::Slice::Make(type, base, Imath::V2i(window.xmin, window.ymin),
                                             window.width(), window.height(), size,
                                             size * static_cast<std::size_t>(window.width())));
    }

private:
    std::deque<std::vector<half>> halves_;  // a deque: growing it never moves a plane
};

void check_inputs(const std::string& file, const std::vector<LoadedType>& types,
                  const FloatImage* beauty, const CryptomatteWriteOptions& options) {
    if (types.empty() && !beauty)
        throw Error(file, {}, "nothing to write: no Cryptomatte layers and no beauty");
    const Box window = types.empty() ? beauty->window : types.front().ranks->window();
    const Box display =
        types.empty() ? beauty->display_window : types.front().ranks->display_window();
    if (window.empty()) throw Error(file, {}, "the data window is empty");

    std::set<std::string> names;
    std::map<std::string, std::string> keys;
    for (const LoadedType& type : types) {
        const RankImage& ranks = *type.ranks;
        if (type.name.empty()) throw Error(file, {}, "a Cryptomatte layer has no name");
        if (!names.insert(type.name).second)
            throw Error(file, type.name, "the type is given twice");
        if (options.multi_part && beauty && type.name == "rgba")
            throw Error(file, type.name,
                        "a type cannot be named 'rgba' in a multi-part file: that "
                        "is the beauty's part");
        const std::string key = metadata_key_for(type.name);
        if (const auto [it, inserted] = keys.emplace(key, type.name); !inserted)
            throw Error(file, type.name,
                        fmt::format("its metadata key {} is also {}'s", key, it->second));
        if (ranks.window() != window || ranks.display_window() != display)
            throw Error(file, type.name, "the layers' windows differ");
        if (ranks.rank_count() == 0 || ranks.rank_count() > kMaxRanks)
            throw Error(file, type.name,
                        fmt::format("{} ranks; between 1 and {} can be written", ranks.rank_count(),
                                    kMaxRanks));
    }
    if (beauty) {
        if (beauty->window != window || beauty->display_window != display)
            throw Error(file, "beauty", "the beauty's windows differ from the Cryptomatte layers'");
        if (beauty->channels.empty()) throw Error(file, "beauty", "the beauty has no channels");
        if (beauty->pixels.size() != beauty->channels.size() * beauty->plane_size())
            throw Error(file, "beauty", "the pixels do not match the window and channels");
    }
}

// The header attributes (options', the beauty's, each type's name, hash, conversion and manifest
// or manif_file), and the sidecar manifests to write beside the EXR. Sidecar paths are checked
// here, before anything is written.
struct Metadata {
    std::vector<std::pair<std::string, std::string>> attributes;
    std::vector<fs::path> sidecars;
    std::vector<std::string> sidecar_texts;
};

Metadata type_metadata(const fs::path& path, const std::vector<LoadedType>& types,
                       const FloatImage* beauty, const CryptomatteWriteOptions& options) {
    const std::string file = path.string();
    Metadata out;
    out.attributes = options.attributes;
    if (beauty)
        for (const auto& [key, value] : beauty->metadata) out.attributes.emplace_back(key, value);
    for (const LoadedType& type : types) {
        const std::string base = "cryptomatte/" + metadata_key_for(type.name) + "/";
        out.attributes.emplace_back(base + "name", type.name);
        out.attributes.emplace_back(base + "hash", kSupportedHash);
        out.attributes.emplace_back(base + "conversion", kSupportedConversion);
        std::string json = manifest_json(*type.manifest, options.manifest_hex, {file, type.name});
        if (!options.sidecar_manifests) {
            out.attributes.emplace_back(base + "manifest", std::move(json));
            continue;
        }
        // Arnold's naming, "<exr stem>.<type>.json", always beside the EXR.
        const std::string sidecar_name = path.stem().string() + "." + type.name + ".json";
        if (sidecar_name.find('/') != std::string::npos)
            throw Error(file, type.name, "a type name with '/' cannot name a sidecar manifest");
        const fs::path sidecar = path.parent_path() / sidecar_name;
        check_output_path(sidecar, WriteOptions{options.inputs});
        out.attributes.emplace_back(base + "manif_file", sidecar_name);
        out.sidecars.push_back(sidecar);
        out.sidecar_texts.push_back(std::move(json));
    }
    return out;
}

// The parts to write, headers and frame buffers: one part, or the beauty in "rgba" and each type
// in a part named after it. The frame buffers point into the images (or into `planes`).
struct Part {
    Imf::Header header;
    Imf::FrameBuffer frame_buffer;
};

std::vector<Part> exr_parts(const std::vector<LoadedType>& types, const FloatImage* beauty,
                            const CryptomatteWriteOptions& options, const Metadata& metadata,
                            const Box& display, const Box& window, Imf::Compression compression,
                            Planes& planes) {
    const auto suffixes = suffix_names(options.suffixes);
    std::vector<Part> parts;
    auto new_part = [&](const std::string& name) -> Part& {
        Part& part = parts.emplace_back(Part{detail::exr_header(display, window, compression), {}});
        for (const auto& [key, value] : metadata.attributes)
            part.header.insert(key, Imf::StringAttribute(value));
        if (options.multi_part) {
            part.header.setName(name);
            part.header.setType(Imf::SCANLINEIMAGE);
        }
        return part;
    };
    if (beauty) {
        Part& part = new_part("rgba");
        for (std::size_t c = 0; c < beauty->channels.size(); ++c)
            planes.insert(part.header, part.frame_buffer, beauty->channels[c], beauty->plane(c),
                          window, false);
    }
    for (const LoadedType& type : types) {
        Part& part = options.multi_part || parts.empty() ? new_part(type.name) : parts.front();
        for (std::size_t r = 0; r < type.ranks->rank_count(); ++r) {
            // Layer r/2 holds rank r in R, G (even r) or B, A (odd r).
            const std::size_t component = 2 * (r % 2);
            const std::string prefix = fmt::format("{}{:02d}.", type.name, r / 2);
            planes.insert(part.header, part.frame_buffer, prefix + suffixes[component],
                          type.ranks->ids(r), window, options.half_ranks);
            planes.insert(part.header, part.frame_buffer, prefix + suffixes[component + 1],
                          type.ranks->coverages(r), window, options.half_ranks);
        }
    }
    return parts;
}

// Writes the sidecars and the EXR to their temporary files, then renames them into place, the EXR
// last, so it never points at a sidecar that is not there yet. On failure nothing is left, and the
// error names `file`, never a temporary.
void write_atomically(const std::vector<std::unique_ptr<detail::AtomicOutput>>& outputs,
                      const std::vector<std::string>& sidecar_texts, const std::vector<Part>& parts,
                      bool multi_part, int rows, int threads) {
    // The error of a failure names the output it was writing (the EXR when none), with every
    // temporary's name hidden.
    const auto failure = [&](const auto& e) {
        const detail::AtomicOutput* named = outputs.back().get();
        for (const auto& o : outputs)
            if constexpr (std::is_base_of_v<Error, std::decay_t<decltype(e)>>)
                if (e.file() == o->temporary().string()) named = o.get();
        Error error = named->failure(e);
        for (const auto& o : outputs)
            error = error.with_reason(detail::hide_temporary(error.reason(), o->temporary(), o->target()));
        return error;
    };
    try {
        for (std::size_t i = 0; i < sidecar_texts.size(); ++i) detail::write_text(outputs[i]->temporary(), sidecar_texts[i]);
        const fs::path& temporary = outputs.back()->temporary();
        if (multi_part) {
            std::vector<Imf::Header> headers;
            for (const Part& part : parts) headers.push_back(part.header);
            Imf::MultiPartOutputFile out(temporary.c_str(), headers.data(), static_cast<int>(headers.size()), false,
                                         thread_count(threads));
            for (std::size_t p = 0; p < parts.size(); ++p) {
                Imf::OutputPart part(out, static_cast<int>(p));
                part.setFrameBuffer(parts[p].frame_buffer);
                part.writePixels(rows);
            }
        } else {
            Imf::OutputFile out(temporary.c_str(), parts.front().header, thread_count(threads));
            out.setFrameBuffer(parts.front().frame_buffer);
            out.writePixels(rows);
        }
    } catch (const Error& e) {
        throw failure(e);  // every temporary is removed by its output
    } catch (const std::exception& e) {
        throw failure(e);
    }
    for (const auto& output : outputs) output->commit();
}

}  // namespace

LoadedType make_loaded_type(std::string name, RankImage ranks, Manifest manifest) {
    return {std::move(name), std::make_shared<const RankImage>(std::move(ranks)),
            std::make_shared<const Manifest>(std::move(manifest))};
}

std::optional<ChannelSuffixes> parse_channel_suffixes(std::string_view text) noexcept {
    if (text == "RGBA") return ChannelSuffixes::UpperLetters;
    if (text == "rgba") return ChannelSuffixes::LowerLetters;
    if (text == "red/green/blue/alpha" || text == "redgreen" || text == "red_green") return ChannelSuffixes::Words;
    return std::nullopt;
}

void write_cryptomatte_exr(const fs::path& path, const std::vector<LoadedType>& types,
                           const FloatImage* beauty, const CryptomatteWriteOptions& options, int threads) {
    const std::string file = path.string();
    check_output_path(path, WriteOptions{options.inputs});
    // An EXR under another extension is an output nobody asked for.
    if (output_format(path) != ImageFormat::Exr)
        throw Error(file, {}, "a Cryptomatte image is written as EXR only; use .exr");
    check_inputs(file, types, beauty, options);
    // OpenEXR's writer would cut a name over 255 bytes short: refused before anything is written.
    // A type's longest channel name is its last rank layer's word suffix ("<Type>07.alpha").
    for (const LoadedType& t : types)
        check_exr_name(path, fmt::format("{}{:02}.alpha", t.name, t.ranks ? (t.ranks->rank_count() + 1) / 2 : 0),
                       "channel");
    if (beauty) {
        for (const std::string& c : beauty->channels) check_exr_name(path, c, "channel");
        for (const auto& [key, value] : beauty->metadata) check_exr_name(path, key, "attribute");
    }
    const Imf::Compression compression = detail::lossless_compression(options.compression, file);
    const Box window = types.empty() ? beauty->window : types.front().ranks->window();
    const Box display_raw = types.empty() ? beauty->display_window : types.front().ranks->display_window();
    const Box display = display_raw.empty() ? window : display_raw;

    // Metadata first: it names the sidecars, which must be refused before anything is written.
    Metadata metadata = type_metadata(path, types, beauty, options);
    std::vector<std::unique_ptr<detail::AtomicOutput>> outputs;
    for (const fs::path& sidecar : metadata.sidecars)
        outputs.push_back(std::make_unique<detail::AtomicOutput>(sidecar));
    outputs.push_back(std::make_unique<detail::AtomicOutput>(path));
    Planes planes;
    const std::vector<Part> parts =
        exr_parts(types, beauty, options, metadata, display, window, compression, planes);
    write_atomically(outputs, metadata.sidecar_texts, parts, options.multi_part, window.height(), threads);
}

}  // namespace cryptomatte
