#include <cryptomatte/accelerators.h>
#include <cryptomatte/error.h>
#include <cryptomatte/image_io.h>

#include "ascii.h"
#include "output/exr_layouts.h"
#include <cryptomatte/parallel.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <Imath/half.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfMultiPartInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>

#include "accelerator_log.h"
#include "program_location.h"
#include "output/atomic_write.h"
#include "exr/chunk_table.h"
#include "exr/chunk_writer.h"
#include "exr/compression.h"
#include "exr/exr_access.h"
#include "output/oiio_plugin.h"
#include "exr/rank_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <dlfcn.h>
#include <fcntl.h>
#include <cerrno>
#include <cstring>
#include <link.h>
#include <set>
#include <unistd.h>

namespace cryptomatte {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const fs::path& path) { return detail::ascii_lower(path.extension().string()); }

bool same_file(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

// OpenEXR would keep one of two channels of a name, silently.
void refuse_repeated_channels(const std::string& file, const std::vector<std::string>& channels) {
    std::set<std::string_view> seen;
    for (const std::string& c : channels)
        if (!seen.insert(c).second) throw Error(file, {}, fmt::format("two channels are named {}", c));
}

// EXR has no empty data window: an image without pixels is written as one 0 at the corner.
const FloatImage& writable(const FloatImage& image, FloatImage& storage) {
    if (!image.window.empty()) return image;
    const Box& d = image.display_window;
    storage = FloatImage(Box{d.xmin, d.ymin, d.xmin, d.ymin}, d, image.channels);
    storage.metadata = image.metadata;
    return storage;
}

Imf::PixelType pixel_type(const WriteOptions& options) noexcept { return options.half ? Imf::HALF : Imf::FLOAT; }

// Slices of every channel of `image` into `frame_buffer`: the floats themselves, or, for half
// outputs, their values rounded to half in `halves` (OpenEXR's writer does not convert).
void add_slices(Imf::FrameBuffer& frame_buffer, const FloatImage& image, Imf::PixelType type,
                std::vector<half>& halves) {
    const Box& w = image.window;
    const std::size_t width = static_cast<std::size_t>(w.width());
    if (type == Imf::HALF) halves.assign(image.pixels.begin(), image.pixels.end());
    for (std::size_t c = 0; c < image.channels.size(); ++c) {
        char* base = type == Imf::HALF ? reinterpret_cast<char*>(halves.data() + c * image.plane_size())
                                       : reinterpret_cast<char*>(const_cast<float*>(image.plane(c)));
        const std::size_t size = type == Imf::HALF ? sizeof(half) : sizeof(float);
        frame_buffer.insert(image.channels[c], Imf::Slice::Make(type, base, Imath::V2i(w.xmin, w.ymin), w.width(),
                                                                w.height(), size, size * width));
    }
}

// The header and frame buffer of one float image, its channels stored as `type`.
struct ExrLayout {
    Imf::Header header;
    Imf::FrameBuffer frame_buffer;
    std::vector<half> halves;  // what the frame buffer points at, for half outputs
};

Imf::Header image_header(const FloatImage& image, Imf::Compression compression, Imf::PixelType type) {
    const Box& w = image.window;
    Imf::Header header = detail::exr_header(image.display_window.empty() ? w : image.display_window, w, compression);
    for (const auto& [key, value] : image.metadata)
        if (!detail::set_by_the_writer(key)) header.insert(key, Imf::StringAttribute(value));
    for (const std::string& name : image.channels) header.channels().insert(name, Imf::Channel(type));
    return header;
}

ExrLayout exr_layout(const FloatImage& image, Imf::Compression compression, Imf::PixelType type) {
    ExrLayout layout{image_header(image, compression, type), {}, {}};
    add_slices(layout.frame_buffer, image, type, layout.halves);
    return layout;
}

// Every channel, attribute (and part) name an EXR output of `image` holds, checked before any work.
void check_exr_names(const fs::path& output, const FloatImage& image, std::string_view part = {}) {
    for (const std::string& c : image.channels) check_exr_name(output, c, "channel");
    for (const auto& [key, value] : image.metadata) check_exr_name(output, key, "attribute");
    if (!part.empty()) check_exr_name(output, part, "part");
}

// Core's chunk writer for every lossless compression, else (turned off, say) OpenEXR's; `target`
// is the output the temporary `path` becomes, for the report.
void write_exr(const fs::path& path, const fs::path& target, const FloatImage& given, Imf::Compression compression,
               Imf::PixelType type, int threads) {
    FloatImage storage;
    const FloatImage& image = writable(given, storage);
    const detail::ChunkWriteOutcome outcome = detail::write_exr_chunks(path, image, compression, type, threads);
    detail::report_accelerator(kChunkWriter, target.string(), outcome.decline, outcome.detail);
    if (outcome.written()) return;
    const ExrLayout layout = exr_layout(image, compression, type);
    Imf::OutputFile out(path.c_str(), layout.header, threads);
    out.setFrameBuffer(layout.frame_buffer);
    out.writePixels(image.window.height());
}

struct OiioPlugin {
    CryptomatteOiioWrite write = nullptr;
    CryptomatteOiioRead read = nullptr;
};

// Where the plugin may be, first to last. Nothing here is an absolute path of the machine that
// built the library, so an install (or a build tree) works wherever it is moved:
//   - $CRYPTOMATTE_PLUGIN_DIR;
//   - the folder the installed CMake package names for a consumer (cryptomatteConfig.cmake
//     compiles it into the consumer as cryptomatte_package_plugin_dir());
//   - <folder>/<libdir>/cryptomatte for the folder above the program (or module) holding this
//     code, and the two above that: <prefix>/bin/cryptomatte finds <prefix>/lib/cryptomatte, and
//     build/tests/test_x finds build/lib/cryptomatte, where the build puts it.
std::vector<fs::path> plugin_folders() {
    std::vector<fs::path> folders;
    if (const char* dir = std::getenv("CRYPTOMATTE_PLUGIN_DIR")) folders.emplace_back(dir);
    if (cryptomatte_package_plugin_dir)
        if (const char* dir = cryptomatte_package_plugin_dir()) folders.emplace_back(dir);
    fs::path here = detail::file_holding_core().parent_path();
    for (int up = 0; up < 3 && !here.empty(); ++up, here = here.parent_path()) {
        folders.push_back(here.parent_path() / CRYPTOMATTE_PLUGIN_SUBDIR);
        if (here == here.parent_path()) break;
    }
    return folders;
}

// Finds and loads the OpenImageIO plugin once (see oiio_plugin.h).
const OiioPlugin& oiio_plugin() {
    static const std::pair<OiioPlugin, std::string> loaded = []() -> std::pair<OiioPlugin, std::string> {
        std::error_code ec;
        std::string tried;
        const std::vector<fs::path> folders = plugin_folders();
        for (const fs::path& folder : folders) {
            const fs::path candidate = folder / CRYPTOMATTE_PLUGIN_FILE;
            if (!fs::exists(candidate, ec)) {
                tried += (tried.empty() ? "" : ", ") + candidate.string();
                continue;
            }
            void* handle = ::dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
            if (!handle) return {{}, ::dlerror()};
            OiioPlugin plugin;
            plugin.write = reinterpret_cast<CryptomatteOiioWrite>(::dlsym(handle, CRYPTOMATTE_OIIO_WRITE_SYMBOL));
            plugin.read = reinterpret_cast<CryptomatteOiioRead>(::dlsym(handle, CRYPTOMATTE_OIIO_READ_SYMBOL));
            if (!plugin.write || !plugin.read) return {{}, fmt::format("{} is not a cryptomatte plugin", candidate.string())};
            return {plugin, {}};
        }
        return {{}, fmt::format("the OpenImageIO plugin was not found (tried {}; set "
                                "CRYPTOMATTE_PLUGIN_DIR)", tried)};
    }();
    if (!loaded.first.write) throw Error(loaded.second);
    return loaded.first;
}

}  // namespace

namespace detail {

fs::path file_holding_core() {
    static const char anchor = 0;  // an object in whichever program or module holds core
    Dl_info info{};
    void* map_pointer = nullptr;
    if (::dladdr1(&anchor, &info, &map_pointer, RTLD_DL_LINKMAP) == 0) return {};
    const auto* map = static_cast<const link_map*>(map_pointer);
    std::error_code ec;
    const bool main_program = map == nullptr || map->l_name == nullptr || map->l_name[0] == '\0';
    if (main_program) return fs::read_symlink("/proc/self/exe", ec);
    return info.dli_fname ? fs::weakly_canonical(fs::path(info.dli_fname), ec) : fs::path();
}

}  // namespace detail

void load_image_plugin(const fs::path& output) {
    try {
        oiio_plugin();
    } catch (const Error& e) {
        throw Error(output.string(), {}, e.reason());
    }
}

namespace {

FloatImage read_exr(const fs::path& path) {
    auto exr = detail::open_exr(path);
    const Imf::Header& first = exr->header(0);
    const Imath::Box2i dsp = first.displayWindow();
    Box window;
    std::vector<std::string> names;
    std::vector<ChannelRef> refs;
    std::set<std::string> seen;
    for (int p = 0; p < exr->parts(); ++p) {
        const Imf::Header& header = exr->header(p);
        if (header.hasType() && header.type() != Imf::SCANLINEIMAGE && header.type() != Imf::TILEDIMAGE) continue;
        window = window.united(detail::to_box(header.dataWindow()));
        for (auto c = header.channels().begin(); c != header.channels().end(); ++c) {
            if (c.channel().xSampling != 1 || c.channel().ySampling != 1) continue;
            std::string name = detail::claim_channel_name(
                seen, header.hasName() ? std::optional<std::string>(header.name()) : std::nullopt, c.name());
            if (name.empty()) continue;
            names.push_back(std::move(name));
            refs.push_back({p, c.name(), ChannelType::Float});
        }
    }
    detail::refuse_huge_union(window, path.string());
    FloatImage image(window, Box{dsp.min.x, dsp.min.y, dsp.max.x, dsp.max.y}, names);
    for (auto it = first.begin(); it != first.end(); ++it)
        if (const auto* text = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
            image.metadata[it.name()] = text->value();
    std::vector<float*> planes;
    for (std::size_t c = 0; c < names.size(); ++c) planes.push_back(image.plane(c));
    if (!window.empty())
        detail::read_channel_rows(*exr, refs, window, window.ymin, window.ymax, planes, path.string(), {});
    return image;
}

FloatImage read_with_oiio(const fs::path& path) {
    struct Context {
        std::vector<float> interleaved;
        FloatImage image;
    } context;
    const auto allocate = [](void* ctx, int w, int h, int channels, const char* const* names) -> float* {
        auto* c = static_cast<Context*>(ctx);
        const Box box{0, 0, w - 1, h - 1};
        c->image = FloatImage(box, box, std::vector<std::string>(names, names + channels));
        c->interleaved.assign(static_cast<std::size_t>(w) * h * channels, 0.0f);
        return c->interleaved.data();
    };
    char error[1024] = {};
    const std::string name = path.string();
    if (oiio_plugin().read(name.c_str(), &context, allocate, error, sizeof error) != 0)
        throw Error(name, {}, error);
    const std::size_t channels = context.image.channels.size();
    for (std::size_t i = 0; i < context.image.plane_size(); ++i)
        for (std::size_t c = 0; c < channels; ++c)
            context.image.plane(c)[i] = context.interleaved[i * channels + c];
    return std::move(context.image);
}

void write_with_oiio(const fs::path& path, const FloatImage& image) {
    // OpenImageIO's own message leaves out the system's reason ("Could not open file"): the file
    // is made here first, so a refusal says why (no space, no permission, no such folder).
    {
        const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (fd < 0) throw Error(fmt::format("cannot write: {}", std::strerror(errno)));
        ::close(fd);
    }
    const Box& d = image.display_window.empty() ? image.window : image.display_window;
    const int channels = static_cast<int>(image.channels.size());
    // Interleave over the whole display window, zero outside the held window.
    std::vector<float> pixels(static_cast<std::size_t>(d.width()) * d.height() * channels, 0.0f);
    const Box held = image.window.intersect(d);
    for (int y = held.ymin; y <= held.ymax; ++y)
        for (int x = held.xmin; x <= held.xmax; ++x)
            for (int c = 0; c < channels; ++c)
                pixels[(static_cast<std::size_t>(y - d.ymin) * d.width() + (x - d.xmin)) * channels + c] =
                    image.at(x, y, static_cast<std::size_t>(c));

    std::vector<const char*> names;
    for (const std::string& n : image.channels) names.push_back(n.c_str());
    std::vector<const char*> keys;
    std::vector<const char*> values;
    for (const auto& [key, value] : image.metadata) {
        keys.push_back(key.c_str());
        values.push_back(value.c_str());
    }
    const std::string name = path.string();
    const CryptomatteOiioImage request{name.c_str(), pixels.data(), d.width(), d.height(), channels,
                                       names.data(), static_cast<int>(keys.size()), keys.data(),
                                       values.data()};
    char error[1024] = {};
    if (oiio_plugin().write(&request, error, sizeof error) != 0) throw Error(error);
}

}  // namespace

FloatImage read_image(const fs::path& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec))
        throw Error(path.string(), {}, fs::exists(path, ec) ? "is not a regular file" : "no such file");
    return lower_extension(path) == ".exr" ? read_exr(path) : read_with_oiio(path);
}

ImageFormat output_format(const fs::path& path) {
    const std::string ext = lower_extension(path);
    if (ext == ".exr") return ImageFormat::Exr;
    if (ext == ".png") return ImageFormat::Png;
    if (ext == ".tif" || ext == ".tiff") return ImageFormat::Tiff;
    throw Error(path.string(), {},
                ext.empty() ? std::string("no output extension (use .exr, .png, .tif)")
                            : fmt::format("unknown output extension {} (use .exr, .png, .tif)",
                                          path.extension().string()));
}

void check_exr_name(const fs::path& output, std::string_view name, std::string_view what) {
    if (name.size() <= kMaxExrNameBytes) return;
    throw Error(output.string(), {},
                fmt::format("the {} name '{}' is {} bytes; EXR names hold at most {}, and it is never cut short",
                            what, name, name.size(), kMaxExrNameBytes));
}

ImageFormat check_output_format(const fs::path& path, std::string_view what, const OutputContent& content) {
    const ImageFormat format = output_format(path);
    const std::string channels =
        fmt::format("{} writes {} channel{}", what, content.channels, content.channels == 1 ? "" : "s");
    if (format != ImageFormat::Exr && content.cryptomatte)
        throw Error(path.string(), {},
                    content.channels == 0
                        ? fmt::format("{} writes Cryptomatte ranks and manifests; only .exr holds them", what)
                        : channels + "; only .exr holds them");
    if (format == ImageFormat::Png && content.channels > 4)
        throw Error(path.string(), {}, channels + "; only .exr and .tif hold them");
    // Loaded here, on the host's thread before any work: a missing plugin is refused before
    // the work, and no worker thread is the one that dlopens OpenImageIO's 250 libraries
    // (LeakSanitizer's tracer crashed at exit when one did).
    if (format != ImageFormat::Exr) load_image_plugin(path);
    return format;
}

bool output_complete(const fs::path& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return false;
    try {
        if (output_format(path) == ImageFormat::Exr) {
            detail::open_exr(path);  // every header readable
            const auto core = detail::CoreReadContext::open(path);
            return !core || detail::incomplete_parts(*core).empty();
        }
        read_image(path);
        return true;
    } catch (const std::exception&) {
        return false;
    }
}

void check_output_path(const fs::path& path, const WriteOptions& options) {
    const std::string name = path.string();
    for (const fs::path& input : options.inputs)
        if (same_file(path, input))
            throw Error(name, {}, "the output would overwrite an input; choose another path");
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw Error(name, {}, "the output is a directory");
    if (const std::size_t bytes = path.filename().string().size(); bytes > kMaxFileNameBytes)
        throw Error(name, {}, fmt::format("the file name is {} bytes; file systems hold at most {}", bytes,
                                          kMaxFileNameBytes));
    // Missing folders are made, as Nuke's Write node does with "create directories".
    const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    if (!fs::is_directory(parent, ec)) {
        std::error_code made;
        fs::create_directories(parent, made);
        if (!fs::is_directory(parent, ec))
            throw Error(name, {},
                        fmt::format("cannot make the output folder {}: {}", parent.string(),
                                    made ? made.message() : std::string("a file of that name is in the way")));
    }
}

namespace {

// Core's chunk writer into `output`'s temporary, `write(temporary)`: committed when it wrote;
// false, with the decline reported, when it did not (OpenEXR's writer then writes it).
template <typename Write>
bool write_through_chunk_writer(detail::AtomicOutput& output, Write&& write) {
    detail::ChunkWriteOutcome outcome;
    try {
        outcome = write(output.temporary());
    } catch (const Error& e) {
        throw output.failure(e);
    }
    detail::report_accelerator(kChunkWriter, output.target().string(), outcome.decline, outcome.detail);
    if (!outcome.written()) return false;
    output.commit();
    return true;
}

}  // namespace

void write_image(const fs::path& path, const FloatImage& image, const WriteOptions& options, int threads) {
    const std::string name = path.string();
    check_output_path(path, options);

    const ImageFormat format = check_output_format(path, "the image", {image.channels.size()});
    refuse_repeated_channels(name, image.channels);
    if (format == ImageFormat::Exr) check_exr_names(path, image);
    detail::AtomicOutput output(path);
    output.write([&](const fs::path& temporary) {
        if (format == ImageFormat::Exr)
            write_exr(temporary, path, image, detail::lossless_compression(options.compression, name),
                      pixel_type(options), thread_count(threads));
        else write_with_oiio(temporary, image);
    });
}

void write_exr_parts(const fs::path& path, const std::vector<FloatImage>& parts,
                     const std::vector<std::string>& part_names, const WriteOptions& options, int threads) {
    const std::string name = path.string();
    check_output_path(path, options);
    if (output_format(path) != ImageFormat::Exr) throw Error(name, {}, "parts are written as EXR only; use .exr");
    if (parts.empty()) throw Error(name, {}, "nothing to write: no parts");
    if (part_names.size() != parts.size())
        throw Error(name, {}, fmt::format("{} part names given for {} parts", part_names.size(), parts.size()));
    const Imf::Compression compression = detail::lossless_compression(options.compression, name);
    std::vector<FloatImage> storage(parts.size());
    std::vector<Imf::Header> headers;
    for (std::size_t p = 0; p < parts.size(); ++p) check_exr_names(path, parts[p], part_names[p]);
    std::set<std::string_view> named;
    for (const std::string& part : part_names)
        if (!named.insert(part).second) throw Error(name, {}, fmt::format("two parts are named {}", part));
    detail::AtomicOutput output(path);
    {
        // Core's chunk writer, every part's chunks packed in parallel; else OpenEXR's.
        std::vector<detail::PartPixels> pixels;
        for (std::size_t p = 0; p < parts.size(); ++p) {
            const FloatImage& image = writable(parts[p], storage[p]);
            detail::PartPixels& part = pixels.emplace_back();
            part.name = part_names[p];
            part.window = image.window;
            part.metadata = &image.metadata;
            for (std::size_t c = 0; c < image.channels.size(); ++c)
                part.channels.push_back({image.channels[c], image.window, image.plane(c),
                                         static_cast<std::size_t>(image.window.width())});
        }
        if (write_through_chunk_writer(output, [&](const fs::path& temporary) {
                return detail::write_exr_part_chunks(temporary, parts.front().display_window, pixels, compression,
                                                     pixel_type(options), thread_count(threads));
            }))
            return;
    }
    for (std::size_t p = 0; p < parts.size(); ++p) {
        Imf::Header header = image_header(writable(parts[p], storage[p]), compression, pixel_type(options));
        header.setName(part_names[p]);
        header.setType(Imf::SCANLINEIMAGE);
        headers.push_back(std::move(header));
    }
    output.write([&](const fs::path& temporary) {
        {
            Imf::MultiPartOutputFile out(temporary.c_str(), headers.data(), static_cast<int>(headers.size()), false,
                                         thread_count(threads));
            // A part's frame buffer (and its halves) made as it is written: one part's copy at a time.
            for (std::size_t p = 0; p < parts.size(); ++p) {
                const FloatImage& image = writable(parts[p], storage[p]);
                Imf::FrameBuffer frame_buffer;
                std::vector<half> halves;
                add_slices(frame_buffer, image, pixel_type(options), halves);
                Imf::OutputPart part(out, static_cast<int>(p));
                part.setFrameBuffer(frame_buffer);
                part.writePixels(image.window.height());
            }
        }
    });
}

void write_exr_channels(const fs::path& path, const Box& window, const Box& display_window,
                        const std::vector<FloatImage>& images, const std::vector<std::string>& names,
                        const std::map<std::string, std::string>& metadata, const WriteOptions& options,
                        int threads) {
    const std::string name = path.string();
    check_output_path(path, options);
    if (output_format(path) != ImageFormat::Exr) throw Error(name, {}, "channels are written as EXR only; use .exr");
    if (images.size() != names.size() || images.empty())
        throw Error(name, {}, fmt::format("{} channel names given for {} images", names.size(), images.size()));
    refuse_repeated_channels(name, names);
    for (const std::string& c : names) check_exr_name(path, c, "channel");
    for (const auto& [key, value] : metadata) check_exr_name(path, key, "attribute");
    const Imf::Compression compression = detail::lossless_compression(options.compression, name);
    std::vector<detail::ChannelPixels> channels;
    for (std::size_t c = 0; c < images.size(); ++c) {
        const FloatImage& image = images[c];
        const bool held = !image.window.empty() && !image.channels.empty();
        channels.push_back({names[c], held ? image.window : Box{}, held ? image.plane(0) : nullptr,
                            static_cast<std::size_t>(image.window.width())});
    }
    {
        detail::AtomicOutput output(path);
        if (write_through_chunk_writer(output, [&](const fs::path& temporary) {
                return detail::write_exr_chunks(temporary, window, display_window, channels, metadata, compression,
                                                pixel_type(options), thread_count(threads));
            }))
            return;
    }
    // Other compressions through OpenEXR, 16 rows at a time: a band of every channel, not the frame.
    ExrStreamWriter writer(path, window, display_window, names, metadata, options, threads);
    for (int y0 = window.ymin; y0 <= window.ymax; y0 += 16) {
        FloatImage band(Box{window.xmin, y0, window.xmax, std::min(window.ymax, y0 + 15)}, display_window, names);
        for (std::size_t c = 0; c < images.size(); ++c) {
            const detail::ChannelPixels& from = channels[c];
            const Box overlap = from.box.intersect(band.window);
            for (int y = overlap.ymin; y <= overlap.ymax; ++y)
                std::copy_n(from.pixels + static_cast<std::size_t>(y - from.box.ymin) * from.stride +
                                static_cast<std::size_t>(overlap.xmin - from.box.xmin),
                            overlap.width(), band.plane(c) + band.index(overlap.xmin, y));
        }
        writer.write(band);
    }
    writer.commit();
}

struct ExrStreamWriter::State {
    fs::path target;
    std::unique_ptr<detail::AtomicOutput> output;  // removed unless committed
    std::vector<std::string> channels;
    Box window;
    std::unique_ptr<Imf::OutputFile> out;
    Imf::PixelType type = Imf::FLOAT;
    std::vector<half> halves;  // a block rounded to half, for half outputs
    int next_row = 0;
};

ExrStreamWriter::ExrStreamWriter(const fs::path& path, const Box& window, const Box& display,
                                 std::vector<std::string> channels,
                                 const std::map<std::string, std::string>& metadata,
                                 const WriteOptions& options, int threads)
    : state_(std::make_unique<State>()) {
    check_output_path(path, options);
    if (output_format(path) != ImageFormat::Exr)
        throw Error(path.string(), {}, "a streamed image is written as EXR only; use .exr");
    state_->target = path;
    state_->output = std::make_unique<detail::AtomicOutput>(path);
    state_->channels = std::move(channels);
    state_->window = window;
    state_->next_row = window.ymin;
    state_->type = pixel_type(options);
    for (const std::string& c : state_->channels) check_exr_name(path, c, "channel");
    for (const auto& [key, value] : metadata) check_exr_name(path, key, "attribute");
    Imf::Header header =
        detail::exr_header(display, window, detail::lossless_compression(options.compression, path.string()));
    for (const auto& [key, value] : metadata)
        if (!detail::set_by_the_writer(key)) header.insert(key, Imf::StringAttribute(value));
    for (const std::string& c : state_->channels) header.channels().insert(c, Imf::Channel(pixel_type(options)));
    try {
        // The thread count is fixed here: OpenEXR's global count may not be set yet.
        state_->out = std::make_unique<Imf::OutputFile>(state_->output->temporary().c_str(), header,
                                                        thread_count(threads));
    } catch (const std::exception& e) {
        throw state_->output->failure(e);
    }
}

ExrStreamWriter::~ExrStreamWriter() {
    state_->out.reset();  // closed before its output removes the temporary
    state_->output.reset();
}

void ExrStreamWriter::write(const FloatImage& block) {
    State& s = *state_;
    if (block.window.ymin != s.next_row || block.window.xmin != s.window.xmin ||
        block.window.xmax != s.window.xmax || block.channels != s.channels)
        throw Error(s.target.string(), {}, "rows given out of order or with other channels");
    Imf::FrameBuffer frame_buffer;
    add_slices(frame_buffer, block, s.type, s.halves);
    try {
        s.out->setFrameBuffer(frame_buffer);
        s.out->writePixels(block.window.height());
    } catch (const std::exception& e) {
        throw s.output->failure(e);
    }
    s.next_row = block.window.ymax + 1;
}

void ExrStreamWriter::commit() {
    State& s = *state_;
    if (s.next_row != s.window.ymax + 1)
        throw Error(s.target.string(), {}, fmt::format("only rows up to {} were written", s.next_row - 1));
    s.out.reset();  // closes the file
    s.output->commit();
}

}  // namespace cryptomatte
