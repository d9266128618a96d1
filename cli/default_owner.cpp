#include "cli/default_owner.h"

#include <pwd.h>
#include <unistd.h>

#include <vector>

namespace rayfarm::cli {

std::string DefaultOwner(const char* userVariable) {
    if (userVariable != nullptr && *userVariable != '\0') return userVariable;
    // getpwuid_r, not getpwuid: its static buffer is shared with whatever else asks.
    long size = ::sysconf(_SC_GETPW_R_SIZE_MAX);
    std::vector<char> buffer(size_t(size > 0 ? size : 16384));
    passwd entry{};
    passwd* found = nullptr;
    if (::getpwuid_r(::geteuid(), &entry, buffer.data(), buffer.size(), &found) == 0 &&
        found != nullptr && found->pw_name != nullptr && *found->pw_name != '\0') {
        return found->pw_name;
    }
    return "unknown";
}

}  // namespace rayfarm::cli
