#include "common/net/curve_key_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace rayfarm::net {

namespace {

Status FileError(const std::string& path, const std::string& what) {
    return Status::Error(path + ": " + what);
}

std::string ErrnoText() { return std::strerror(errno); }

// Closes a file descriptor on every path out of a function.
class FileDescriptor {
public:
    explicit FileDescriptor(int fd) : fd_(fd) {}
    ~FileDescriptor() {
        if (fd_ >= 0) ::close(fd_);
    }
    FileDescriptor(const FileDescriptor&) = delete;
    FileDescriptor& operator=(const FileDescriptor&) = delete;
    int get() const { return fd_; }
    // Closes now and reports whether the close (which can be the write's real failure) worked.
    bool Close() {
        const int fd = fd_;
        fd_ = -1;
        return ::close(fd) == 0;
    }

private:
    int fd_;
};

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// The key text of an open key file: its bytes without surrounding whitespace. `info` is the
// open file's own stat, so the checks and the read are about the same file.
Expected<std::string> ReadKeyText(const std::string& path, int fd, const struct stat& info) {
    if (!S_ISREG(info.st_mode)) return FileError(path, "is not a regular file");
    if (info.st_size > static_cast<off_t>(kMaxKeyFileBytes)) {
        return FileError(path, "is " + std::to_string(info.st_size) +
                                   " bytes; a key file holds one 40-character Z85 key");
    }
    // One byte more than allowed tells a file that grew after fstat from one that did not.
    std::string text(kMaxKeyFileBytes + 1, '\0');
    size_t filled = 0;
    while (filled < text.size()) {
        const ssize_t got = ::read(fd, text.data() + filled, text.size() - filled);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) return FileError(path, "cannot read: " + ErrnoText());
        if (got == 0) break;
        filled += static_cast<size_t>(got);
    }
    if (filled > kMaxKeyFileBytes) {
        return FileError(path, "is larger than " + std::to_string(kMaxKeyFileBytes) +
                                   " bytes; a key file holds one 40-character Z85 key");
    }
    text.resize(filled);
    size_t begin = 0, end = text.size();
    while (begin < end && IsSpace(text[begin])) ++begin;
    while (end > begin && IsSpace(text[end - 1])) --end;
    if (begin == end) return FileError(path, "is empty; it should hold a 40-character Z85 key");
    return text.substr(begin, end - begin);
}

Expected<CurveKey> ParseKeyText(const std::string& path, const std::string& text) {
    Expected<CurveKey> key = CurveKey::FromZ85(text);
    if (!key) return FileError(path, key.status().message());
    return key;
}

// Opens an existing key file for reading.
Expected<int> OpenKeyFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) return FileError(path, "cannot open: " + ErrnoText());
    return fd;
}

bool EndsWith(const std::string& text, const std::string& suffix) {
    return text.size() >= suffix.size() &&
           text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Creates `path` (which must not exist) with exactly `mode` whatever the umask, and writes
// `text`. On any error the file is removed again.
Status CreateExclusive(const std::string& path, mode_t mode, const std::string& text) {
    FileDescriptor fd(
        ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOCTTY, mode));
    if (fd.get() < 0) {
        if (errno == EEXIST) {
            return FileError(path,
                             "exists; a key file is never overwritten (choose another "
                             "-o NAME, or remove the old files first)");
        }
        return FileError(path, "cannot create: " + ErrnoText());
    }
    const auto fail = [&](const std::string& what) {
        const std::string reason = what + ": " + ErrnoText();
        ::unlink(path.c_str());
        return FileError(path, reason);
    };
    // The umask may have taken bits away (or, for the public file, an odd umask kept fewer).
    if (::fchmod(fd.get(), mode) != 0) return fail("cannot set its mode");
    size_t written = 0;
    while (written < text.size()) {
        const ssize_t put = ::write(fd.get(), text.data() + written, text.size() - written);
        if (put < 0 && errno == EINTR) continue;
        if (put < 0) return fail("cannot write");
        written += static_cast<size_t>(put);
    }
    if (::fsync(fd.get()) != 0) return fail("cannot flush to disk");
    if (!fd.Close()) return fail("cannot close");
    return Status::Ok();
}

}  // namespace

Expected<CurveKey> ReadPublicKeyFile(const std::string& path) {
    Expected<int> opened = OpenKeyFile(path);
    if (!opened) return opened.status();
    FileDescriptor fd(*opened);
    struct stat info {};
    if (::fstat(fd.get(), &info) != 0) return FileError(path, "cannot stat: " + ErrnoText());
    Expected<std::string> text = ReadKeyText(path, fd.get(), info);
    if (!text) return text.status();
    return ParseKeyText(path, *text);
}

Expected<CurveKeyPair> ReadSecretKeyFile(const std::string& path) {
    if (EndsWith(path, ".pub")) {
        return FileError(path, "is a public key file; give the secret key (NAME.key) here");
    }
    Expected<int> opened = OpenKeyFile(path);
    if (!opened) return opened.status();
    FileDescriptor fd(*opened);
    struct stat info {};
    if (::fstat(fd.get(), &info) != 0) return FileError(path, "cannot stat: " + ErrnoText());
    if (S_ISREG(info.st_mode) && (info.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
        char mode[8];
        std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(info.st_mode & 07777));
        return FileError(path, std::string("holds a secret key but has mode ") + mode +
                                   ", which lets other users read or change it; run "
                                   "'chmod 600 " +
                                   path + "'");
    }
    Expected<std::string> text = ReadKeyText(path, fd.get(), info);
    if (!text) return text.status();
    Expected<CurveKey> secretKey = ParseKeyText(path, *text);
    if (!secretKey) return secretKey.status();
    Expected<CurveKey> publicKey = PublicKeyOf(*secretKey);
    if (!publicKey) return FileError(path, publicKey.status().message());
    return CurveKeyPair{*publicKey, *secretKey};
}

Expected<WrittenKeyPair> WriteNewKeyPair(const std::string& name) {
    if (name.empty()) return Status::Error("the key name (-o NAME) is empty");
    const std::string secretPath = name + ".key", publicPath = name + ".pub";
    // Checked first so that an existing NAME.pub leaves no fresh NAME.key behind; the
    // exclusive creation below still decides any race.
    struct stat info {};
    if (::lstat(publicPath.c_str(), &info) == 0) {
        return FileError(publicPath,
                         "exists; a key file is never overwritten (choose another -o NAME, or "
                         "remove the old files first)");
    }
    Expected<CurveKeyPair> pair = GenerateCurveKeyPair();
    if (!pair) return pair.status();
    RAYFARM_RETURN_IF_ERROR(
        CreateExclusive(secretPath, S_IRUSR | S_IWUSR, pair->secretKey.z85() + "\n"));
    Status wrotePublic = CreateExclusive(publicPath, S_IRUSR | S_IWUSR | S_IRGRP | S_IROTH,
                                         pair->publicKey.z85() + "\n");
    if (!wrotePublic.ok()) {
        ::unlink(secretPath.c_str());
        return wrotePublic;
    }
    return WrittenKeyPair{secretPath, publicPath, pair->publicKey};
}

}  // namespace rayfarm::net
