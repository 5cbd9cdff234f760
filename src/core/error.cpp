#include "core/error.h"

#include <filesystem>

namespace phasefusion {

std::string Where::to_string() const {
    std::string out = file;
    if (line > 0) out += fmt::format(":{}", line);
    if (!field.empty()) out += (out.empty() ? "" : ": ") + field;
    return out;
}

Error::Error(ErrorKind kind, Where where, std::string message)
    : kind_(kind), where_(std::move(where)), message_(std::move(message)) {
    rebuild();
}

Error& Error::add_context(std::string context) {
    context_.push_back(std::move(context));
    rebuild();
    return *this;
}

Error& Error::set_file_if_empty(std::string file) {
    if (where_.file.empty()) {
        where_.file = std::move(file);
        rebuild();
    }
    return *this;
}

void Error::rebuild() {
    std::string place = where_.to_string();
    what_             = place.empty() ? message_ : place + ": " + message_;
    for (const auto& c : context_) what_ += " (while " + c + ")";
}

void throw_internal(const SourceLocation& loc, const std::string& message) {
    Where where{std::filesystem::path(loc.file_name()).filename().string(), static_cast<long>(loc.line()),
                ""};
    throw Error(ErrorKind::Internal, std::move(where), message);
}

}  // namespace phasefusion
