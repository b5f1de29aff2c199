#pragma once
/// @file preview.hpp
/// @brief Preview PNGs rendered off-screen with OSMesa (llvmpipe): no display, no X, no GPU.
///
/// Particles are drawn as GL_POINTS whose fragment shader turns each point into a lit sphere
/// with correct depth (the point-sprite idea of the seed presentation), sized by the particle
/// radius (particle_spacing / 2) in perspective and coloured by speed with viridis over a range
/// fixed per scene (preview_speed_max), so a sequence does not flicker. The domain box (with its
/// animated wall at the frame's time) is outlined and colliders are drawn as translucent solids.
///
/// The common case is one call, write_preview(). PreviewRenderer gives control: it keeps the
/// OSMesa context and GL objects alive across frames and returns the image in memory.
///
/// In a build without OSMesa or libpng (PBF_WITH_OSMESA=OFF) only preview_available() (false),
/// preview_unavailable_reason() and write_preview() (which throws PreviewError) exist.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "pbf/frame.hpp"
#include "pbf/scene.hpp"

#if defined(PBF_PREVIEW_AVAILABLE) && PBF_PREVIEW_AVAILABLE
#define PBF_PREVIEW_BUILT 1
#else
#define PBF_PREVIEW_BUILT 0
#endif

namespace pbf {

/// The off-screen renderer could not be created or failed (OSMesa, GL, shader compilation), or
/// this build has no preview support. Exit status 1 in the driver.
class PreviewError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// True when this build renders previews (OSMesa and libpng were found at configure time).
inline bool preview_available() { return PBF_PREVIEW_BUILT != 0; }

/// The one-line explanation to print when preview_available() is false.
inline std::string preview_unavailable_reason() {
  return "previews are unavailable: this pbf was built without OSMesa/libpng (PBF_WITH_OSMESA=OFF); "
         "install libosmesa6-dev and libpng-dev and rebuild to enable them";
}

#if PBF_PREVIEW_BUILT

/// An 8-bit image, rows top to bottom, channels interleaved (3 = RGB, 4 = RGBA).
struct Image {
  int width = 0;
  int height = 0;
  int channels = 3;
  std::vector<std::uint8_t> pixels;

  const std::uint8_t* pixel(int x, int y) const {
    return pixels.data() + (static_cast<std::size_t>(y) * width + x) * channels;
  }
  std::uint8_t* pixel(int x, int y) {
    return pixels.data() + (static_cast<std::size_t>(y) * width + x) * channels;
  }
};

/// What is drawn besides the scene itself.
struct PreviewOptions {
  bool overlay = true;  ///< frame number and time (top left), speed legend (top right)
};

/// The camera a preview uses: the scene's output.preview.camera when given, otherwise one that
/// looks at the domain centre from the front (+z side, gravity's opposite as up), raised by
/// 20 degrees, at the distance where every corner of the domain fits the image with a margin.
Camera preview_camera(const Scene& scene);

/// Column-major 4x4 matrices (OpenGL convention) of the preview camera for the scene's image
/// size (output.preview width x height); near and far planes enclose the whole domain.
struct CameraMatrices {
  std::array<float, 16> view{};
  std::array<float, 16> projection{};
};
CameraMatrices preview_camera_matrices(const Scene& scene);

/// The speed (m/s) mapped to the top of the colormap: the free-fall speed sqrt(2 g H) over the
/// domain height H along gravity, or the fastest initial fluid velocity if that is larger; 1 m/s
/// for a scene with neither. Fixed per scene, so every frame of a sequence uses the same scale.
double preview_speed_max(const Scene& scene);

/// Viridis (perceptually uniform, lightness increasing): t in [0, 1], clamped, to sRGB.
std::array<std::uint8_t, 3> speed_color(double t);

/// Renders previews; keeps the OSMesa context, compiled shaders and GL buffers between frames
/// (shader compilation by llvmpipe costs more than a small frame). Not thread-safe: use one
/// renderer per thread.
class PreviewRenderer {
 public:
  /// Throws PreviewError when OSMesa cannot give a GL 3.3 core context.
  PreviewRenderer();
  ~PreviewRenderer();
  PreviewRenderer(const PreviewRenderer&) = delete;
  PreviewRenderer& operator=(const PreviewRenderer&) = delete;

  /// Renders frame as seen by the scene's preview camera: RGB, output.preview width x height.
  /// Throws InputError when the frame's arrays disagree in length or the size is not positive.
  Image render(const Scene& scene, const ParticleFrame& frame, const PreviewOptions& options = {});

  /// render(), then write_png atomically to png_path.
  void write(const Scene& scene, const ParticleFrame& frame, const std::filesystem::path& png_path,
             const PreviewOptions& options = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes an 8-bit RGB/RGBA PNG with libpng (not atomically: see write_preview). Throws IoError.
void write_png(const Image& image, const std::filesystem::path& path);
/// The same PNG file's bytes, in memory; `path` names it in errors. Throws IoError.
std::string encode_png(const Image& image, const std::filesystem::path& path);
/// Reads any PNG with libpng as 8-bit RGB (RGBA when the file has alpha). Throws IoError.
Image read_png(const std::filesystem::path& path);

/// Renders frame with the scene's preview settings and writes png_path atomically. Keeps one
/// PreviewRenderer per thread, so calling it once per frame costs no context or shader setup.
void write_preview(const Scene& scene, const ParticleFrame& frame, const std::filesystem::path& png_path);

#else  // !PBF_PREVIEW_BUILT

[[noreturn]] inline void write_preview(const Scene&, const ParticleFrame&, const std::filesystem::path&) {
  throw PreviewError(preview_unavailable_reason());
}

#endif

}  // namespace pbf
