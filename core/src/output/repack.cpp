#include <cryptomatte/repack.h>

#include <cryptomatte/id.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/nodes/preview_node.h>

#include "exr/compression.h"
#include "exr/exr_access.h"
#include "exr/rank_reader.h"
#include "exr/scanline_writer.h"
#include "metadata.h"
#include "output/atomic_write.h"
#include "layers.h"
#include "output/exr_layouts.h"
#include "type_name.h"

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfInputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <ImfStdIO.h>
#include <ImfTileDescriptionAttribute.h>
#include <ImfVersion.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <set>

namespace cryptomatte {

namespace fs = std::filesystem;

std::optional<PreviewChoice> parse_preview_choice(std::string_view text) noexcept {
    if (text == "keep") return PreviewChoice::Keep;
    if (text == "drop") return PreviewChoice::Drop;
    if (text == "make") return PreviewChoice::Make;
    return std::nullopt;
}

const char* to_string(PreviewChoice choice) noexcept {
    switch (choice) {
        case PreviewChoice::Keep: return "keep";
        case PreviewChoice::Drop: return "drop";
        case PreviewChoice::Make: return "make";
    }
    return "keep";
}

std::string nuke_layer_name(std::string_view name) {
    std::string kept(name);
    for (char& c : kept)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) c = '_';
    if (kept.empty() || (kept[0] >= '0' && kept[0] <= '9')) kept.insert(kept.begin(), '_');
    return kept;
}

namespace {

constexpr const char* kComponents[4] = {"R", "G", "B", "A"};
// Rows decoded, sorted and compressed at a time: the memory repack holds, whatever the frame.
constexpr int kBandRows = 64;

// A channel decoded from an input part straight into the output's lines.
struct CopiedChannel {
    std::string from;
    std::string to;
    Imf::PixelType type = Imf::FLOAT;
};

// One type as the output holds it.
struct TypePlan {
    const CryptomatteType* type = nullptr;
    std::string name;
    std::string key;
    std::vector<std::string> ids, coverages;  // rank r's output channels
    std::vector<std::string> preview;          // made: R, G, B
    std::string manifest_json;
    RepackedType report;
};

struct Plan {
    Imf::Header header;
    Box window;
    std::vector<std::vector<CopiedChannel>> copied;  // by input part
    std::vector<TypePlan> types;
    std::vector<std::pair<fs::path, std::string>> sidecars;  // path, JSON
    Imf::Compression compression = Imf::ZIP_COMPRESSION;
    Warnings warnings;
};

// Whether two attributes hold the same value, as OpenEXR writes them.
bool same_value(const Imf::Attribute& a, const Imf::Attribute& b) {
    if (std::strcmp(a.typeName(), b.typeName()) != 0) return false;
    Imf::StdOSStream oa, ob;
    a.writeValueTo(oa, Imf::EXR_VERSION);
    b.writeValueTo(ob, Imf::EXR_VERSION);
    return oa.str() == ob.str();
}

bool is_metadata_of(const std::string& attribute, const std::string& key) {
    for (const char* prefix : {"cryptomatte/", "exr/cryptomatte/"})
        if (attribute.starts_with(std::string(prefix) + key + "/")) return true;
    return false;
}

// Attributes each part sets for itself; the output's are its own.
bool own_attribute(const std::string& name) {
    static const std::set<std::string> kOwn = {"channels", "dataWindow", "compression", "lineOrder", "type",
                                               "name",     "tiles",      "chunkCount",  "version"};
    return kOwn.count(name) > 0;
}

Imf::PixelType imf_type(ChannelType type) noexcept {
    switch (type) {
        case ChannelType::UInt: return Imf::UINT;
        case ChannelType::Half: return Imf::HALF;
        case ChannelType::Float: return Imf::FLOAT;
    }
    return Imf::FLOAT;
}

Imf::Compression chosen_compression(const CryptomatteFile& file, const Imf::Header& first,
                                    const RepackOptions& options) {
    if (!options.compression.empty()) return detail::lossless_compression(options.compression, file.path().string());
    const Imf::Compression own = first.compression();
    return detail::is_lossy(own) || detail::lines_per_chunk(own) == 0 ? Imf::ZIP_COMPRESSION : own;
}

std::vector<const CryptomatteType*> types_to_repack(const CryptomatteFile& file, const RepackOptions& options) {
    const std::string name = file.path().string();
    std::vector<const CryptomatteType*> types;
    if (!options.type.empty()) types.push_back(&file.type(options.type));
    else
        for (const CryptomatteType& t : file.types()) types.push_back(&t);
    for (const CryptomatteType* t : types) {
        if (t->layout.has_half_ranks)
            throw Error(name, t->name(), "rank channels are half float: their IDs are already lost and no rewrite "
                                         "brings them back; re-render with float ranks (refused, nothing written)",
                        "half-ranks");
        if (!t->usable())
            throw Error(name, t->name(), fmt::format("cannot be repacked: {}{}", t->problem,
                                                     options.type.empty() ? "; name another type with -l to copy "
                                                                            "this one unchanged"
                                                                          : ""),
                        type_problem_code(t->problem_kind));
        if (detail::is_lossy(t->compression))
            throw Error(name, t->name(), fmt::format("rank channels are stored with lossy {} compression: their IDs "
                                                     "are already rounded (refused, nothing written)",
                                                     t->compression));
        if (t->manifest_source != ManifestSource::None && !t->manifest->unreadable_reason().empty())
            throw Error(name, t->name(), fmt::format("its manifest cannot be read ({}): repacking would write an "
                                                     "empty one; refused",
                                                     t->manifest->unreadable_reason()));
    }
    return types;
}

Plan make_plan(const CryptomatteFile& file, const Imf::MultiPartInputFile& in, const fs::path& output,
               const RepackOptions& options) {
    const std::string name = file.path().string();
    if (!file.incomplete_parts().empty())
        throw Error(name, {}, incomplete_part_message(file.incomplete_parts().front()) + "; refused");
    if (options.ranks < 0) throw Error(name, {}, fmt::format("--ranks {} is not a rank count", options.ranks));
    Plan plan;
    plan.compression = chosen_compression(file, in.header(0), options);

    // Every part must fit one scanline part of full-resolution channels.
    for (int p = 0; p < in.parts(); ++p) {
        const Imf::Header& h = in.header(p);
        const std::string part = h.hasName() ? fmt::format("part {} ({})", p, h.name()) : fmt::format("part {}", p);
        if (h.hasType() && (h.type() == Imf::DEEPSCANLINE || h.type() == Imf::DEEPTILE))
            throw Error(name, {}, part + " holds deep data, which one flat scanline part cannot hold; refused");
        if (h.hasTileDescription() && h.tileDescription().mode != Imf::ONE_LEVEL)
            throw Error(name, {}, part + " is mip-mapped; repack writes one scanline part and would lose its "
                                         "levels; refused");
        for (auto c = h.channels().begin(); c != h.channels().end(); ++c)
            if (c.channel().xSampling != 1 || c.channel().ySampling != 1)
                throw Error(name, {}, fmt::format("{}: channel {} is subsampled, which a part of Cryptomatte ranks "
                                                  "cannot hold; refused",
                                                  part, c.name()));
        const Imath::Box2i& dw = h.dataWindow();
        const Box box{dw.min.x, dw.min.y, dw.max.x, dw.max.y};
        plan.window = p == 0 ? box : plan.window.united(box);
    }
    detail::refuse_huge_union(plan.window, name);

    // The repacked types: their rank and preview channels are rewritten, not copied.
    std::set<std::pair<int, std::string>> rewritten;
    std::set<std::string> keys;
    for (const CryptomatteType* t : types_to_repack(file, options)) {
        TypePlan& tp = plan.types.emplace_back();
        tp.type = t;
        tp.name = options.nuke_names ? nuke_layer_name(t->name()) : t->name();
        tp.key = tp.name == t->name() ? t->metadata.key : metadata_key_for(tp.name);
        if (!keys.insert(tp.key).second)
            throw Error(name, t->name(), fmt::format("two types would have the metadata key {}", tp.key));
        const std::size_t ranks = options.ranks > 0 ? static_cast<std::size_t>(options.ranks) : t->rank_count();
        for (std::size_t r = 0; r < ranks; ++r) {
            const std::string layer = fmt::format("{}{:02d}.", tp.name, r / 2);
            tp.ids.push_back(layer + kComponents[2 * (r % 2)]);
            tp.coverages.push_back(layer + kComponents[2 * (r % 2) + 1]);
        }
        if (ranks % 2) {  // hosts read four channels a layer: the last one is filled out with zeros
            const std::string layer = fmt::format("{}{:02d}.", tp.name, ranks / 2);
            tp.ids.push_back(layer + "B");
            tp.coverages.push_back(layer + "A");
        }
        for (const Rank& r : t->layout.ranks) {
            rewritten.insert({r.id.part, r.id.name});
            rewritten.insert({r.coverage.part, r.coverage.name});
        }
        for (const ChannelRef& c : t->layout.preview) rewritten.insert({c.part, c.name});
        if (options.preview == PreviewChoice::Make)
            for (int c = 0; c < 3; ++c) tp.preview.push_back(tp.name + "." + kComponents[c]);
        tp.report.type = t->name();
        tp.report.name = tp.name;
        tp.report.ranks_in = t->rank_count();
        tp.report.ranks_out = ranks;
        if (t->manifest_source != ManifestSource::None) {
            tp.manifest_json = t->manifest->to_json({output.string(), tp.name});
            tp.report.names = t->manifest->size();
        }
    }

    // Channels: each keeps its name, or takes its part's name first when an earlier part has it,
    // as read_image names them.
    Imf::ChannelList channels;
    const auto add = [&](const std::string& channel, Imf::PixelType type) {
        check_exr_name(output, channel, "channel");
        if (channels.findChannel(channel))
            throw Error(name, {}, fmt::format("two channels of the output would be named {}; refused", channel));
        channels.insert(channel, Imf::Channel(type));
    };
    for (const TypePlan& tp : plan.types) {
        for (std::size_t r = 0; r < tp.ids.size(); ++r) {
            add(tp.ids[r], Imf::FLOAT);
            add(tp.coverages[r], Imf::FLOAT);
        }
        for (const std::string& c : tp.preview) add(c, Imf::HALF);
    }
    plan.copied.resize(static_cast<std::size_t>(in.parts()));
    for (const TypePlan& tp : plan.types) {
        if (options.preview != PreviewChoice::Keep) continue;
        for (const ChannelRef& c : tp.type->layout.preview) {
            const std::string suffix(split_layer_channel(c.name).second);
            const std::string to = tp.name + "." + suffix;
            add(to, imf_type(c.type));
            plan.copied[static_cast<std::size_t>(c.part)].push_back({c.name, to, imf_type(c.type)});
        }
    }
    for (int p = 0; p < in.parts(); ++p) {
        const Imf::Header& h = in.header(p);
        // A part any of whose names is taken gives every channel its name, so a layer (R, G, B,
        // A of one part) is never split between two spellings.
        bool prefixed = false;
        for (auto c = h.channels().begin(); c != h.channels().end(); ++c)
            prefixed |= !rewritten.count({p, c.name()}) && channels.findChannel(c.name()) != nullptr;
        if (prefixed && !h.hasName())
            throw Error(name, {}, fmt::format("part {} has no name and repeats the channel names of an earlier part, "
                                              "which one part cannot hold; refused",
                                              p));
        for (auto c = h.channels().begin(); c != h.channels().end(); ++c) {
            if (rewritten.count({p, c.name()})) continue;
            const std::string to = prefixed ? h.name() + "." + c.name() : std::string(c.name());
            add(to, c.channel().type);
            plan.copied[static_cast<std::size_t>(p)].push_back({c.name(), to, c.channel().type});
        }
    }

    // Attributes: part 0's, then those only later parts hold; the repacked types' metadata anew.
    Imf::Header& header = plan.header;
    header = Imf::Header();  // required attributes, overwritten below
    for (int p = 0; p < in.parts(); ++p)
        for (auto it = in.header(p).begin(); it != in.header(p).end(); ++it) {
            const std::string attribute = it.name();
            if (own_attribute(attribute)) continue;
            if (std::any_of(plan.types.begin(), plan.types.end(),
                            [&](const TypePlan& tp) { return is_metadata_of(attribute, tp.type->metadata.key); }))
                continue;
            if (p == 0) {
                header.insert(attribute, it.attribute());
                continue;
            }
            const auto kept = header.find(attribute);
            if (kept == header.end()) header.insert(attribute, it.attribute());
            else if (!same_value(kept.attribute(), it.attribute()))
                plan.warnings.push_back({name, {}, fmt::format("part {} holds another value of the attribute {}; the "
                                                               "output keeps part 0's",
                                                               p, attribute),
                                         "attribute-differs"});
        }
    for (const CryptomatteType& t : file.types()) {
        const bool repacked = std::any_of(plan.types.begin(), plan.types.end(),
                                          [&](const TypePlan& tp) { return tp.type == &t; });
        if (repacked) continue;
        if (!keys.insert(t.metadata.key).second)
            throw Error(name, t.name(), fmt::format("two types would have the metadata key {}", t.metadata.key));
        if (t.manifest_source == ManifestSource::Sidecar &&
            fs::absolute(output).parent_path().lexically_normal() !=
                fs::absolute(file.path()).parent_path().lexically_normal())
            throw Error(name, t.name(), fmt::format("the type is copied as it is, and its sidecar manifest {} would "
                                                    "not be beside {}; repack it too, or write beside the input",
                                                    t.metadata.manif_file.value_or(""), output.string()));
    }
    for (TypePlan& tp : plan.types) {
        const std::string prefix = "cryptomatte/" + tp.key + "/";
        header.insert(prefix + "name", Imf::StringAttribute(tp.name));
        header.insert(prefix + "hash", Imf::StringAttribute(tp.type->metadata.hash));
        header.insert(prefix + "conversion", Imf::StringAttribute(tp.type->metadata.conversion));
        if (tp.type->manifest_source == ManifestSource::None) continue;
        if (options.sidecar_manifests) {
            const std::string sidecar = output.stem().string() + "." + tp.name + ".json";
            if (sidecar.find('/') != std::string::npos)
                throw Error(output.string(), tp.name, "a type name with '/' cannot name a sidecar manifest");
            tp.report.sidecar = output.parent_path() / sidecar;
            for (const auto& [path, json] : plan.sidecars)
                if (path == tp.report.sidecar)
                    throw Error(path.string(), {}, "two types would write this sidecar manifest; refused");
            header.insert(prefix + "manif_file", Imf::StringAttribute(sidecar));
            plan.sidecars.emplace_back(tp.report.sidecar, std::move(tp.manifest_json));
        } else {
            header.insert(prefix + "manifest", Imf::StringAttribute(tp.manifest_json));
            std::string().swap(tp.manifest_json);
        }
    }
    for (auto it = header.begin(); it != header.end(); ++it) check_exr_name(output, it.name(), "attribute");
    const Box& w = plan.window;
    header.dataWindow() = Imath::Box2i({w.xmin, w.ymin}, {w.xmax, w.ymax});
    header.channels() = channels;
    header.compression() = plan.compression;
    header.lineOrder() = Imf::INCREASING_Y;
    return plan;
}

std::vector<fs::path> protected_paths(const CryptomatteFile& file, std::vector<fs::path> paths) {
    paths.push_back(file.path());
    for (const CryptomatteType& t : file.types())
        if (!t.sidecar_path.empty()) paths.push_back(t.sidecar_path);
    return paths;
}

// One pixel's ranks, sorted and joined.
struct Entry {
    Id id;
    float coverage;
};

// Coverage descending, NaN last, ties to the smaller ID.
bool before(const Entry& a, const Entry& b) noexcept {
    const float ca = std::isnan(a.coverage) ? -std::numeric_limits<float>::infinity() : a.coverage;
    const float cb = std::isnan(b.coverage) ? -std::numeric_limits<float>::infinity() : b.coverage;
    if (ca != cb) return ca > cb;
    return a.id < b.id;
}

// What the sorting of a band found, per type.
struct Figures {
    std::size_t reordered = 0;
    std::size_t non_finite = 0;  // dropped ranks whose coverage is NaN or infinite
    double dropped = 0.0;
    std::size_t dropped_pixels = 0;
    double pixel_max = 0.0;
    double id_max = 0.0;
    std::optional<std::pair<int, int>> id_max_at;

    void add(const Figures& o) {
        reordered += o.reordered;
        non_finite += o.non_finite;
        dropped += o.dropped;
        dropped_pixels += o.dropped_pixels;
        pixel_max = std::max(pixel_max, o.pixel_max);
        const auto row_order = [](const std::pair<int, int>& a, const std::pair<int, int>& b) {
            return std::pair(a.second, a.first) < std::pair(b.second, b.first);
        };
        if (o.id_max > id_max || (o.id_max == id_max && o.id_max_at && id_max_at && row_order(*o.id_max_at, *id_max_at))) {
            id_max = o.id_max;
            id_max_at = o.id_max_at;
        }
        if (!id_max_at) id_max_at = o.id_max_at;
    }
};

// Sorts one band's rows [y0, y1] of a type into the output lines (`raw`, from output row `band_y0`).
void sort_rows(const detail::RankReader& reader, const TypePlan& tp, const detail::ScanlineWriter& writer,
               const Box& window, int band_y0, int y0, int y1, unsigned char* raw, Figures& figures) {
    const std::size_t ranks_in = reader.rank_count();
    const std::size_t ranks_out = tp.report.ranks_out;
    std::vector<std::size_t> id_at, coverage_at, preview_at;
    for (std::size_t r = 0; r < tp.ids.size(); ++r) {
        id_at.push_back(writer.slot(tp.ids[r])->offset);
        coverage_at.push_back(writer.slot(tp.coverages[r])->offset);
    }
    for (const std::string& c : tp.preview) preview_at.push_back(writer.slot(c)->offset);
    const std::size_t palette = std::min<std::size_t>(4, ranks_out);
    std::vector<Entry> entries(ranks_in);
    const int width = reader.width();
    const auto column = static_cast<std::size_t>(reader.xmin() - window.xmin);
    for (int y = y0; y <= y1; ++y) {
        unsigned char* line = raw + static_cast<std::size_t>(y - band_y0) * writer.line_bytes();
        for (int x = 0; x < width; ++x) {
            std::size_t n = 0;
            bool reordered = false;
            for (std::size_t r = 0; r < ranks_in; ++r) {
                const Entry e{id_from_float(reader.ids(r, y)[x]), reader.coverages(r, y)[x]};
                if (e.id == 0 && e.coverage == 0.0f) continue;  // an empty rank
                std::size_t k = 0;
                while (k < n && entries[k].id != e.id) ++k;
                if (k < n) {
                    entries[k].coverage += e.coverage;
                    reordered = true;
                    continue;
                }
                entries[n++] = e;
            }
            // Insertion sort: ranks are few and mostly in order already.
            for (std::size_t i = 1; i < n; ++i) {
                const Entry e = entries[i];
                std::size_t j = i;
                for (; j > 0 && before(e, entries[j - 1]); --j) entries[j] = entries[j - 1];
                if (j != i) reordered = true;
                entries[j] = e;
            }
            figures.reordered += reordered;
            if (n > ranks_out) {
                // The background's ID 0 is no name: cut first, so no named coverage makes way for it.
                const auto end = std::stable_partition(entries.begin(), entries.begin() + static_cast<std::ptrdiff_t>(n),
                                                       [](const Entry& e) { return e.id != 0; });
                n = static_cast<std::size_t>(end - entries.begin());
            }
            const std::size_t at = (column + static_cast<std::size_t>(x)) * 4;
            for (std::size_t r = 0; r < std::min(n, ranks_out); ++r) {
                const float id = id_to_float(entries[r].id);
                std::memcpy(line + id_at[r] + at, &id, 4);
                std::memcpy(line + coverage_at[r] + at, &entries[r].coverage, 4);
            }
            double lost = 0.0;
            for (std::size_t r = ranks_out; r < n; ++r) {
                if (!std::isfinite(entries[r].coverage)) {
                    ++figures.non_finite;
                    continue;
                }
                lost += entries[r].coverage;
                if (entries[r].coverage > figures.id_max) {
                    figures.id_max = entries[r].coverage;
                    figures.id_max_at = {reader.xmin() + x, y};
                }
            }
            if (lost != 0.0) {
                figures.dropped += lost;
                ++figures.dropped_pixels;
                figures.pixel_max = std::max(figures.pixel_max, lost);
            }
            if (!preview_at.empty()) {
                float rgb[3] = {0, 0, 0};
                for (std::size_t r = 0; r < std::min(n, palette); ++r) {
                    if (entries[r].coverage == 0.0f) continue;
                    const auto colour = preview_color(entries[r].id);
                    for (int c = 0; c < 3; ++c) rgb[c] += colour[c] * entries[r].coverage;
                }
                for (int c = 0; c < 3; ++c) {
                    const unsigned short bits = half(rgb[c]).bits();
                    std::memcpy(line + preview_at[static_cast<std::size_t>(c)] + (column + static_cast<std::size_t>(x)) * 2,
                                &bits, 2);
                }
            }
        }
    }
}

}  // namespace

namespace {

// The plan, and every output it would write checked, before anything is made on disk.
Plan checked_plan(const CryptomatteFile& file, const detail::ExrInput& in, const fs::path& output,
                  const RepackOptions& options) {
    check_output_format(output, "repack", OutputContent{0, true});
    Plan plan = make_plan(file, *in, output, options);
    const std::vector<fs::path> inputs = protected_paths(file, options.inputs);
    check_output_path(output, WriteOptions{inputs});
    for (const auto& [path, json] : plan.sidecars) check_output_path(path, WriteOptions{inputs});
    return plan;
}

}  // namespace

void check_repack(const CryptomatteFile& file, const fs::path& output, const RepackOptions& options) {
    checked_plan(file, detail::open_exr(file), output, options);
}

RepackResult repack(const CryptomatteFile& file, const fs::path& output, const RepackOptions& options, int threads) {
    const detail::ExrInput in = detail::open_exr(file);
    Plan plan = checked_plan(file, in, output, options);

    detail::OutputGroup outputs;
    for (const auto& [path, json] : plan.sidecars) outputs.add(path);
    const detail::AtomicOutput& exr = outputs.add(output);
    outputs.write([&] {
        std::size_t at = 0;
        for (const auto& [path, json] : plan.sidecars) detail::write_text(outputs.temporary(at++), json);
        detail::ScanlineWriter writer(exr.temporary(), plan.header, threads);
        std::vector<std::unique_ptr<Imf::InputPart>> parts(plan.copied.size());
        for (std::size_t p = 0; p < parts.size(); ++p)
            if (!plan.copied[p].empty()) parts[p] = std::make_unique<Imf::InputPart>(*in, static_cast<int>(p));
        std::vector<std::unique_ptr<detail::RankReader>> readers;
        for (const TypePlan& tp : plan.types) readers.push_back(std::make_unique<detail::RankReader>(file, *tp.type, threads));
        std::vector<Figures> figures(plan.types.size());
        std::mutex mutex;

        const Box& w = plan.window;
        const int lines = writer.lines_per_chunk();
        const int band = (kBandRows + lines - 1) / lines * lines;
        const auto width = static_cast<std::size_t>(w.width());
        std::vector<unsigned char> raw(static_cast<std::size_t>(band) * writer.line_bytes());
        for (int y0 = w.ymin; y0 <= w.ymax; y0 += band) {
            const int y1 = std::min(w.ymax, y0 + band - 1);
            std::fill(raw.begin(), raw.end(), 0);
            for (std::size_t p = 0; p < parts.size(); ++p) {
                if (!parts[p]) continue;
                const Imath::Box2i& dw = parts[p]->header().dataWindow();
                const int a = std::max(y0, dw.min.y), b = std::min(y1, dw.max.y);
                if (a > b) continue;
                Imf::FrameBuffer frame;
                for (const CopiedChannel& c : plan.copied[p]) {
                    const detail::ScanlineWriter::Slot& slot = *writer.slot(c.to);
                    frame.insert(c.from, Imf::Slice::Make(c.type, raw.data() + slot.offset, Imath::V2i(w.xmin, y0),
                                                          static_cast<int64_t>(width), y1 - y0 + 1, slot.bytes,
                                                          writer.line_bytes()));
                }
                parts[p]->setFrameBuffer(frame);
                parts[p]->readPixels(a, b);
            }
            for (std::size_t t = 0; t < plan.types.size(); ++t) {
                const Box& tw = plan.types[t].type->data_window;
                const int a = std::max(y0, tw.ymin), b = std::min(y1, tw.ymax);
                if (a > b) continue;
                readers[t]->read(a, b);
                parallel_for(a, b + 1, threads, [&](int from, int to) {
                    Figures found;
                    sort_rows(*readers[t], plan.types[t], writer, w, y0, from, to - 1, raw.data(), found);
                    const std::lock_guard lock(mutex);
                    figures[t].add(found);
                }, 4);
            }
            writer.write(y0, y1 - y0 + 1, raw.data());
        }
        writer.finish();
        for (std::size_t t = 0; t < plan.types.size(); ++t) {
            RepackedType& r = plan.types[t].report;
            r.reordered_pixels = figures[t].reordered;
            r.dropped_coverage = figures[t].dropped;
            r.dropped_pixels = figures[t].dropped_pixels;
            r.dropped_pixel_max = figures[t].pixel_max;
            r.dropped_id_max = figures[t].id_max;
            r.dropped_id_max_at = figures[t].id_max_at;
            r.dropped_non_finite = figures[t].non_finite;
        }
    });

    RepackResult result;
    for (const TypePlan& tp : plan.types) result.types.push_back(tp.report);
    result.warnings = std::move(plan.warnings);
    result.compression = detail::compression_name(plan.compression);
    result.data_window = plan.window;
    result.parts_in = in->parts();
    for (auto c = plan.header.channels().begin(); c != plan.header.channels().end(); ++c) ++result.channels;
    return result;
}

std::size_t unsorted_pixels(const CryptomatteFile& file, const CryptomatteType& type, int threads) {
    require_usable(file, type);
    detail::RankReader reader(file, type, threads);
    std::size_t unsorted = 0;
    std::mutex mutex;
    reader.for_each_block(type.data_window.ymin, type.data_window.ymax, [&](int y0, int y1) {
        parallel_for(y0, y1 + 1, threads, [&](int from, int to) {
            std::size_t found = 0;
            for (int y = from; y < to; ++y)
                for (int x = 0; x < reader.width(); ++x)
                    for (std::size_t r = 1; r < reader.rank_count(); ++r)
                        if (reader.coverages(r, y)[x] > reader.coverages(r - 1, y)[x]) {
                            ++found;
                            break;
                        }
            const std::lock_guard lock(mutex);
            unsorted += found;
        }, 4);
    });
    return unsorted;
}

}  // namespace cryptomatte
