#pragma once

// The plain C interface between common/image/image.cpp and the OpenImageIO module
// (librayfarm_image_oiio.so), which image.cpp loads with dlopen on the first image read or
// write. OpenImageIO 2.4 drags ~260 shared libraries and ~157k symbol relocations into any
// process that links it (0.2 s of start-up on a quiet 2-core machine); loading it only when an
// image is touched spares `rayfarm --help`, and every worker whose scene has no texture.
//
// Only C types cross this boundary (no std::string, no exceptions, no allocation on one side
// freed on the other), so the two sides need to agree on nothing but this header. The module
// copies its results into memory the caller hands out through RayfarmImageSink callbacks.

#include <stddef.h>  // NOLINT(modernize-deprecated-headers): shared with the C ABI
#include <stdint.h>  // NOLINT(modernize-deprecated-headers)

extern "C" {

// Bumped whenever a struct below changes layout or a function changes meaning: a module of
// another version is refused with a message instead of being called wrongly.
#define RAYFARM_IMAGE_MODULE_ABI 1

// The one symbol the module exports.
#define RAYFARM_IMAGE_MODULE_ENTRY "RayfarmImageModule"

// Where the module puts what it produces. Each callback receives `context` as given.
struct RayfarmImageSink {
    void* context;
    // Called once per successful read with the image size; returns room for width * height *
    // 3 floats (linear RGB, row-major, top row first), or null when that cannot be allocated.
    float* (*allocate)(void* context, int width, int height);
    // Called for each string attribute found by read_metadata.
    void (*attribute)(void* context, const char* key, const char* value);
    // Called at most once, with the whole message, when the call fails.
    void (*error)(void* context, const char* message);
};

// transfer: 0 = sRGB, 1 = linear (rayfarm::image::Transfer).
enum { kRayfarmTransferSrgb = 0, kRayfarmTransferLinear = 1 };

// Every function returns 1 on success and 0 on failure (after calling sink->error). None
// throws; none keeps a pointer it was given after it returns.
struct RayfarmImageApi {
    uint32_t abi;   // RAYFARM_IMAGE_MODULE_ABI of the module
    uint32_t size;  // sizeof(RayfarmImageApi) of the module
    // Writes width x height linear RGB floats (`rgb`, 3 per pixel) to `path`, in the format of
    // its extension, with `count` string attributes keys[i] = values[i].
    int (*write)(const char* path, int width, int height, const float* rgb, int transfer,
                 const char* const* keys, const char* const* values, size_t count,
                 const RayfarmImageSink* sink);
    // Reads the file `name`, or, when `bytes` is not null, the `size` bytes at `bytes` (then
    // `name` only picks the format and names the image in messages).
    int (*read)(const char* name, const char* bytes, size_t size, const RayfarmImageSink* sink);
    // Reports the string attributes of the file `path` through sink->attribute.
    int (*read_metadata)(const char* path, const RayfarmImageSink* sink);
};

// The module's table when it speaks `abi`, else null.
typedef const RayfarmImageApi* (*RayfarmImageModuleFunction)(uint32_t abi);

}  // extern "C"
