// Plain 8-bit images (grayscale and RGB) and PNG file IO behind our own interface (libpng is
// an implementation detail of png_io.cc).
#ifndef HELM_COMMON_IMAGE_H_
#define HELM_COMMON_IMAGE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace helm {

// Row-major 8-bit grayscale image; pixel (x, y) at pixels[y * width + x].
struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;
};

// Row-major 8-bit RGB image; pixel (x, y) at pixels[3 * (y * width + x) + {0,1,2}].
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;
};

// Reads an 8-bit grayscale PNG (colour type 0, bit depth 8, "mode L") as stored, no scaling.
// Errors (message names the file): NOT_FOUND if it cannot be opened, INVALID_ARGUMENT if it is not
// a PNG, is truncated/corrupt, or has another colour type or bit depth (the message says which),
// is not a regular file, is over 64 MiB, or (max_side > 0) is wider or taller than max_side
// pixels — told from the header, before any pixel is decoded.
absl::StatusOr<GrayImage> ReadGrayPng(const std::string& path, int max_side = 0);

// Writes an 8-bit grayscale / RGB PNG. Errors: UNAVAILABLE naming the file when it cannot be
// written, INVALID_ARGUMENT for an empty or inconsistent image.
absl::Status WriteGrayPng(const std::string& path, const GrayImage& image);
absl::Status WriteRgbPng(const std::string& path, const RgbImage& image);

// Encodes an RGB image as PNG bytes in memory (for reports sent over the wire).
absl::StatusOr<std::string> EncodeRgbPng(const RgbImage& image);

}  // namespace helm

#endif  // HELM_COMMON_IMAGE_H_
