/// @file png_io.cpp
/// @brief PNG files through libpng's simplified API, which reports errors as return codes and
/// messages (no setjmp/longjmp crossing C++ frames).
#include <png.h>

#include <cstring>

#include "pbf/io.hpp"
#include "pbf/preview.hpp"

namespace pbf {

namespace {

png_uint_32 png_format(int channels) {
  switch (channels) {
    case 3: return PNG_FORMAT_RGB;
    case 4: return PNG_FORMAT_RGBA;
    default: throw IoError("write_png: expected 3 or 4 channels, got " + std::to_string(channels));
  }
}

png_image blank_image() {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  return image;
}

}  // namespace

namespace {

png_image png_for(const Image& image, const std::filesystem::path& path) {
  const std::size_t expected = static_cast<std::size_t>(image.width) * image.height * image.channels;
  if (image.width <= 0 || image.height <= 0 || image.pixels.size() != expected)
    throw IoError("write_png: " + path.string() + ": image size and pixel count disagree");
  png_image png = blank_image();
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = png_format(image.channels);
  // Previews are looked at once and thrown away: favour write speed over file size.
  png.flags = PNG_IMAGE_FLAG_FAST;
  return png;
}

}  // namespace

void write_png(const Image& image, const std::filesystem::path& path) {
  png_image png = png_for(image, path);
  if (!png_image_write_to_file(&png, path.c_str(), 0, image.pixels.data(), 0, nullptr))
    throw IoError("cannot write " + path.string() + ": " + png.message);
}

std::string encode_png(const Image& image, const std::filesystem::path& path) {
  png_image png = png_for(image, path);
  std::string bytes(PNG_IMAGE_PNG_SIZE_MAX(png), '\0');  // libpng's bound for any compression
  png_alloc_size_t size = bytes.size();
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, image.pixels.data(), 0, nullptr))
    throw IoError(path.string() + ": cannot encode PNG (" + png.message + ")");
  bytes.resize(size);
  return bytes;
}

Image read_png(const std::filesystem::path& path) {
  png_image png = blank_image();
  if (!png_image_begin_read_from_file(&png, path.c_str()))
    throw IoError("cannot read " + path.string() + ": " + png.message);
  const bool alpha = (png.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  png.format = alpha ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
  Image image;
  image.width = static_cast<int>(png.width);
  image.height = static_cast<int>(png.height);
  image.channels = alpha ? 4 : 3;
  image.pixels.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, image.pixels.data(), 0, nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    throw IoError("cannot read " + path.string() + ": " + message);
  }
  return image;
}

}  // namespace pbf
