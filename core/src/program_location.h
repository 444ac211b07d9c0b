// Where the code of core runs from, for what core finds beside it (the OpenImageIO plugin, the
// shipped OpenColorIO config) wherever an install or a build tree is moved.
#pragma once

#include <filesystem>

namespace cryptomatte::detail {

// The file of the program or module holding this code. For a shared object (the Python module,
// a consumer's libcryptomatte) that is what the dynamic linker loaded; for the main program,
// dladdr gives only argv[0], the name as typed (`cryptomatte` when found on PATH), so the
// running executable itself is read from /proc/self/exe.
std::filesystem::path file_holding_core();

}  // namespace cryptomatte::detail
