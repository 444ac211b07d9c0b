#include "exr/part_headers.h"

#include "exr/core_context.h"
#include "exr/exr_access.h"

#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <ImfTileDescription.h>

#include <openexr.h>

#include <algorithm>
#include <deque>
#include <set>

namespace cryptomatte::detail {

namespace {

ChannelType channel_type(Imf::PixelType type) {
    switch (type) {
        case Imf::HALF: return ChannelType::Half;
        case Imf::FLOAT: return ChannelType::Float;
        default: return ChannelType::UInt;
    }
}

ChannelType channel_type(exr_pixel_type_t type) {
    switch (type) {
        case EXR_PIXEL_HALF: return ChannelType::Half;
        case EXR_PIXEL_FLOAT: return ChannelType::Float;
        default: return ChannelType::UInt;
    }
}

constexpr std::string_view kTiledImage = "tiledimage";
constexpr std::string_view kScanlineImage = "scanlineimage";

Box to_box(const exr_attr_box2i_t& b) noexcept { return Box{b.min.x, b.min.y, b.max.x, b.max.y}; }

std::string_view view(const exr_attr_string_t& s) noexcept {
    return s.str && s.length > 0 ? std::string_view(s.str, static_cast<std::size_t>(s.length)) : std::string_view();
}

// OpenEXR's reader checks each header (Header::sanityCheck) where OpenEXRCore lets some through,
// an inverted data window for one: the same checks on what Core read, so that a file either
// reader would refuse goes to OpenEXR's reader, which says why.
bool passes_openexr_checks(exr_const_context_t context, int p, const PartHeader& part, exr_storage_t storage,
                           bool multipart) {
    float aspect = 1, width = 1;
    exr_attr_v2f_t centre{};
    exr_lineorder_t order{};
    if (exr_get_pixel_aspect_ratio(context, p, &aspect) != EXR_ERR_SUCCESS ||
        exr_get_screen_window_center(context, p, &centre) != EXR_ERR_SUCCESS ||
        exr_get_screen_window_width(context, p, &width) != EXR_ERR_SUCCESS ||
        exr_get_lineorder(context, p, &order) != EXR_ERR_SUCCESS)
        return false;
    const auto box = [](const Box& b) { return Imath::Box2i({b.xmin, b.ymin}, {b.xmax, b.ymax}); };
    try {
        Imf::Header header(box(part.display_window), box(part.data_window), aspect, Imath::V2f(centre.x, centre.y),
                           width, static_cast<Imf::LineOrder>(order), part.compression);
        for (const PartChannel& c : part.channels) {
            const Imf::PixelType type = c.type == ChannelType::Half    ? Imf::HALF
                                        : c.type == ChannelType::Float ? Imf::FLOAT
                                                                       : Imf::UINT;
            header.channels().insert(c.name, Imf::Channel(type, c.x_sampling, c.y_sampling));
        }
        const bool tiled = storage == EXR_STORAGE_TILED || storage == EXR_STORAGE_DEEP_TILED;
        if (tiled) {
            uint32_t x = 0, y = 0;
            exr_tile_level_mode_t level{};
            exr_tile_round_mode_t round{};
            if (exr_get_tile_descriptor(context, p, &x, &y, &level, &round) != EXR_ERR_SUCCESS) return false;
            header.setTileDescription(Imf::TileDescription(x, y, static_cast<Imf::LevelMode>(level),
                                                           static_cast<Imf::LevelRoundingMode>(round)));
        }
        if (part.name) header.setName(*part.name);
        static const std::string kTypes[] = {Imf::SCANLINEIMAGE, Imf::TILEDIMAGE, Imf::DEEPSCANLINE, Imf::DEEPTILE};
        if (multipart || !part.image) header.setType(kTypes[storage]);
        header.sanityCheck(tiled, multipart);
    } catch (const std::exception&) {
        return false;
    }
    return true;
}

std::optional<PartHeader> core_part(exr_const_context_t context, int p, bool multipart, bool tiled_flag) {
    PartHeader part;
    exr_storage_t storage{};
    exr_compression_t compression{};
    exr_attr_box2i_t data{}, display{};
    const exr_attr_chlist_t* channels = nullptr;
    int32_t count = 0;
    if (exr_get_storage(context, p, &storage) != EXR_ERR_SUCCESS || storage < 0 || storage >= EXR_STORAGE_LAST_TYPE ||
        exr_get_compression(context, p, &compression) != EXR_ERR_SUCCESS ||
        exr_get_data_window(context, p, &data) != EXR_ERR_SUCCESS ||
        exr_get_display_window(context, p, &display) != EXR_ERR_SUCCESS ||
        exr_get_channels(context, p, &channels) != EXR_ERR_SUCCESS || !channels ||
        exr_get_attribute_count(context, p, &count) != EXR_ERR_SUCCESS)
        return std::nullopt;
    part.image = storage == EXR_STORAGE_SCANLINE || storage == EXR_STORAGE_TILED;
    // A single-part image is what its version flags say for OpenEXR, whatever its type
    // attribute says (Core goes by the attribute): where they differ, OpenEXR reads it.
    if (!multipart && part.image && storage != (tiled_flag ? EXR_STORAGE_TILED : EXR_STORAGE_SCANLINE))
        return std::nullopt;
    part.compression = static_cast<Imf::Compression>(compression);
    part.data_window = to_box(data);
    part.display_window = to_box(display);
    for (int c = 0; c < channels->num_channels; ++c) {
        const exr_attr_chlist_entry_t& entry = channels->entries[c];
        part.channels.push_back({std::string(view(entry.name)), channel_type(entry.pixel_type), entry.x_sampling,
                                 entry.y_sampling});
    }
    for (int32_t i = 0; i < count; ++i) {
        const exr_attribute_t* attribute = nullptr;
        if (exr_get_attribute_by_index(context, p, EXR_ATTR_LIST_SORTED_ORDER, i, &attribute) != EXR_ERR_SUCCESS ||
            !attribute || !attribute->name)
            return std::nullopt;
        if (attribute->type != EXR_ATTR_STRING || !attribute->string) continue;
        const std::string_view name(attribute->name);
        part.strings.emplace_back(name, view(*attribute->string));
        if (name == "name") part.name = std::string(view(*attribute->string));
    }
    // OpenEXR's reader gives a single-part image the type its version flags say, with or
    // without a type attribute: the same here.
    if (!multipart && part.image) {
        std::erase_if(part.strings, [](const auto& attribute) { return attribute.first == "type"; });
        const std::string_view type = storage == EXR_STORAGE_TILED ? kTiledImage : kScanlineImage;
        const auto at = std::lower_bound(part.strings.begin(), part.strings.end(), std::string_view("type"),
                                         [](const auto& attribute, std::string_view n) { return attribute.first < n; });
        part.strings.insert(at, {"type", type});
    }
    if (!passes_openexr_checks(context, p, part, storage, multipart)) return std::nullopt;
    return part;
}

// What OpenEXR's reader requires of a multi-part file beyond each header's own checks: every
// part named, no two alike, and the attributes all parts share the same in each. A time code
// or chromaticities, which it also compares, sends the file to it.
bool shares_what_openexr_requires(exr_const_context_t context, const std::vector<PartHeader>& parts) {
    std::set<std::string> names;
    float first_aspect = 0;
    for (std::size_t p = 0; p < parts.size(); ++p) {
        if (!parts[p].name || !names.insert(*parts[p].name).second) return false;
        if (parts[p].display_window != parts.front().display_window) return false;
        float aspect = 0;
        if (exr_get_pixel_aspect_ratio(context, static_cast<int>(p), &aspect) != EXR_ERR_SUCCESS) return false;
        if (p == 0) first_aspect = aspect;
        else if (aspect != first_aspect) return false;
        int32_t count = 0;
        if (exr_get_attribute_count(context, static_cast<int>(p), &count) != EXR_ERR_SUCCESS) return false;
        for (int32_t i = 0; i < count; ++i) {
            const exr_attribute_t* attribute = nullptr;
            if (exr_get_attribute_by_index(context, static_cast<int>(p), EXR_ATTR_LIST_FILE_ORDER, i, &attribute) !=
                    EXR_ERR_SUCCESS ||
                !attribute || attribute->type == EXR_ATTR_TIMECODE || attribute->type == EXR_ATTR_CHROMATICITIES)
                return false;
        }
    }
    return true;
}

}  // namespace

std::shared_ptr<const FileHeaders> read_file_headers(std::shared_ptr<const CoreReadContext> core,
                                                     const HeaderCheck& check) {
    if (!core || !core->header_clean()) return nullptr;
    const exr_const_context_t context = core->get();
    int parts = 0;
    if (exr_get_count(context, &parts) != EXR_ERR_SUCCESS || parts <= 0) return nullptr;
    const bool multipart = (check.version & 0x1000) != 0;
    auto headers = std::make_shared<FileHeaders>();
    for (int p = 0; p < parts; ++p) {
        std::optional<PartHeader> part = core_part(context, p, multipart, (check.version & 0x200) != 0);
        if (!part) return nullptr;
        headers->parts.push_back(std::move(*part));
    }
    if (multipart && !shares_what_openexr_requires(context, headers->parts)) return nullptr;
    headers->source = std::move(core);
    return headers;
}

std::shared_ptr<const FileHeaders> read_file_headers(const ExrInput& exr) {
    auto headers = std::make_shared<FileHeaders>();
    auto strings = std::make_shared<std::deque<std::string>>();  // never moves what it holds
    const auto keep = [&strings](std::string text) { return std::string_view(strings->emplace_back(std::move(text))); };
    for (int p = 0; p < exr->parts(); ++p) {
        const Imf::Header& header = exr->header(p);
        PartHeader part;
        if (header.hasName()) part.name = header.name();
        part.data_window = to_box(header.dataWindow());
        part.display_window = to_box(header.displayWindow());
        part.compression = header.compression();
        part.image = !header.hasType() || header.type() == Imf::SCANLINEIMAGE || header.type() == Imf::TILEDIMAGE;
        for (auto c = header.channels().begin(); c != header.channels().end(); ++c)
            part.channels.push_back({c.name(), channel_type(c.channel().type), c.channel().xSampling,
                                     c.channel().ySampling});
        for (auto it = header.begin(); it != header.end(); ++it)
            if (const auto* text = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
                part.strings.emplace_back(keep(it.name()), keep(text->value()));
        headers->parts.push_back(std::move(part));
    }
    headers->source = std::move(strings);
    return headers;
}

}  // namespace cryptomatte::detail
