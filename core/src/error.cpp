#include <cryptomatte/error.h>

namespace cryptomatte {

std::string join_location(const std::string& file, const std::string& type,
                          const std::string& message) {
    std::string out;
    for (const std::string* part : {&file, &type, &message}) {
        if (part->empty()) continue;
        if (!out.empty()) out += ": ";
        out += *part;
    }
    return out;
}

Error::Error(std::string file, std::string type, std::string reason, std::string code, HostHint hint)
    : std::runtime_error(join_location(file, type, reason)),
      file_(std::move(file)),
      type_(std::move(type)),
      reason_(std::move(reason)),
      code_(std::move(code)),
      hint_(hint) {}

Error Error::with_context(const std::string& file, const std::string& type) const {
    return Error(file_.empty() ? file : file_, type_.empty() ? type : type_, reason_, code_, hint_);
}

Error Error::with_reason(std::string reason) const { return Error(file_, type_, std::move(reason), code_, hint_); }

std::string Warning::text() const { return join_location(file, type, message); }

}  // namespace cryptomatte
