// libFuzzer target: the renderer's scene JSON (cryptomatte::render::parse_scene). Errors must
// be cryptomatte::Error; OBJ paths resolve against a folder that does not exist.
#include <cryptomatte/render/scene_json.h>

#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        (void)cryptomatte::render::parse_scene(
            std::string_view(reinterpret_cast<const char*>(data), size),
            "/nonexistent-cryptomatte-fuzz/scene.json");
    } catch (const cryptomatte::Error&) {
    }
    return 0;
}
