#include "common/net/hash.h"

namespace rayfarm::net {

void Fnv1a64::UpdateField(std::string_view bytes) {
    uint64_t size = bytes.size();
    char prefix[8];
    for (int i = 0; i < 8; ++i) prefix[i] = char((size >> (8 * i)) & 0xff);
    Update(std::string_view(prefix, 8));
    Update(bytes);
}

}  // namespace rayfarm::net
