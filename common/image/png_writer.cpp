#include "common/image/png_writer.h"

#include <png.h>
#include <zlib.h>

#include <glm/gtc/type_ptr.hpp>

#include <cctype>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <system_error>
#include <vector>

#include "common/image/encode.h"
#include "common/image/temporary_path.h"

namespace rayfarm::image {
namespace {

// Set here, not left to libpng's defaults, so that the bytes of a file depend on the image
// alone. These are the settings of Debian's OpenImageIO 2.4.7 (zlib level 6, libpng's
// adaptive choice among all five row filters): its PNGs and ours have byte-identical IDAT
// data, so files keep their size. (No filter at all was 12% smaller on the SPD tetra render
// but 2% larger on the teapot.)
constexpr int kCompressionLevel = 6;
constexpr int kRowFilters = PNG_ALL_FILTERS;

// What the libpng calls need, as plain data: WritePngFile runs under setjmp/longjmp.
struct PngJob {
    std::FILE* file;
    png_uint_32 width;
    png_uint_32 height;
    const float* rgb;  // height rows of width * 3 linear floats, top row first
    Transfer transfer;
    png_byte* row;  // width * 3 bytes: one row encoded at a time, not a copy of the frame
    bool srgb;
    png_text* texts;
    int textCount;
    int writeErrno;   // errno of a failed fwrite, else 0
    char error[256];  // why it failed, when it did
};

// libpng's error callback must not return (png_set_error_fn in libpng-manual.txt): it jumps
// back to the setjmp of WritePngFile, after keeping the message.
[[noreturn]] void OnPngError(png_structp png, png_const_charp message) {
    PngJob* job = static_cast<PngJob*>(png_get_error_ptr(png));
    std::snprintf(job->error, sizeof(job->error), "libpng: %s", message);
    png_longjmp(png, 1);
}

// Warnings (nothing that changes the file we asked for) are not worth a line on stderr.
void OnPngWarning(png_structp /*png*/, png_const_charp /*message*/) {}

// libpng's own stdio writer says only "Write Error"; this one keeps errno (ENOSPC, EFBIG...).
void OnPngWrite(png_structp png, png_bytep data, size_t length) {
    PngJob* job = static_cast<PngJob*>(png_get_io_ptr(png));
    if (std::fwrite(data, 1, length, job->file) != length) {
        job->writeErrno = errno != 0 ? errno : EIO;
        png_error(png, "write failed");
    }
}

void OnPngFlush(png_structp png) {
    PngJob* job = static_cast<PngJob*>(png_get_io_ptr(png));
    if (std::fflush(job->file) != 0) {
        job->writeErrno = errno != 0 ? errno : EIO;
        png_error(png, "write failed");
    }
}

// C style on purpose: a libpng error longjmps from inside libpng (through the callbacks above)
// back to the setjmp here, and a longjmp runs no destructors, so no object with one lives in
// this function or in those callbacks. Returns false with job->error set when libpng fails;
// every libpng allocation is freed either way.
bool WritePngFile(PngJob* job) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, job, OnPngError, OnPngWarning);
    if (png == nullptr) {
        std::snprintf(job->error, sizeof(job->error), "libpng cannot allocate its state");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (info == nullptr) {
        png_destroy_write_struct(&png, nullptr);
        std::snprintf(job->error, sizeof(job->error), "libpng cannot allocate its state");
        return false;
    }
    // `png` and `info` are not assigned after this point, so they keep their values across
    // the longjmp (C11 7.13.2.1).
    if (setjmp(png_jmpbuf(png)) != 0) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    png_set_write_fn(png, job, OnPngWrite, OnPngFlush);
    png_set_IHDR(png, info, job->width, job->height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, kCompressionLevel);
    png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, kRowFilters);
    if (job->srgb) {
        // The chunks OpenImageIO writes for an sRGB image, rendering intent included; its
        // reader reports the sRGB chunk as oiio:ColorSpace "sRGB".
        png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_ABSOLUTE);
    } else {
        // Read back as oiio:ColorSpace "linear" (with oiio:Gamma 1).
        png_set_gAMA_fixed(png, info, PNG_GAMMA_LINEAR);
    }
    if (job->textCount > 0) png_set_text(png, info, job->texts, job->textCount);
    png_write_info(png, info);
    const size_t rowBytes = size_t(job->width) * 3;
    for (png_uint_32 y = 0; y < job->height; ++y) {
        const float* linear = job->rgb + y * rowBytes;
        for (size_t i = 0; i < rowBytes; ++i) job->row[i] = EncodeUint8(linear[i], job->transfer);
        png_write_row(png, job->row);
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return true;
}

// A PNG keyword (PNG specification, 11.3.4.2 "tEXt"): 1 to 79 Latin-1 characters, no leading,
// trailing or consecutive spaces. libpng would otherwise truncate or rewrite the key with a
// warning and the file would come back with another key; printable ASCII keeps it simple.
bool IsPngKeyword(const std::string& key) {
    if (key.empty() || key.size() > 79 || key.front() == ' ' || key.back() == ' ') return false;
    for (size_t i = 0; i < key.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(key[i]);
        if (c < 0x20 || c > 0x7e || (c == ' ' && key[i + 1] == ' ')) return false;
    }
    return true;
}

// tEXt is Latin-1 (PNG specification, 11.3.4.3); anything beyond ASCII goes to iTXt as UTF-8.
bool IsAscii(const std::string& text) {
    for (const char c : text) {
        if (static_cast<unsigned char>(c) >= 0x80) return false;
    }
    return true;
}

}  // namespace

bool IsPngPath(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".png";
}

namespace {

// The metadata as libpng's text chunks; an error names a key PNG cannot hold. The chunks
// point into `metadata`, which must outlive them.
Status PngTexts(const std::map<std::string, std::string>& metadata, const std::string& prefix,
                std::vector<png_text>& texts) {
    texts.reserve(metadata.size());
    for (const auto& [key, value] : metadata) {
        if (!IsPngKeyword(key)) {
            return Status::Error(prefix + "the metadata key \"" + key +
                                 "\" is not a PNG keyword (1 to 79 printable ASCII characters, "
                                 "no leading, trailing or double spaces)");
        }
        png_text text{};
        text.compression = IsAscii(value) ? PNG_TEXT_COMPRESSION_NONE : PNG_ITXT_COMPRESSION_NONE;
        // libpng copies keys and texts (png_set_text); its struct is just not const-correct.
        text.key = const_cast<char*>(key.c_str());
        text.text = const_cast<char*>(value.c_str());
        texts.push_back(text);
    }
    return Status::Ok();
}

}  // namespace

Status WritePng(const std::string& path, const Image& image, const WriteOptions& options) {
    const std::string prefix = "cannot write image " + path + ": ";
    // Everything that allocates happens before the file exists, so a bad_alloc (caught by
    // WriteImage) cannot leave a temporary file behind.
    std::vector<png_text> texts;
    RAYFARM_RETURN_IF_ERROR(PngTexts(options.metadata, prefix, texts));
    std::vector<png_byte> row(size_t(image.width) * 3);
    const std::string temporary = TemporaryPathFor(path);

    // "x": never reuse an existing file (a stale temporary, a planted link); "e": close on
    // exec, as the render command starts worker processes (both glibc extensions).
    std::FILE* file = std::fopen(temporary.c_str(), "wbxe");
    if (file == nullptr) {
        const std::error_code error(errno, std::generic_category());
        return Status::Error(prefix + "cannot create " + temporary + ": " + error.message());
    }
    PngJob job{};
    job.file = file;
    job.width = png_uint_32(image.width);
    job.height = png_uint_32(image.height);
    job.rgb = image.pixels.empty() ? nullptr : glm::value_ptr(image.pixels.front());
    job.transfer = options.transfer;
    job.row = row.data();
    job.srgb = options.transfer == Transfer::kSrgb;
    job.texts = texts.data();
    job.textCount = int(texts.size());
    const bool encoded = WritePngFile(&job);
    // fclose flushes, so it can fail too (a full disk shows up here).
    const int closeErrno = std::fclose(file) == 0 ? 0 : (errno != 0 ? errno : EIO);
    if (!encoded || closeErrno != 0) {
        std::remove(temporary.c_str());
        const int writeErrno = job.writeErrno != 0 ? job.writeErrno : closeErrno;
        if (writeErrno == 0) return Status::Error(prefix + job.error);
        const std::error_code error(writeErrno, std::generic_category());
        return Status::Error(prefix + "writing " + temporary + " failed: " + error.message());
    }
    if (std::rename(temporary.c_str(), path.c_str()) != 0) {
        const std::error_code error(errno, std::generic_category());
        std::remove(temporary.c_str());
        return Status::Error(prefix +
                             "cannot rename the temporary file into place: " + error.message());
    }
    return Status::Ok();
}

}  // namespace rayfarm::image
