// PNG file IO with libpng (image.h).
//
// libpng reports errors by longjmp()ing out of its callbacks. To keep that well defined in C++,
// every function that calls setjmp() (the *Raw helpers below) holds only trivially destructible
// locals (raw pointers, ints) and touches no C++ object with a destructor between setjmp() and
// its return. The Status-returning entry points own all C++ objects and call the helpers.
#include <png.h>
#include <sys/stat.h>

#include <cerrno>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "common/image.h"
#include "common/utf8.h"

namespace helm {
namespace {

constexpr size_t kSignatureSize = 8;
constexpr size_t kMessageSize = 256;

std::string ErrnoText(int err) { return std::error_code(err, std::generic_category()).message(); }

// ---------------------------------------------------------------------------------------------
// libpng callbacks (shared by reading and writing). The error pointer of every png_struct we
// create points at a char[kMessageSize] buffer that receives the last error message.

[[noreturn]] void PngErrorFn(png_structp png, png_const_charp message) {
  char* buffer = static_cast<char*>(png_get_error_ptr(png));
  if (buffer != nullptr) {
    std::snprintf(buffer, kMessageSize, "%s", message != nullptr ? message : "unknown error");
  }
  png_longjmp(png, 1);
}

void PngWarningFn(png_structp /*png*/, png_const_charp /*message*/) {}

// ---------------------------------------------------------------------------------------------
// Reading from a memory buffer.

struct MemoryReader {
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t pos = 0;
};

void PngReadFn(png_structp png, png_bytep out, png_size_t length) {
  MemoryReader* reader = static_cast<MemoryReader*>(png_get_io_ptr(png));
  if (reader == nullptr || reader->size - reader->pos < length) {
    png_error(png, "unexpected end of file (truncated PNG)");
  }
  std::memcpy(out, reader->data + reader->pos, length);
  reader->pos += length;
}

// Everything a read needs, all trivially destructible. Created and destroyed by ReadGrayPng.
struct ReadContext {
  png_structp png = nullptr;
  png_infop info = nullptr;
  MemoryReader reader;
  char message[kMessageSize] = {};
  png_uint_32 width = 0;
  png_uint_32 height = 0;
  int bit_depth = 0;
  int color_type = 0;
  size_t row_bytes = 0;
};

// Reads the header. Returns false (message set) on a libpng error.
bool ReadHeaderRaw(ReadContext* ctx) {
  if (setjmp(png_jmpbuf(ctx->png)) != 0) return false;
  png_set_read_fn(ctx->png, &ctx->reader, PngReadFn);
  png_read_info(ctx->png, ctx->info);
  png_get_IHDR(ctx->png, ctx->info, &ctx->width, &ctx->height, &ctx->bit_depth, &ctx->color_type,
               nullptr, nullptr, nullptr);
  return true;
}

// Reads the pixels into rows (height pointers), then the trailing chunks. No transformations are
// requested, so the samples arrive exactly as stored (no gamma, no scaling).
bool ReadPixelsRaw(ReadContext* ctx, png_bytepp rows) {
  if (setjmp(png_jmpbuf(ctx->png)) != 0) return false;
  png_set_interlace_handling(ctx->png);
  png_read_update_info(ctx->png, ctx->info);
  ctx->row_bytes = png_get_rowbytes(ctx->png, ctx->info);
  if (ctx->row_bytes != ctx->width) png_error(ctx->png, "unexpected row size");
  png_read_image(ctx->png, rows);
  png_read_end(ctx->png, nullptr);
  return true;
}

// "an 8-bit RGB", "a 16-bit grayscale", ...
std::string DescribeFormat(int color_type, int bit_depth) {
  std::string kind;
  switch (color_type) {
    case PNG_COLOR_TYPE_GRAY:
      kind = "grayscale";
      break;
    case PNG_COLOR_TYPE_GRAY_ALPHA:
      kind = "grayscale+alpha (mode LA)";
      break;
    case PNG_COLOR_TYPE_RGB:
      kind = "RGB";
      break;
    case PNG_COLOR_TYPE_RGB_ALPHA:
      kind = "RGBA";
      break;
    case PNG_COLOR_TYPE_PALETTE:
      kind = "palette (mode P)";
      break;
    default:
      kind = absl::StrCat("colour type ", color_type);
      break;
  }
  const char* article = bit_depth == 8 ? "an" : "a";
  return absl::StrCat(article, " ", bit_depth, "-bit ", kind);
}

// Reads a whole file into memory. Errors: NOT_FOUND (cannot open), INVALID_ARGUMENT (a directory,
// not a regular file — a pipe or a device would block or never end —, or over kMaxFileBytes).
absl::StatusOr<std::string> ReadFileBytes(const std::string& path) {
  constexpr int64_t kMaxFileBytes = 64ll << 20;  // a 4096² map compresses far below this
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      return absl::InvalidArgumentError(
          absl::StrCat("cannot read map file '", path, "': it is a directory, not a PNG file"));
    }
    if (!S_ISREG(st.st_mode)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "cannot read map file '", path, "': not a regular file (a pipe, socket or device)"));
    }
    if (st.st_size > kMaxFileBytes) {
      return absl::InvalidArgumentError(
          absl::StrCat("cannot read map file '", path, "': ", st.st_size >> 20,
                       " MiB; a map file is at most ", kMaxFileBytes >> 20, " MiB"));
    }
  }
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    const int err = errno;
    return absl::NotFoundError(
        absl::StrCat("cannot open map file '", Utf8Abbrev(path, 300), "': ", ErrnoText(err)));
  }
  std::string bytes;
  char buffer[1 << 16];
  while (true) {
    const size_t n = std::fread(buffer, 1, sizeof(buffer), file);
    bytes.append(buffer, n);
    if (n < sizeof(buffer)) break;
    if (static_cast<int64_t>(bytes.size()) > kMaxFileBytes) {  // it grew while read
      std::fclose(file);
      return absl::InvalidArgumentError(absl::StrCat("cannot read map file '", path,
                                                     "': more than ", kMaxFileBytes >> 20, " MiB"));
    }
  }
  const bool failed = std::ferror(file) != 0;
  const int err = errno;
  std::fclose(file);
  if (failed) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot read map file '", path, "': ", ErrnoText(err)));
  }
  return bytes;
}

// ---------------------------------------------------------------------------------------------
// Writing into a std::string.

struct WriteContext {
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::string* out = nullptr;  // not owned
  char message[kMessageSize] = {};
};

void PngWriteFn(png_structp png, png_bytep data, png_size_t length) {
  WriteContext* ctx = static_cast<WriteContext*>(png_get_io_ptr(png));
  bool ok = true;
  try {
    ctx->out->append(reinterpret_cast<const char*>(data), length);
  } catch (...) {
    ok = false;
  }
  // png_error longjmps; do it outside the catch block so the exception is fully handled first.
  if (!ok) png_error(png, "out of memory while encoding PNG");
}

void PngFlushFn(png_structp /*png*/) {}

// Encodes rows of `width * channels` bytes. Returns false (message set) on a libpng error.
bool EncodeRaw(WriteContext* ctx, const uint8_t* pixels, int width, int height, int color_type,
               int channels) {
  if (setjmp(png_jmpbuf(ctx->png)) != 0) return false;
  png_set_write_fn(ctx->png, ctx, PngWriteFn, PngFlushFn);
  png_set_IHDR(ctx->png, ctx->info, static_cast<png_uint_32>(width),
               static_cast<png_uint_32>(height), 8, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(ctx->png, ctx->info);
  const size_t stride = static_cast<size_t>(width) * static_cast<size_t>(channels);
  for (int y = 0; y < height; ++y) {
    png_write_row(ctx->png, pixels + static_cast<size_t>(y) * stride);
  }
  png_write_end(ctx->png, ctx->info);
  return true;
}

absl::Status CheckImage(int width, int height, size_t pixel_count, int channels) {
  if (width <= 0 || height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot encode an empty image (", width, "x", height, ")"));
  }
  if (width > static_cast<int>(PNG_USER_WIDTH_MAX) ||
      height > static_cast<int>(PNG_USER_HEIGHT_MAX)) {
    return absl::InvalidArgumentError(
        absl::StrCat("image too large to encode (", width, "x", height, ")"));
  }
  const size_t expected =
      static_cast<size_t>(width) * static_cast<size_t>(height) * static_cast<size_t>(channels);
  if (pixel_count != expected) {
    return absl::InvalidArgumentError(absl::StrCat("image of ", width, "x", height, " with ",
                                                   channels, " channel(s) needs ", expected,
                                                   " bytes but has ", pixel_count));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> Encode(const uint8_t* pixels, int width, int height, int color_type,
                                   int channels) {
  std::string out;
  WriteContext ctx;
  ctx.out = &out;
  ctx.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, ctx.message, PngErrorFn, PngWarningFn);
  if (ctx.png == nullptr) return absl::ResourceExhaustedError("cannot create PNG writer");
  ctx.info = png_create_info_struct(ctx.png);
  if (ctx.info == nullptr) {
    png_destroy_write_struct(&ctx.png, nullptr);
    return absl::ResourceExhaustedError("cannot create PNG writer");
  }
  const bool ok = EncodeRaw(&ctx, pixels, width, height, color_type, channels);
  png_destroy_write_struct(&ctx.png, &ctx.info);
  if (!ok) return absl::InternalError(absl::StrCat("PNG encoding failed: ", ctx.message));
  return out;
}

absl::Status WriteFileBytes(const std::string& path, const std::string& bytes) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    const int err = errno;
    return absl::UnavailableError(absl::StrCat("cannot write '", path, "': ", ErrnoText(err)));
  }
  const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), file);
  int err = errno;
  bool ok = written == bytes.size();
  if (std::fclose(file) != 0) {
    if (ok) err = errno;
    ok = false;
  }
  if (!ok) {
    return absl::UnavailableError(absl::StrCat("cannot write '", path, "': ", ErrnoText(err)));
  }
  return absl::OkStatus();
}

absl::Status WriteImage(const std::string& path, const uint8_t* pixels, size_t pixel_count,
                        int width, int height, int color_type, int channels) {
  if (absl::Status s = CheckImage(width, height, pixel_count, channels); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("cannot write '", path, "': ", s.message()));
  }
  absl::StatusOr<std::string> bytes = Encode(pixels, width, height, color_type, channels);
  if (!bytes.ok()) {
    return absl::UnavailableError(
        absl::StrCat("cannot write '", path, "': ", bytes.status().message()));
  }
  return WriteFileBytes(path, *bytes);
}

}  // namespace

absl::StatusOr<GrayImage> ReadGrayPng(const std::string& path, int max_side) {
  absl::StatusOr<std::string> bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();

  if (bytes->size() < kSignatureSize ||
      png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes->data()), 0, kSignatureSize) != 0) {
    return absl::InvalidArgumentError(absl::StrCat("'", path, "' is not a PNG file"));
  }

  ReadContext ctx;
  ctx.reader.data = reinterpret_cast<const uint8_t*>(bytes->data());
  ctx.reader.size = bytes->size();
  ctx.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, ctx.message, PngErrorFn, PngWarningFn);
  if (ctx.png == nullptr) return absl::ResourceExhaustedError("cannot create PNG reader");
  ctx.info = png_create_info_struct(ctx.png);
  if (ctx.info == nullptr) {
    png_destroy_read_struct(&ctx.png, nullptr, nullptr);
    return absl::ResourceExhaustedError("cannot create PNG reader");
  }
  // Releases the libpng structs on every path below.
  struct Destroyer {
    ReadContext* ctx;
    ~Destroyer() { png_destroy_read_struct(&ctx->png, &ctx->info, nullptr); }
  } destroyer{&ctx};

  const auto corrupt = [&path, &ctx]() {
    return absl::InvalidArgumentError(
        absl::StrCat("'", path, "' is truncated or corrupt: ", ctx.message));
  };

  if (!ReadHeaderRaw(&ctx)) return corrupt();
  if (ctx.color_type != PNG_COLOR_TYPE_GRAY || ctx.bit_depth != 8) {
    return absl::InvalidArgumentError(absl::StrCat("'", path, "' is ",
                                                   DescribeFormat(ctx.color_type, ctx.bit_depth),
                                                   " PNG; expected 8-bit grayscale (mode L)"));
  }
  if (max_side > 0 && (ctx.width > static_cast<png_uint_32>(max_side) ||
                       ctx.height > static_cast<png_uint_32>(max_side))) {
    return absl::InvalidArgumentError(absl::StrCat("'", path, "' is ", ctx.width, "x", ctx.height,
                                                   " px; at most ", max_side, " px per side"));
  }
  // Deflate cannot expand data by more than about 1032:1, so a header that claims far more pixels
  // than the file could hold is corrupt; refusing it early avoids a huge allocation.
  const uint64_t raw_bytes = (static_cast<uint64_t>(ctx.width) + 1) * ctx.height;
  if (raw_bytes > 1100ull * bytes->size() + (1ull << 20)) {
    return absl::InvalidArgumentError(
        absl::StrCat("'", path, "' is truncated or corrupt: ", ctx.width, "x", ctx.height,
                     " pixels cannot fit in ", bytes->size(), " bytes"));
  }

  GrayImage image;
  image.width = static_cast<int>(ctx.width);
  image.height = static_cast<int>(ctx.height);
  image.pixels.assign(static_cast<size_t>(ctx.width) * ctx.height, 0);
  std::vector<png_bytep> rows(ctx.height);
  for (png_uint_32 y = 0; y < ctx.height; ++y) {
    rows[y] = image.pixels.data() + static_cast<size_t>(y) * ctx.width;
  }
  if (!ReadPixelsRaw(&ctx, rows.data())) return corrupt();
  return image;
}

absl::Status WriteGrayPng(const std::string& path, const GrayImage& image) {
  return WriteImage(path, image.pixels.data(), image.pixels.size(), image.width, image.height,
                    PNG_COLOR_TYPE_GRAY, 1);
}

absl::Status WriteRgbPng(const std::string& path, const RgbImage& image) {
  return WriteImage(path, image.pixels.data(), image.pixels.size(), image.width, image.height,
                    PNG_COLOR_TYPE_RGB, 3);
}

absl::StatusOr<std::string> EncodeRgbPng(const RgbImage& image) {
  if (absl::Status s = CheckImage(image.width, image.height, image.pixels.size(), 3); !s.ok()) {
    return s;
  }
  return Encode(image.pixels.data(), image.width, image.height, PNG_COLOR_TYPE_RGB, 3);
}

}  // namespace helm
