#pragma once

// What a sanitized build (make tsan, make fuzz) must be told about our code; nothing in any
// other build. GCC says which sanitizer a file is built with by __SANITIZE_*__, clang by
// __has_feature.
#if defined(__SANITIZE_THREAD__)
#define RAYFARM_THREAD_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define RAYFARM_THREAD_SANITIZER 1
#endif
#endif

#if defined(__SANITIZE_ADDRESS__)
#define RAYFARM_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RAYFARM_ADDRESS_SANITIZER 1
#endif
#endif
