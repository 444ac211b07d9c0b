// Scene-linear pixels to display pixels: an exposure in stops, then an OpenColorIO
// display/view transform. The config comes from $OCIO, else the one shipped in core/ocio/
// (installed to <prefix>/share/cryptomatte/ocio/), else a built-in sRGB curve, so a broken
// config never leaves a host without an image. Copies share the OCIO processor, which is safe
// to use from several threads. The viewer shows frames through it; `dataset --image` writes them.
#pragma once

#include <cryptomatte/image.h>

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cryptomatte {

class DisplayTransform {
public:
    // The built-in sRGB curve (IEC 61966-2-1).
    DisplayTransform();

    // $OCIO when set and not empty, then each of `shipped` in turn, then the built-in
    // curve. Never throws: why a config was passed over is kept in notes().
    static DisplayTransform create(const std::vector<std::filesystem::path>& shipped);
    // The same over shipped_ocio_configs().
    static DisplayTransform create();
    // Throws cryptomatte::Error naming the file when the config does not load or validate.
    static DisplayTransform from_config(const std::filesystem::path& config);

    bool uses_ocio() const noexcept { return static_cast<bool>(ocio_); }
    const std::filesystem::path& config_path() const noexcept { return config_path_; }
    // "OCIO config.ocio: sRGB / Standard" or "built-in sRGB curve".
    std::string description() const;
    const std::vector<std::string>& notes() const noexcept { return notes_; }

    std::vector<std::string> displays() const;
    std::vector<std::string> views(const std::string& display) const;
    const std::string& display() const noexcept { return display_; }
    const std::string& view() const noexcept { return view_; }
    // Throws cryptomatte::Error for a pair the config does not have.
    void set_display_view(const std::string& display, const std::string& view);

    float exposure() const noexcept { return exposure_; }
    void set_exposure(float stops) noexcept;

    // Changes whenever the result of apply() would: for caches.
    unsigned revision() const noexcept { return revision_; }

    // In place over `count` interleaved RGB pixels.
    void apply(float* rgb, std::size_t count) const;

private:
    struct Ocio;
    std::shared_ptr<const Ocio> ocio_;
    std::filesystem::path config_path_;
    std::string display_ = "sRGB";
    std::string view_ = "built-in";
    std::vector<std::string> notes_;
    float exposure_ = 0.0f;
    float gain_ = 1.0f;
    unsigned revision_ = 0;
};

// The sRGB encoding of one linear value, for the built-in curve and for tests.
float srgb_encode(float linear) noexcept;

// The config core ships, installed (<prefix>/share/cryptomatte/ocio/config.ocio above the
// program or module holding core), then in the source tree (running from a build).
std::vector<std::filesystem::path> shipped_ocio_configs();

// Row y of channels `rgb` of `image` (indices; a missing one is black), over `display`'s
// columns, through `transform`: display.width() RGB triples into `out`, black outside the
// image's window. The one conversion every host's display image is made of.
void display_row(const FloatImage& image, const std::array<std::optional<std::size_t>, 3>& rgb, const Box& display,
                 const DisplayTransform& transform, int y, float* out);

// Channels `rgb` of `image` over its display window through `transform`: channels R, G, B of
// display values, what an 8-bit image of the frame holds once quantised. An Error names a
// channel the image lacks.
FloatImage to_display_rgb(const FloatImage& image, const std::array<std::string, 3>& rgb,
                          const DisplayTransform& transform, int threads = 0);

}  // namespace cryptomatte
