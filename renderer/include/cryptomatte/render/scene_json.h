// Reading scenes: JSON (comments allowed), documented in docs/scene-format.md. Every error
// is an Error naming the file and the JSON pointer of the field ("/objects/3/material"); an
// unknown key is an error too, so a typo never passes silently.
#pragma once

#include <cryptomatte/render/scene.h>

#include <filesystem>
#include <memory>
#include <string_view>

namespace cryptomatte::render {

Scene load_scene(const std::filesystem::path& path);

// The same from text; `file` names it in errors and anchors relative paths (OBJ files).
Scene parse_scene(std::string_view text, const std::filesystem::path& file);

// Vertices ("v") and faces ("f", fan-triangulated, negative indices allowed) of an OBJ file;
// everything else in it is ignored. Errors name the file and the line.
std::shared_ptr<const Mesh> load_obj(const std::filesystem::path& path);

}  // namespace cryptomatte::render
