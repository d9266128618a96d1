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

#ifdef RAYFARM_THREAD_SANITIZER
#include <sanitizer/tsan_interface.h>
// The dynamic annotations the TSan run-time exports (it ships no header for them).
extern "C" void AnnotateIgnoreReadsBegin(const char* file, int line);
extern "C" void AnnotateIgnoreReadsEnd(const char* file, int line);
extern "C" void AnnotateIgnoreWritesBegin(const char* file, int line);
extern "C" void AnnotateIgnoreWritesEnd(const char* file, int line);
#endif

namespace rayfarm::util {

// A hand-off between threads that ThreadSanitizer cannot see: Debian's libzmq is not
// instrumented, so a message passed from one of our threads to another over an inproc socket
// carries no happens-before, and the receiver's reads of what the sender wrote (the message's
// bytes, and what the sender wrote before it sent) look like races. The sender calls
// HandOffRelease(key) before it sends, the receiver HandOffAcquire(key) once it has received;
// `key` is any address both ends share (the channel). The ordering is the one libzmq's queue
// gives; this only shows it to TSan.
inline void HandOffRelease(const void* key) {
#ifdef RAYFARM_THREAD_SANITIZER
    __tsan_release(const_cast<void*>(key));
#else
    (void)key;
#endif
}

inline void HandOffAcquire(const void* key) {
#ifdef RAYFARM_THREAD_SANITIZER
    __tsan_acquire(const_cast<void*>(key));
#else
    (void)key;
#endif
}

// A system call on a descriptor that libzmq opened and closes (a connection the ConnectionGate
// probes): TSan does not see libzmq's side of its life, so once libzmq has closed it and one of
// our threads has opened something else under the same number, it takes the two for one
// descriptor and reports our call and that thread's close as a race (and TSan 14 crashes
// reporting it: a descriptor with no known creator). Our code checks the socket's inode before
// it acts, so a number reused by then is not cut. Within this scope TSan records none of the
// thread's accesses: keep it to the system calls.
class ForeignDescriptorScope {
public:
    ForeignDescriptorScope() {  // NOLINT(modernize-use-equals-default): empty without TSan
#ifdef RAYFARM_THREAD_SANITIZER
        AnnotateIgnoreReadsBegin(__FILE__, __LINE__);
        AnnotateIgnoreWritesBegin(__FILE__, __LINE__);
#endif
    }
    ~ForeignDescriptorScope() {  // NOLINT(modernize-use-equals-default): empty without TSan
#ifdef RAYFARM_THREAD_SANITIZER
        AnnotateIgnoreWritesEnd(__FILE__, __LINE__);
        AnnotateIgnoreReadsEnd(__FILE__, __LINE__);
#endif
    }
    ForeignDescriptorScope(const ForeignDescriptorScope&) = delete;
    ForeignDescriptorScope& operator=(const ForeignDescriptorScope&) = delete;
};

}  // namespace rayfarm::util
