#include "coordinator/farm_hello.h"

#include "common/farm/peer_text.h"
#include "common/farm/protocol.h"

namespace rayfarm::coordinator {

std::string WhereFrom(const proto::Hello& hello) {
    return farm::PeerText(hello.host()) + " pid " + std::to_string(hello.pid());
}

std::string RefusalOf(const proto::Hello& hello) {
    if (hello.protocol_version() == farm::kProtocolVersion) return "";
    return "worker on " + WhereFrom(hello) + " speaks farm protocol version " +
           std::to_string(hello.protocol_version()) + ", this coordinator speaks version " +
           std::to_string(farm::kProtocolVersion);
}

std::vector<std::string> DifferencesOf(const std::string& id, const proto::Hello& hello) {
    std::vector<std::string> what;
    if (hello.build_id() != farm::BuildId()) {
        what.push_back("runs build " + farm::PeerText(hello.build_id()) +
                       ", this coordinator build " + farm::BuildId());
    }
    // An older worker does not say; nothing to compare then.
    if (!hello.math_variant().empty() && hello.math_variant() != farm::MathVariant()) {
        what.push_back("runs the C library's " + farm::PeerText(hello.math_variant()) +
                       " math code, this coordinator its " + farm::MathVariant() +
                       " code, and powf rounds differently in rare cases (deploy/README.md, "
                       "\"Same build everywhere\")");
    }
    for (std::string& w : what) {
        w = "worker " + id + " on " + WhereFrom(hello) + " " + w +
            ": images may differ in the last bits";
    }
    return what;
}

}  // namespace rayfarm::coordinator
