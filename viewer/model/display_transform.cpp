#include "model/display_transform.h"

#include <cryptomatte/error.h>

#include <OpenColorIO/OpenColorIO.h>

#include <cmath>
#include <cstdlib>

namespace OCIO = OCIO_NAMESPACE;

namespace cryptomatte::viewer {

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

}  // namespace cryptomatte::viewer
