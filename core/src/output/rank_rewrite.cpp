#include "output/rank_rewrite.h"

#include <cryptomatte/id.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/nodes/preview_node.h>

#include "exr/exr_access.h"
#include "exr/rank_reader.h"
#include "exr/scanline_writer.h"
#include "layers.h"
#include "output/atomic_write.h"
#include "output/exr_layouts.h"

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfInputPart.h>
#include <ImfPartType.h>
#include <ImfStdIO.h>
#include <ImfStringAttribute.h>
#include <ImfTileDescriptionAttribute.h>
#include <ImfVersion.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>

namespace cryptomatte::detail {

namespace fs = std::filesystem;

namespace {

constexpr const char* kComponents[4] = {"R", "G", "B", "A"};
// Rows decoded, sorted and compressed at a time: the memory a rewrite holds, whatever the frame.
constexpr int kBandRows = 64;
// What named coverage may leave of a pixel and still leave no background: float roundings.
constexpr double kNoBackground = 1e-6;
// Named coverage of a joined pixel above 1 by more than this: inputs that overlap (warned).
constexpr double kOverfull = 1e-5;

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

std::string describe(const Box& b) { return fmt::format("({}, {}) - ({}, {})", b.xmin, b.ymin, b.xmax, b.ymax); }

// Rank r's output channels: layer r / 2, R and G or B and A.
std::pair<std::string, std::string> rank_channels(const std::string& type, std::size_t r) {
    const std::string layer = fmt::format("{}{:02d}.", type, r / 2);
    return {layer + kComponents[2 * (r % 2)], layer + kComponents[2 * (r % 2) + 1]};
}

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

// A pixel's ranks as they are gathered: one entry per ID (coverage added), then sorted.
struct PixelRanks {
    std::vector<Entry> entries;
    std::size_t n = 0;
    bool reordered = false;
    bool background = false;  // some source held ID 0 at the pixel

    void clear() {
        n = 0;
        reordered = background = false;
    }
    void add(Id id, float coverage) {
        if (id == 0 && coverage == 0.0f) return;  // an empty rank
        for (std::size_t k = 0; k < n; ++k)
            if (entries[k].id == id) {
                entries[k].coverage += coverage;
                reordered = true;
                return;
            }
        if (n == entries.size()) entries.push_back({});
        entries[n++] = {id, coverage};
    }
    // Insertion sort: ranks are few and mostly in order already.
    void sort() {
        for (std::size_t i = 1; i < n; ++i) {
            const Entry e = entries[i];
            std::size_t j = i;
            for (; j > 0 && before(e, entries[j - 1]); --j) entries[j] = entries[j - 1];
            if (j != i) reordered = true;
            entries[j] = e;
        }
    }
    // The background as what the named IDs leave: several sources each count the others'
    // objects in their own share.
    void background_from_named() {
        std::size_t kept = 0;
        double named = 0.0;
        for (std::size_t k = 0; k < n; ++k) {
            if (entries[k].id == 0) {
                background = true;
                continue;
            }
            if (std::isfinite(entries[k].coverage)) named += entries[k].coverage;
            entries[kept++] = entries[k];
        }
        n = kept;
        // Float sums of coverages that fill the pixel fall short of 1 by a rounding or two.
        if (background && named < 1.0 - kNoBackground) {
            if (n == entries.size()) entries.push_back({});
            entries[n++] = {0, static_cast<float>(1.0 - named)};
        }
    }
    bool same_as(const PixelRanks& o) const noexcept {
        if (n != o.n) return false;
        for (std::size_t k = 0; k < n; ++k)
            if (entries[k].id != o.entries[k].id ||
                std::memcmp(&entries[k].coverage, &o.entries[k].coverage, sizeof(float)) != 0)
                return false;
        return true;
    }
};

// What a band's rows found, per type.
struct Figures {
    std::size_t reordered = 0;
    std::size_t overfull = 0;  // joined pixels whose named coverage sums above 1
    double overfull_max = 0.0;
    std::size_t non_finite = 0;  // dropped ranks whose coverage is NaN or infinite
    double dropped = 0.0;
    std::size_t dropped_pixels = 0;
    double pixel_max = 0.0;
    double id_max = 0.0;
    std::optional<std::pair<int, int>> id_max_at;
    // Agree: the first pixel in row order where two sources differ, and which.
    std::optional<std::pair<int, int>> differs_at;
    std::size_t differs_from = 0, differs_source = 0;

    static bool row_order(const std::pair<int, int>& a, const std::pair<int, int>& b) {
        return std::pair(a.second, a.first) < std::pair(b.second, b.first);
    }
    void add(const Figures& o) {
        reordered += o.reordered;
        overfull += o.overfull;
        overfull_max = std::max(overfull_max, o.overfull_max);
        non_finite += o.non_finite;
        dropped += o.dropped;
        dropped_pixels += o.dropped_pixels;
        pixel_max = std::max(pixel_max, o.pixel_max);
        if (o.id_max > id_max || (o.id_max == id_max && o.id_max_at && id_max_at && row_order(*o.id_max_at, *id_max_at))) {
            id_max = o.id_max;
            id_max_at = o.id_max_at;
        }
        if (!id_max_at) id_max_at = o.id_max_at;
        if (o.differs_at && (!differs_at || row_order(*o.differs_at, *differs_at))) {
            differs_at = o.differs_at;
            differs_from = o.differs_from;
            differs_source = o.differs_source;
        }
    }
};

// Where a type's output channels sit in the writer's lines.
struct TypeSlots {
    std::vector<std::size_t> ids, coverages, preview;
};

}  // namespace

std::string one_part_problem(const Imf::Header& h, int p) {
    const std::string part = h.hasName() ? fmt::format("part {} ({})", p, h.name()) : fmt::format("part {}", p);
    if (h.hasType() && (h.type() == Imf::DEEPSCANLINE || h.type() == Imf::DEEPTILE))
        return part + " holds deep data, which one flat scanline part cannot hold";
    if (h.hasTileDescription() && h.tileDescription().mode != Imf::ONE_LEVEL)
        return part + " is mip-mapped; one scanline part would lose its levels";
    for (auto c = h.channels().begin(); c != h.channels().end(); ++c)
        if (c.channel().xSampling != 1 || c.channel().ySampling != 1)
            return fmt::format("{}: channel {} is subsampled, which a part of Cryptomatte ranks cannot hold", part,
                               c.name());
    return {};
}

RankRewrite::RankRewrite(CopiedFile copied, std::vector<RewrittenType> types, RankJoin join,
                         Imf::Compression compression, bool sidecar_manifests, fs::path output,
                         const std::vector<fs::path>& protected_paths)
    : copied_(std::move(copied)), types_(std::move(types)), join_(join), compression_(compression),
      output_(std::move(output)) {
    const std::string& name = copied_.name;
    const Imf::MultiPartInputFile& in = *copied_.exr;

    // Every part must fit one scanline part; the window is the union of every part's and source's.
    for (int p = 0; p < in.parts(); ++p) {
        if (const std::string problem = one_part_problem(in.header(p), p); !problem.empty())
            throw Error(name, {}, problem + "; refused");
        const Box box = to_box(in.header(p).dataWindow());
        window_ = p == 0 ? box : window_.united(box);
    }
    for (const RewrittenType& t : types_)
        for (const RankSource& s : t.sources) window_ = window_.united(s.type->data_window);
    refuse_huge_union(window_, name);
    // What a source or the beauty does not cover is missing from the output there: said.
    for (const RewrittenType& t : types_)
        for (const RankSource& s : t.sources)
            if (join_ == RankJoin::Add && t.sources.size() > 1 && s.type->data_window != window_)
                warnings_.push_back({s.file->path().string(), s.type->name(),
                                     fmt::format("its data window {} is not the output's {}: its objects are missing "
                                                 "outside it",
                                                 describe(s.type->data_window), describe(window_)),
                                     "window-differs"});
    Box beauty;
    for (int p = 0; p < in.parts(); ++p) {
        const Box box = to_box(in.header(p).dataWindow());
        beauty = p == 0 ? box : beauty.united(box);
    }
    if (copied_.covers_output && beauty != window_)
        warnings_.push_back({name, {}, fmt::format("the beauty's data window {} is not the output's {}: its channels "
                                                   "are 0 outside it (--beauty gives another file)",
                                                   describe(beauty), describe(window_)),
                             "window-differs"});

    std::set<std::string> keys;
    Imf::ChannelList channels;
    const auto add = [&](const std::string& channel, Imf::PixelType type) {
        check_exr_name(output_, channel, "channel");
        if (channels.findChannel(channel))
            throw Error(name, {}, fmt::format("two channels of the output would be named {}; refused", channel));
        channels.insert(channel, Imf::Channel(type));
    };
    copied_channels_.resize(static_cast<std::size_t>(in.parts()));
    for (const RewrittenType& t : types_) {
        if (!keys.insert(t.key).second)
            throw Error(name, t.name, fmt::format("two types would have the metadata key {}", t.key));
        for (std::size_t r = 0; r < t.ranks + t.ranks % 2; ++r) {  // hosts read four channels a layer
            const auto [id, coverage] = rank_channels(t.name, r);
            add(id, Imf::FLOAT);
            add(coverage, Imf::FLOAT);
        }
        if (t.preview == PreviewChoice::Make)
            for (int c = 0; c < 3; ++c) add(t.name + "." + kComponents[c], Imf::HALF);
        if (t.preview == PreviewChoice::Keep)
            for (const ChannelRef& c : t.sources.front().type->layout.preview) {
                const std::string to = t.name + "." + std::string(split_layer_channel(c.name).second);
                add(to, imf_type(c.type));
                copied_channels_[static_cast<std::size_t>(c.part)].push_back({c.name, to, imf_type(c.type)});
            }
    }
    for (int p = 0; p < in.parts(); ++p) {
        const Imf::Header& h = in.header(p);
        const auto skipped = [&](const char* channel) { return copied_.skipped_channels.count({p, channel}) > 0; };
        // A part any of whose names is taken gives every channel its name, so a layer (R, G, B,
        // A of one part) is never split between two spellings.
        bool prefixed = false;
        for (auto c = h.channels().begin(); c != h.channels().end(); ++c)
            prefixed |= !skipped(c.name()) && channels.findChannel(c.name()) != nullptr;
        if (prefixed && !h.hasName())
            throw Error(name, {}, fmt::format("part {} has no name and repeats the channel names of an earlier part, "
                                              "which one part cannot hold; refused",
                                              p));
        for (auto c = h.channels().begin(); c != h.channels().end(); ++c) {
            if (skipped(c.name())) continue;
            const std::string to = prefixed ? h.name() + "." + c.name() : std::string(c.name());
            add(to, c.channel().type);
            copied_channels_[static_cast<std::size_t>(p)].push_back({c.name(), to, c.channel().type});
        }
    }

    // Attributes: part 0's, then those only later parts hold; the rewritten types' metadata anew.
    for (int p = 0; p < in.parts(); ++p)
        for (auto it = in.header(p).begin(); it != in.header(p).end(); ++it) {
            const std::string attribute = it.name();
            if (own_attribute(attribute)) continue;
            if (std::any_of(copied_.skipped_keys.begin(), copied_.skipped_keys.end(),
                            [&](const std::string& key) { return is_metadata_of(attribute, key); }))
                continue;
            if (p == 0) {
                header_.insert(attribute, it.attribute());
                continue;
            }
            const auto kept = header_.find(attribute);
            if (kept == header_.end()) header_.insert(attribute, it.attribute());
            else if (!same_value(kept.attribute(), it.attribute()))
                warnings_.push_back({name, {}, fmt::format("part {} holds another value of the attribute {}; the "
                                                           "output keeps part 0's",
                                                           p, attribute),
                                     "attribute-differs"});
        }
    for (RewrittenType& t : types_) {
        const std::string prefix = "cryptomatte/" + t.key + "/";
        header_.insert(prefix + "name", Imf::StringAttribute(t.name));
        header_.insert(prefix + "hash", Imf::StringAttribute(t.hash));
        header_.insert(prefix + "conversion", Imf::StringAttribute(t.conversion));
        t.report.name = t.name;
        t.report.ranks_out = t.ranks;
        if (!t.manifest) continue;
        t.report.names = t.manifest->size();
        std::string json = t.manifest->to_json({output_.string(), t.name});
        if (sidecar_manifests) {
            const std::string sidecar = output_.stem().string() + "." + t.name + ".json";
            if (sidecar.find('/') != std::string::npos)
                throw Error(output_.string(), t.name, "a type name with '/' cannot name a sidecar manifest");
            t.report.sidecar = output_.parent_path() / sidecar;
            for (const auto& [path, text] : sidecars_)
                if (path == t.report.sidecar)
                    throw Error(path.string(), {}, "two types would write this sidecar manifest; refused");
            header_.insert(prefix + "manif_file", Imf::StringAttribute(sidecar));
            sidecars_.emplace_back(t.report.sidecar, std::move(json));
        } else {
            header_.insert(prefix + "manifest", Imf::StringAttribute(json));
        }
    }
    for (auto it = header_.begin(); it != header_.end(); ++it) check_exr_name(output_, it.name(), "attribute");
    header_.dataWindow() = Imath::Box2i({window_.xmin, window_.ymin}, {window_.xmax, window_.ymax});
    header_.channels() = channels;
    header_.compression() = compression_;
    header_.lineOrder() = Imf::INCREASING_Y;

    check_output_path(output_, WriteOptions{protected_paths});
    for (const auto& [path, json] : sidecars_) check_output_path(path, WriteOptions{protected_paths});
}

std::size_t RankRewrite::channel_count() const noexcept {
    std::size_t n = 0;
    for (auto c = header_.channels().begin(); c != header_.channels().end(); ++c) ++n;
    return n;
}

namespace {

// One type's rows [y0, y1] of a band into the output lines (`raw`, from output row `band_y0`).
void join_rows(const RewrittenType& t, const std::vector<std::unique_ptr<RankReader>>& readers, RankJoin join,
               const TypeSlots& slots, const ScanlineWriter& writer, const Box& window, int band_y0, int y0, int y1,
               unsigned char* raw, Figures& figures) {
    const std::size_t ranks_out = t.ranks;
    const std::size_t palette = std::min<std::size_t>(4, ranks_out);
    PixelRanks pixel, other;
    pixel.entries.resize(16);
    other.entries.resize(16);
    const auto gather = [&](std::size_t s, int x, int y, PixelRanks& into) {
        const RankReader& reader = *readers[s];
        const auto at = static_cast<std::size_t>(x - reader.xmin());
        for (std::size_t r = 0; r < reader.rank_count(); ++r)
            into.add(id_from_float(reader.ids(r, y)[at]), reader.coverages(r, y)[at]);
    };
    for (int y = y0; y <= y1; ++y) {
        unsigned char* line = raw + static_cast<std::size_t>(y - band_y0) * writer.line_bytes();
        for (int x = window.xmin; x <= window.xmax; ++x) {
            pixel.clear();
            bool covered = false;
            for (std::size_t s = 0; s < t.sources.size(); ++s) {
                if (!t.sources[s].type->data_window.contains(x, y)) continue;
                if (join == RankJoin::Add || !covered) {
                    gather(s, x, y, pixel);
                    if (join == RankJoin::Agree) pixel.sort();
                    covered = true;
                    continue;
                }
                other.clear();
                gather(s, x, y, other);
                other.sort();
                if (!figures.differs_at && !other.same_as(pixel)) {
                    figures.differs_at = {x, y};
                    std::size_t first = 0;
                    while (!t.sources[first].type->data_window.contains(x, y)) ++first;
                    figures.differs_from = first;
                    figures.differs_source = s;
                }
            }
            if (!covered) continue;
            if (join == RankJoin::Add) {
                if (t.sources.size() > 1) pixel.background_from_named();
                pixel.sort();
            }
            figures.reordered += pixel.reordered;
            std::size_t n = pixel.n;
            std::vector<Entry>& entries = pixel.entries;
            if (join == RankJoin::Add && t.sources.size() > 1) {
                double named = 0.0;
                for (std::size_t k = 0; k < n; ++k)
                    if (entries[k].id != 0 && std::isfinite(entries[k].coverage)) named += entries[k].coverage;
                if (named > 1.0 + kOverfull) {
                    ++figures.overfull;
                    figures.overfull_max = std::max(figures.overfull_max, named);
                }
            }
            if (n > ranks_out && !t.background_competes) {
                // The background's ID 0 is no name: cut first, so no named coverage makes way for it.
                const auto end = std::stable_partition(entries.begin(), entries.begin() + static_cast<std::ptrdiff_t>(n),
                                                       [](const Entry& e) { return e.id != 0; });
                n = static_cast<std::size_t>(end - entries.begin());
            }
            const std::size_t column = static_cast<std::size_t>(x - window.xmin);
            for (std::size_t r = 0; r < std::min(n, ranks_out); ++r) {
                const float id = id_to_float(entries[r].id);
                std::memcpy(line + slots.ids[r] + column * 4, &id, 4);
                std::memcpy(line + slots.coverages[r] + column * 4, &entries[r].coverage, 4);
            }
            double lost = 0.0;
            for (std::size_t r = ranks_out; r < n; ++r) {
                if (entries[r].id == 0) continue;  // the background is no name: no matte loses it
                if (!std::isfinite(entries[r].coverage)) {
                    ++figures.non_finite;
                    continue;
                }
                lost += entries[r].coverage;
                if (entries[r].coverage > figures.id_max) {
                    figures.id_max = entries[r].coverage;
                    figures.id_max_at = {x, y};
                }
            }
            if (lost != 0.0) {
                figures.dropped += lost;
                ++figures.dropped_pixels;
                figures.pixel_max = std::max(figures.pixel_max, lost);
            }
            if (!slots.preview.empty()) {
                float rgb[3] = {0, 0, 0};
                for (std::size_t r = 0; r < std::min(n, palette); ++r) {
                    if (entries[r].coverage == 0.0f) continue;
                    const auto colour = preview_color(entries[r].id);
                    for (int c = 0; c < 3; ++c) rgb[c] += colour[c] * entries[r].coverage;
                }
                for (int c = 0; c < 3; ++c) {
                    const unsigned short bits = half(rgb[c]).bits();
                    std::memcpy(line + slots.preview[static_cast<std::size_t>(c)] + column * 2, &bits, 2);
                }
            }
        }
    }
}

}  // namespace

void RankRewrite::write(int threads) {
    OutputGroup outputs;
    for (const auto& [path, json] : sidecars_) outputs.add(path);
    const AtomicOutput& exr = outputs.add(output_);
    outputs.write([&] {
        std::size_t at = 0;
        for (const auto& [path, json] : sidecars_) write_text(outputs.temporary(at++), json);
        ScanlineWriter writer(exr.temporary(), header_, threads);
        const Imf::MultiPartInputFile& in = *copied_.exr;
        std::vector<std::unique_ptr<Imf::InputPart>> parts(copied_channels_.size());
        for (std::size_t p = 0; p < parts.size(); ++p)
            if (!copied_channels_[p].empty())
                parts[p] = std::make_unique<Imf::InputPart>(const_cast<Imf::MultiPartInputFile&>(in), static_cast<int>(p));
        std::vector<std::vector<std::unique_ptr<RankReader>>> readers(types_.size());
        std::vector<TypeSlots> slots(types_.size());
        for (std::size_t t = 0; t < types_.size(); ++t) {
            for (const RankSource& s : types_[t].sources)
                readers[t].push_back(std::make_unique<RankReader>(*s.file, *s.type, threads));
            for (std::size_t r = 0; r < types_[t].ranks + types_[t].ranks % 2; ++r) {
                const auto [id, coverage] = rank_channels(types_[t].name, r);
                slots[t].ids.push_back(writer.slot(id)->offset);
                slots[t].coverages.push_back(writer.slot(coverage)->offset);
            }
            if (types_[t].preview == PreviewChoice::Make)
                for (int c = 0; c < 3; ++c)
                    slots[t].preview.push_back(writer.slot(types_[t].name + "." + kComponents[c])->offset);
        }
        std::vector<Figures> figures(types_.size());
        std::mutex mutex;

        const Box& w = window_;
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
                for (const CopiedChannel& c : copied_channels_[p]) {
                    const ScanlineWriter::Slot& slot = *writer.slot(c.to);
                    frame.insert(c.from, Imf::Slice::Make(c.type, raw.data() + slot.offset, Imath::V2i(w.xmin, y0),
                                                          static_cast<int64_t>(width), y1 - y0 + 1, slot.bytes,
                                                          writer.line_bytes()));
                }
                try {
                    parts[p]->setFrameBuffer(frame);
                    parts[p]->readPixels(a, b);
                } catch (const std::exception& e) {
                    throw Error(copied_.name, {}, fmt::format("cannot read rows {} to {}: {}", a, b, e.what()));
                }
            }
            for (std::size_t t = 0; t < types_.size(); ++t) {
                int a = y1 + 1, b = y0 - 1;  // the band's rows some source holds
                for (std::size_t s = 0; s < types_[t].sources.size(); ++s) {
                    const Box& tw = types_[t].sources[s].type->data_window;
                    const int sa = std::max(y0, tw.ymin), sb = std::min(y1, tw.ymax);
                    if (sa > sb) continue;
                    readers[t][s]->read(sa, sb);
                    a = std::min(a, sa);
                    b = std::max(b, sb);
                }
                if (a > b) continue;
                parallel_for(a, b + 1, threads, [&](int from, int to) {
                    Figures found;
                    join_rows(types_[t], readers[t], join_, slots[t], writer, w, y0, from, to - 1, raw.data(), found);
                    const std::lock_guard lock(mutex);
                    figures[t].add(found);
                }, 4);
            }
            // The first pixel in row order where tiles differ, of any type.
            std::optional<std::size_t> differs;
            for (std::size_t t = 0; t < types_.size(); ++t)
                if (figures[t].differs_at &&
                    (!differs || Figures::row_order(*figures[t].differs_at, *figures[*differs].differs_at)))
                    differs = t;
            if (differs) {
                const Figures& f = figures[*differs];
                const RankSource& first = types_[*differs].sources[f.differs_from];
                const RankSource& other = types_[*differs].sources[f.differs_source];
                throw Error(other.file->path().string(), other.type->name(),
                            fmt::format("pixel ({}, {}) holds other ranks than in {}, where the tiles overlap; "
                                        "tiles must agree there (refused, nothing written)",
                                        f.differs_at->first, f.differs_at->second, first.file->path().string()));
            }
            writer.write(y0, y1 - y0 + 1, raw.data());
        }
        writer.finish();
        for (std::size_t t = 0; t < types_.size(); ++t) {
            RepackedType& r = types_[t].report;
            r.reordered_pixels = figures[t].reordered;
            r.dropped_coverage = figures[t].dropped;
            r.dropped_pixels = figures[t].dropped_pixels;
            r.dropped_pixel_max = figures[t].pixel_max;
            r.dropped_id_max = figures[t].id_max;
            r.dropped_id_max_at = figures[t].id_max_at;
            r.dropped_non_finite = figures[t].non_finite;
            if (figures[t].overfull > 0)
                warnings_.push_back({output_.string(), types_[t].name,
                                     fmt::format("{} pixels hold named coverage summing above 1 (up to {:.4f}) once "
                                                 "joined: do the inputs overlap? --mode objects adds their coverage",
                                                 figures[t].overfull, figures[t].overfull_max),
                                     "coverage-above-one"});
        }
    });
}

}  // namespace cryptomatte::detail
