#include "output/protected_outputs.h"

#include <cryptomatte/extract.h>

namespace cryptomatte {

WriteOptions protecting_inputs(const CryptomatteFile& file, const CryptomatteType& type, WriteOptions write) {
    write.inputs.push_back(file.path());
    if (type.manifest_source == ManifestSource::Sidecar) write.inputs.push_back(type.sidecar_path);
    return write;
}

std::filesystem::path output_for_stem(const std::filesystem::path& pattern, const std::string& stem) {
    std::string text = pattern.string();
    for (auto at = text.find(kDecryptNameToken); at != std::string::npos; at = text.find(kDecryptNameToken))
        text.replace(at, kDecryptNameToken.size(), stem);
    return text;
}

}  // namespace cryptomatte
