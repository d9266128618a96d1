#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace rayfarm::farm {

// Text that came from a peer (an error string, a host name, a reason) may be huge or hold
// control bytes that rewrite a terminal or forge log lines: this many bytes of it are logged.
inline constexpr size_t kMaxPeerTextBytes = 200;

// `text` made safe to log: every byte outside printable ASCII becomes \xNN (backslash too, as
// \\, so the escape cannot be forged), and the result is cut to at most `maxBytes` bytes
// followed by "... (N bytes)" naming the original length. Every peer text goes through here
// before a log line or an error message carries it.
std::string PeerText(std::string_view text, size_t maxBytes = kMaxPeerTextBytes);

}  // namespace rayfarm::farm
