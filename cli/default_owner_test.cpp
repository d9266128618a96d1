#include "cli/default_owner.h"

#include <gtest/gtest.h>
#include <pwd.h>
#include <unistd.h>

namespace rayfarm::cli {
namespace {

// The name the password database gives this process's user, or "unknown" where it has none
// (a container run under a bare uid).
std::string ThisUser() {
    const passwd* entry = ::getpwuid(::geteuid());
    return entry != nullptr && entry->pw_name != nullptr && *entry->pw_name != '\0' ? entry->pw_name
                                                                                    : "unknown";
}

TEST(DefaultOwner, IsUserWhenItIsSet) { EXPECT_EQ(DefaultOwner("ann"), "ann"); }

TEST(DefaultOwner, FallsBackToThePasswordEntryWhenUserIsUnsetOrEmpty) {
    // Before, an unset $USER made a job of owner "", shown as "()" by `rayfarm jobs`.
    EXPECT_EQ(DefaultOwner(nullptr), ThisUser());
    EXPECT_EQ(DefaultOwner(""), ThisUser());
    EXPECT_FALSE(DefaultOwner(nullptr).empty());
}

}  // namespace
}  // namespace rayfarm::cli
