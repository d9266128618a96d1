#include "common/farm/peer_text.h"

#include <algorithm>
#include <cstdio>

namespace rayfarm::farm {

std::string PeerText(std::string_view text, size_t maxBytes) {
    std::string out;
    out.reserve(std::min(text.size(), maxBytes));
    for (size_t i = 0; i < text.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        char escaped[8];
        if (c == '\\') {
            std::snprintf(escaped, sizeof escaped, "\\\\");
        } else if (c >= 0x20 && c < 0x7f) {
            escaped[0] = char(c);
            escaped[1] = '\0';
        } else {
            std::snprintf(escaped, sizeof escaped, "\\x%02x", unsigned(c));
        }
        const std::string_view piece(escaped);
        if (out.size() + piece.size() > maxBytes) {
            return out + "... (" + std::to_string(text.size()) + " bytes)";
        }
        out += piece;
    }
    return out;
}

}  // namespace rayfarm::farm
