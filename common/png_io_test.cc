#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "absl/status/status.h"
#include "common/image.h"
#include "gtest/gtest.h"

namespace helm {
namespace {

std::string TempPath(const std::string& name) {
  std::string dir = ::testing::TempDir();
  if (!dir.empty() && dir.back() != '/') dir += '/';
  return dir + "png_io_test_" + name;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

GrayImage MakeGray(int width, int height) {
  GrayImage image;
  image.width = width;
  image.height = height;
  image.pixels.resize(static_cast<size_t>(width) * height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.pixels[static_cast<size_t>(y) * width + x] =
          static_cast<uint8_t>((x * 7 + y * 31) % 256);
    }
  }
  // The protocol's cell values must survive unchanged.
  image.pixels[0] = 1;
  image.pixels[1] = 127;
  image.pixels[2] = 255;
  image.pixels[3] = 0;
  return image;
}

RgbImage MakeRgb(int width, int height) {
  RgbImage image;
  image.width = width;
  image.height = height;
  image.pixels.resize(static_cast<size_t>(width) * height * 3);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    image.pixels[i] = static_cast<uint8_t>((i * 13 + i / 7) % 256);
  }
  return image;
}

constexpr char kSignature[] = "\x89PNG\r\n\x1a\n";

TEST(PngIoTest, GrayRoundTrip) {
  const std::string path = TempPath("gray.png");
  const GrayImage image = MakeGray(37, 23);
  ASSERT_TRUE(WriteGrayPng(path, image).ok());
  absl::StatusOr<GrayImage> read = ReadGrayPng(path);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->width, 37);
  EXPECT_EQ(read->height, 23);
  EXPECT_EQ(read->pixels, image.pixels);
}

TEST(PngIoTest, OnePixelGrayRoundTrip) {
  const std::string path = TempPath("one.png");
  GrayImage image;
  image.width = 1;
  image.height = 1;
  image.pixels = {127};
  ASSERT_TRUE(WriteGrayPng(path, image).ok());
  absl::StatusOr<GrayImage> read = ReadGrayPng(path);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->pixels, image.pixels);
}

TEST(PngIoTest, RgbWriteMatchesEncode) {
  const RgbImage image = MakeRgb(19, 11);
  absl::StatusOr<std::string> encoded = EncodeRgbPng(image);
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  ASSERT_GE(encoded->size(), 8u);
  EXPECT_EQ(encoded->substr(0, 8), std::string(kSignature, 8));

  const std::string path = TempPath("rgb.png");
  ASSERT_TRUE(WriteRgbPng(path, image).ok());
  EXPECT_EQ(ReadBytes(path), *encoded);
}

TEST(PngIoTest, RgbEncodingIsDeterministicAndContentDependent) {
  RgbImage image = MakeRgb(8, 8);
  absl::StatusOr<std::string> a = EncodeRgbPng(image);
  absl::StatusOr<std::string> b = EncodeRgbPng(image);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(*a, *b);
  image.pixels[5] ^= 0xff;
  absl::StatusOr<std::string> c = EncodeRgbPng(image);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(*a, *c);
}

TEST(PngIoTest, MissingFileIsNotFound) {
  const std::string path = TempPath("does_not_exist.png");
  absl::StatusOr<GrayImage> read = ReadGrayPng(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(read.status().message().find(path), std::string::npos) << read.status();
}

TEST(PngIoTest, TextFileIsNotAPng) {
  const std::string path = TempPath("text.png");
  WriteBytes(path, "this is certainly not an image\n");
  absl::StatusOr<GrayImage> read = ReadGrayPng(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(read.status().message().find("not a PNG"), std::string::npos) << read.status();
}

TEST(PngIoTest, EmptyFileIsNotAPng) {
  const std::string path = TempPath("empty.png");
  WriteBytes(path, "");
  absl::StatusOr<GrayImage> read = ReadGrayPng(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(read.status().message().find("not a PNG"), std::string::npos) << read.status();
}

TEST(PngIoTest, RgbPngIsRejectedByGrayReader) {
  const std::string path = TempPath("rgb_as_gray.png");
  ASSERT_TRUE(WriteRgbPng(path, MakeRgb(4, 3)).ok());
  absl::StatusOr<GrayImage> read = ReadGrayPng(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(read.status().message().find("RGB"), std::string::npos) << read.status();
  EXPECT_NE(read.status().message().find("mode L"), std::string::npos) << read.status();
  EXPECT_NE(read.status().message().find(path), std::string::npos) << read.status();
}

TEST(PngIoTest, TruncatedPngIsInvalid) {
  const std::string full_path = TempPath("full.png");
  ASSERT_TRUE(WriteGrayPng(full_path, MakeGray(64, 64)).ok());
  const std::string bytes = ReadBytes(full_path);
  ASSERT_GT(bytes.size(), 100u);
  const std::string path = TempPath("truncated.png");
  WriteBytes(path, bytes.substr(0, bytes.size() / 2));
  absl::StatusOr<GrayImage> read = ReadGrayPng(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(read.status().message().find(path), std::string::npos) << read.status();
}

TEST(PngIoTest, TruncatedHeaderIsInvalid) {
  const std::string full_path = TempPath("full2.png");
  ASSERT_TRUE(WriteGrayPng(full_path, MakeGray(8, 8)).ok());
  const std::string path = TempPath("truncated_header.png");
  WriteBytes(path, ReadBytes(full_path).substr(0, 12));
  absl::StatusOr<GrayImage> read = ReadGrayPng(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(PngIoTest, CorruptDataIsInvalid) {
  const std::string full_path = TempPath("full3.png");
  ASSERT_TRUE(WriteGrayPng(full_path, MakeGray(32, 32)).ok());
  std::string bytes = ReadBytes(full_path);
  // Flip bytes in the middle of the file (inside IDAT): the CRC check fails.
  for (size_t i = bytes.size() / 2; i < bytes.size() / 2 + 8; ++i) bytes[i] ^= 0x5a;
  const std::string path = TempPath("corrupt.png");
  WriteBytes(path, bytes);
  absl::StatusOr<GrayImage> read = ReadGrayPng(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(PngIoTest, DirectoryIsAnError) {
  absl::StatusOr<GrayImage> read = ReadGrayPng(::testing::TempDir());
  EXPECT_FALSE(read.ok());
}

TEST(PngIoTest, PipesAndDevicesAreRefusedWithoutReadingThem) {
  // A FIFO with no writer would block the reader forever; /dev/zero never ends.
  const std::string fifo = TempPath("map.fifo");
  std::remove(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {fifo, std::string("/dev/zero")}) {
    absl::StatusOr<GrayImage> read = ReadGrayPng(path);
    ASSERT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument) << path;
    EXPECT_NE(read.status().message().find("not a regular file"), std::string::npos)
        << read.status();
  }
  std::remove(fifo.c_str());
}

TEST(PngIoTest, AnImageWiderThanTheLimitIsRefusedFromItsHeader) {
  const std::string path = TempPath("wide.png");
  ASSERT_TRUE(WriteGrayPng(path, MakeGray(300, 2)).ok());
  absl::StatusOr<GrayImage> read = ReadGrayPng(path, 256);
  ASSERT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(read.status().message().find("300x2 px; at most 256"), std::string::npos)
      << read.status();
  EXPECT_TRUE(ReadGrayPng(path, 300).ok());
}

TEST(PngIoTest, WriteIntoMissingDirectoryIsUnavailable) {
  const std::string path = TempPath("no_such_dir/sub/out.png");
  absl::Status gray = WriteGrayPng(path, MakeGray(4, 4));
  EXPECT_EQ(gray.code(), absl::StatusCode::kUnavailable) << gray;
  EXPECT_NE(gray.message().find(path), std::string::npos) << gray;
  absl::Status rgb = WriteRgbPng(path, MakeRgb(4, 4));
  EXPECT_EQ(rgb.code(), absl::StatusCode::kUnavailable) << rgb;
}

TEST(PngIoTest, EmptyOrInconsistentImagesAreInvalid) {
  const std::string path = TempPath("bad.png");
  EXPECT_EQ(WriteGrayPng(path, GrayImage{}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(WriteRgbPng(path, RgbImage{}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeRgbPng(RgbImage{}).status().code(), absl::StatusCode::kInvalidArgument);

  GrayImage gray = MakeGray(5, 5);
  gray.pixels.pop_back();
  EXPECT_EQ(WriteGrayPng(path, gray).code(), absl::StatusCode::kInvalidArgument);
  RgbImage rgb = MakeRgb(5, 5);
  rgb.pixels.resize(25);  // one byte per pixel instead of three
  EXPECT_EQ(WriteRgbPng(path, rgb).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeRgbPng(rgb).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace helm
