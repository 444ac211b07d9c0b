#include <cryptomatte/error.h>

namespace cryptomatte {

std::string join_location(const std::string& file, const std::string& layer,
                          const std::string& message) {
    std::string out;
    for (const std::string* part : {&file, &layer, &message}) {
        if (part->empty()) continue;
        if (!out.empty()) out += ": ";
        out += *part;
    }
    return out;
}

Error::Error(std::string file, std::string layer, std::string reason, std::string code)
    : std::runtime_error(join_location(file, layer, reason)),
      file_(std::move(file)),
      layer_(std::move(layer)),
      reason_(std::move(reason)),
      code_(std::move(code)) {}

Error Error::with_context(const std::string& file, const std::string& layer) const {
    return Error(file_.empty() ? file : file_, layer_.empty() ? layer : layer_, reason_, code_);
}

std::string Warning::text() const { return join_location(file, layer, message); }

}  // namespace cryptomatte
