#pragma once

#include <string>

#include "common/net/curve_key.h"
#include "common/util/status.h"

namespace rayfarm::net {

// CURVE key files as `rayfarm keygen -o NAME` writes them: NAME.key holds the secret key and
// NAME.pub the public key, each as one line of 40 Z85 characters. Whitespace around the key
// is ignored, anything else is an error. Every error message names the file and what is
// wrong with it, and never quotes a secret.

// A key file is at most this large; anything longer is not one of ours (and is not read).
constexpr size_t kMaxKeyFileBytes = 1024;

// Error when the file cannot be read, is not a regular file, or does not hold one key.
Expected<CurveKey> ReadPublicKeyFile(const std::string& path);

// As ReadPublicKeyFile, and also an error when other users may read the file (group or world
// read or write permission: "chmod 600"), or when it is named *.pub (a public key given where
// the secret one belongs). The public half is derived from the secret one.
Expected<CurveKeyPair> ReadSecretKeyFile(const std::string& path);

struct WrittenKeyPair {
    std::string secretPath;  // NAME.key, mode 0600
    std::string publicPath;  // NAME.pub, mode 0644
    CurveKey publicKey;
};

// Generates a key pair with libzmq and writes NAME.key and NAME.pub. Error, and nothing
// written or left behind, when either file exists: the secret key is created with O_EXCL, so
// two runs racing for one name cannot both win, and no key is ever overwritten.
Expected<WrittenKeyPair> WriteNewKeyPair(const std::string& name);

}  // namespace rayfarm::net
