#include <cryptomatte/display_transform.h>

#include <cryptomatte/error.h>
#include <cryptomatte/parallel.h>

#include "program_location.h"

#include <OpenColorIO/OpenColorIO.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace OCIO = OCIO_NAMESPACE;

namespace cryptomatte {

struct DisplayTransform::Ocio {
    OCIO::ConstConfigRcPtr config;
    OCIO::ConstCPUProcessorRcPtr cpu;
};

namespace {

OCIO::ConstCPUProcessorRcPtr make_processor(const OCIO::ConstConfigRcPtr& config,
                                            const std::string& display, const std::string& view) {
    const auto processor = config->getProcessor(OCIO::ROLE_SCENE_LINEAR, display.c_str(),
                                                view.c_str(), OCIO::TRANSFORM_DIR_FORWARD);
    return processor->getDefaultCPUProcessor();
}

}  // namespace

float srgb_encode(float v) noexcept {
    if (!(v > 0.0031308f)) return v > 0.0f ? 12.92f * v : 0.0f;
    return 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

DisplayTransform::DisplayTransform() = default;

DisplayTransform DisplayTransform::from_config(const std::filesystem::path& path) {
    DisplayTransform t;
    try {
        auto ocio = std::make_shared<Ocio>();
        ocio->config = OCIO::Config::CreateFromFile(path.string().c_str());
        ocio->config->validate();
        t.display_ = ocio->config->getDefaultDisplay();
        t.view_ = ocio->config->getDefaultView(t.display_.c_str());
        ocio->cpu = make_processor(ocio->config, t.display_, t.view_);
        t.ocio_ = std::move(ocio);
    } catch (const OCIO::Exception& e) {
        throw Error(path.string(), {}, std::string("OpenColorIO config: ") + e.what());
    }
    t.config_path_ = path;
    return t;
}

DisplayTransform DisplayTransform::create(const std::vector<std::filesystem::path>& shipped) {
    std::vector<std::string> notes;
    std::vector<std::filesystem::path> candidates;
    if (const char* env = std::getenv("OCIO"); env && *env) candidates.emplace_back(env);
    candidates.insert(candidates.end(), shipped.begin(), shipped.end());
    for (const auto& path : candidates) {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) {
            notes.push_back(path.string() + ": no such config");
            continue;
        }
        try {
            DisplayTransform t = from_config(path);
            t.notes_ = std::move(notes);
            return t;
        } catch (const Error& e) {
            notes.push_back(e.what());
        }
    }
    DisplayTransform t;
    t.notes_ = std::move(notes);
    return t;
}

DisplayTransform DisplayTransform::create() { return create(shipped_ocio_configs()); }

std::vector<std::filesystem::path> shipped_ocio_configs() {
    std::vector<std::filesystem::path> configs;
    std::filesystem::path here = detail::file_holding_core().parent_path();
    // <prefix>/bin/cryptomatte, <prefix>/lib/python3/dist-packages/cryptomatte*.so
    for (int up = 0; up < 4 && !here.empty() && here != here.parent_path(); ++up, here = here.parent_path())
        configs.push_back(here.parent_path() / "share" / "cryptomatte" / "ocio" / "config.ocio");
    configs.emplace_back(CRYPTOMATTE_SOURCE_OCIO);
    return configs;
}

void display_row(const FloatImage& image, const std::array<std::optional<std::size_t>, 3>& rgb, const Box& display,
                 const DisplayTransform& transform, int y, float* out) {
    const auto width = static_cast<std::size_t>(display.width());
    std::fill_n(out, 3 * width, 0.0f);
    const Box& w = image.window;
    if (!w.empty() && y >= w.ymin && y <= w.ymax) {
        const int x0 = std::max(w.xmin, display.xmin), x1 = std::min(w.xmax, display.xmax);
        for (std::size_t c = 0; c < 3; ++c) {
            if (!rgb[c]) continue;
            const float* plane = image.plane(*rgb[c]);
            for (int x = x0; x <= x1; ++x) out[3 * static_cast<std::size_t>(x - display.xmin) + c] = plane[image.index(x, y)];
        }
    }
    transform.apply(out, width);
}

FloatImage to_display_rgb(const FloatImage& image, const std::array<std::string, 3>& rgb,
                          const DisplayTransform& transform, int threads) {
    std::array<std::optional<std::size_t>, 3> channels;
    for (std::size_t c = 0; c < 3; ++c) {
        channels[c] = image.find_channel(rgb[c]);
        if (!channels[c]) throw Error(fmt::format("the image has no channel {}", rgb[c]));
    }
    const Box& d = image.display_window;
    FloatImage out(d, d, {"R", "G", "B"});
    if (d.empty()) return out;
    parallel_for(d.ymin, d.ymax + 1, threads, [&](int from, int to) {
        std::vector<float> row(3 * static_cast<std::size_t>(d.width()));
        for (int y = from; y < to; ++y) {
            display_row(image, channels, d, transform, y, row.data());
            for (std::size_t c = 0; c < 3; ++c) {
                float* plane = out.plane(c) + out.index(d.xmin, y);
                for (std::size_t x = 0; x < static_cast<std::size_t>(d.width()); ++x) plane[x] = row[3 * x + c];
            }
        }
    });
    return out;
}

std::string DisplayTransform::description() const {
    if (!ocio_) return "built-in sRGB curve";
    return "OCIO " + config_path_.filename().string() + ": " + display_ + " / " + view_;
}

std::vector<std::string> DisplayTransform::displays() const {
    if (!ocio_) return {display_};
    std::vector<std::string> out;
    for (int i = 0; i < ocio_->config->getNumDisplays(); ++i)
        out.emplace_back(ocio_->config->getDisplay(i));
    return out;
}

std::vector<std::string> DisplayTransform::views(const std::string& display) const {
    if (!ocio_)
        return display == display_ ? std::vector<std::string>{view_} : std::vector<std::string>{};
    std::vector<std::string> out;
    for (int i = 0; i < ocio_->config->getNumViews(display.c_str()); ++i)
        out.emplace_back(ocio_->config->getView(display.c_str(), i));
    return out;
}

void DisplayTransform::set_display_view(const std::string& display, const std::string& view) {
    if (!ocio_) {
        if (display == display_ && view == view_) return;
        throw Error("the built-in sRGB curve has no display " + display + " / " + view);
    }
    try {
        auto ocio = std::make_shared<Ocio>(*ocio_);
        ocio->cpu = make_processor(ocio->config, display, view);
        ocio_ = std::move(ocio);
    } catch (const OCIO::Exception& e) {
        throw Error(config_path_.string(), {}, std::string("OpenColorIO: ") + e.what());
    }
    display_ = display;
    view_ = view;
    ++revision_;
}

void DisplayTransform::set_exposure(float stops) noexcept {
    if (stops == exposure_) return;
    exposure_ = stops;
    gain_ = std::exp2(stops);
    ++revision_;
}

void DisplayTransform::apply(float* rgb, std::size_t count) const {
    if (gain_ != 1.0f)
        for (std::size_t i = 0; i < 3 * count; ++i) rgb[i] *= gain_;
    if (!ocio_) {
        for (std::size_t i = 0; i < 3 * count; ++i) rgb[i] = srgb_encode(rgb[i]);
        return;
    }
    OCIO::PackedImageDesc image(rgb, static_cast<long>(count), 1, 3);
    ocio_->cpu->apply(image);
}

}  // namespace cryptomatte
