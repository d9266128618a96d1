#include "common/image/oiio/description_metadata.h"

#include <optional>

namespace rayfarm::image {
namespace {

constexpr char kKeyPrefix[] = "rayfarm:";

std::string Escape(const std::string& value) {
    std::string out;
    out.reserve(value.size());
    for (char c : value) {
        if (c == '\\') {
            out += "\\\\";
        } else if (c == '\n') {
            out += "\\n";
        } else if (c == '\r') {
            out += "\\r";
        } else {
            out += c;
        }
    }
    return out;
}

std::optional<std::string> Unescape(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '\\') {
            out += text[i];
            continue;
        }
        if (++i == text.size()) return std::nullopt;
        switch (text[i]) {
            case '\\':
                out += '\\';
                break;
            case 'n':
                out += '\n';
                break;
            case 'r':
                out += '\r';
                break;
            default:
                return std::nullopt;
        }
    }
    return out;
}

}  // namespace

bool IsRayfarmKey(const std::string& key) { return key.rfind(kKeyPrefix, 0) == 0; }

std::string PackDescription(const std::vector<std::pair<std::string, std::string>>& entries) {
    std::string out;
    for (const auto& [key, value] : entries) {
        if (!out.empty()) out += '\n';
        out += key + "=" + Escape(value);
    }
    return out;
}

std::map<std::string, std::string> UnpackDescription(const std::string& description) {
    std::map<std::string, std::string> entries;
    size_t start = 0;
    while (start <= description.size()) {
        size_t end = description.find('\n', start);
        if (end == std::string::npos) end = description.size();
        const std::string line = description.substr(start, end - start);
        const size_t equals = line.find('=');
        if (!IsRayfarmKey(line) || equals == std::string::npos) return {};
        std::optional<std::string> value = Unescape(line.substr(equals + 1));
        if (!value) return {};
        entries[line.substr(0, equals)] = std::move(*value);
        start = end + 1;
    }
    return entries;
}

}  // namespace rayfarm::image
