/// @file renderer.cpp
/// @brief PreviewRenderer: background, outlines, sphere-impostor particles, translucent colliders.
#include <algorithm>

#include "colormap.hpp"
#include "gl_context.hpp"
#include "overlay.hpp"
#include "pbf/io.hpp"
#include "pbf/preview.hpp"
#include "scene_geometry.hpp"
#include "shaders.hpp"

namespace pbf {

namespace {

using preview::GlProgram;

// Colours on a light background: viridis is darkest at rest, where most of the fluid is.
constexpr float kBackgroundTop[3] = {0.94f, 0.95f, 0.97f};
constexpr float kBackgroundBottom[3] = {0.76f, 0.78f, 0.82f};
constexpr float kOutline[4] = {0.22f, 0.23f, 0.28f, 1.0f};
constexpr float kCollider[4] = {0.62f, 0.60f, 0.56f, 0.55f};
constexpr float kWhitewater[4] = {1.0f, 1.0f, 1.0f, 1.0f};
constexpr float kColormapColours[4] = {0.0f, 0.0f, 0.0f, 0.0f};  // alpha 0: the speed colormap
/// Light from the upper left, somewhat towards the viewer (eye space, unit length).
const float kLightEye[3] = {-0.45f, 0.65f, 0.61f};

struct FrameGeometry {
  const float* positions = nullptr;
  const float* velocities = nullptr;  ///< nullptr: every particle at rest
  std::size_t count = 0;
};

FrameGeometry check_frame(const ParticleFrame& frame) {
  if (frame.positions.size() % 3 != 0)
    throw InputError("preview: frame " + std::to_string(frame.frame) + ": " +
                     std::to_string(frame.positions.size()) + " position values is not a multiple of 3");
  if (!frame.velocities.empty() && frame.velocities.size() != frame.positions.size())
    throw InputError("preview: frame " + std::to_string(frame.frame) + ": " +
                     std::to_string(frame.velocities.size() / 3) + " velocities for " +
                     std::to_string(frame.positions.size() / 3) + " particles");
  FrameGeometry g;
  g.positions = frame.positions.data();
  g.velocities = frame.velocities.empty() ? nullptr : frame.velocities.data();
  g.count = frame.positions.size() / 3;
  return g;
}

/// A vertex array with its own buffer, attributes of `components` floats each, interleaved.
struct VertexArray {
  GLuint vao = 0;
  GLuint vbo = 0;

  void create(std::initializer_list<int> components) {
    glGenVertexArrays(1, &vao);
    glGenBuffers(1, &vbo);
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    GLsizei stride = 0;
    for (int c : components) stride += c * static_cast<GLsizei>(sizeof(float));
    GLuint location = 0;
    std::size_t offset = 0;
    for (int c : components) {
      glEnableVertexAttribArray(location);
      glVertexAttribPointer(location, c, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(offset));
      ++location;
      offset += c * sizeof(float);
    }
  }

  void upload(const std::vector<float>& data) const {
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(),
                 GL_STREAM_DRAW);
  }
};

void set_matrices(const GlProgram& program, const CameraMatrices& m) {
  glUniformMatrix4fv(program.uniform("u_view"), 1, GL_FALSE, m.view.data());
  glUniformMatrix4fv(program.uniform("u_projection"), 1, GL_FALSE, m.projection.data());
}

}  // namespace

struct PreviewRenderer::Impl {
  preview::OffscreenContext context;
  GlProgram background, lines, solids, spheres;
  GLuint empty_vao = 0;
  VertexArray outline, colliders;
  GLuint particle_vao = 0;
  GLuint position_vbo = 0, velocity_vbo = 0;

  Impl();
  void draw_background() const;
  void draw_outline(const Scene& scene, double t, const CameraMatrices& m) const;
  void draw_particles(const Scene& scene, const FrameGeometry& g, const CameraMatrices& m) const;
  void draw_spheres(const FrameGeometry& g, const CameraMatrices& m, double radius, double speed_max,
                    const float* flat_colour) const;
  void draw_colliders(const Scene& scene, double t, const CameraMatrices& m) const;
  Image read_image();
};

PreviewRenderer::Impl::Impl() {
  context.make_current(1, 1);  // GL objects need a current context; render() resizes
  background = GlProgram("background", preview::shaders::kBackgroundVertex, preview::shaders::kBackgroundFragment);
  lines = GlProgram("outline", preview::shaders::kLineVertex, preview::shaders::kLineFragment);
  solids = GlProgram("collider", preview::shaders::kSolidVertex, preview::shaders::kSolidFragment);
  spheres = GlProgram("sphere", preview::shaders::kSphereVertex, preview::shaders::kSphereFragment);

  glGenVertexArrays(1, &empty_vao);  // the core profile draws nothing without a bound VAO
  outline.create({3});
  colliders.create({3, 3});

  // Positions and velocities come straight from the frame's separate arrays: two buffers.
  glGenVertexArrays(1, &particle_vao);
  glGenBuffers(1, &position_vbo);
  glGenBuffers(1, &velocity_vbo);
  glBindVertexArray(particle_vao);
  glBindBuffer(GL_ARRAY_BUFFER, position_vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ARRAY_BUFFER, velocity_vbo);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindVertexArray(0);
}

void PreviewRenderer::Impl::draw_background() const {
  glDisable(GL_DEPTH_TEST);
  glUseProgram(background.id());
  glUniform3fv(background.uniform("u_top"), 1, kBackgroundTop);
  glUniform3fv(background.uniform("u_bottom"), 1, kBackgroundBottom);
  glBindVertexArray(empty_vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

void PreviewRenderer::Impl::draw_outline(const Scene& scene, double t, const CameraMatrices& m) const {
  const std::vector<float> vertices = preview::outline_lines(scene, t);
  glEnable(GL_DEPTH_TEST);
  glUseProgram(lines.id());
  set_matrices(lines, m);
  glUniform4fv(lines.uniform("u_colour"), 1, kOutline);
  glBindVertexArray(outline.vao);
  outline.upload(vertices);
  glDrawArrays(GL_LINES, 0, static_cast<GLsizei>(vertices.size() / 3));
}

void PreviewRenderer::Impl::draw_particles(const Scene& scene, const FrameGeometry& g,
                                           const CameraMatrices& m) const {
  draw_spheres(g, m, scene.solver.particle_spacing / 2, preview_speed_max(scene), kColormapColours);
}

// Spheres of `radius` at g's positions, coloured by speed on the colormap or all `flat_colour`
// (its alpha 1).
void PreviewRenderer::Impl::draw_spheres(const FrameGeometry& g, const CameraMatrices& m, double radius,
                                         double speed_max, const float* flat_colour) const {
  if (g.count == 0) return;
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_PROGRAM_POINT_SIZE);
  glUseProgram(spheres.id());
  set_matrices(spheres, m);
  glUniform1f(spheres.uniform("u_radius"), static_cast<float>(radius));
  glUniform1f(spheres.uniform("u_viewport_height"), static_cast<float>(context.height()));
  glUniform1f(spheres.uniform("u_speed_max"), static_cast<float>(speed_max));
  glUniform4fv(spheres.uniform("u_flat_colour"), 1, flat_colour);
  glUniform3fv(spheres.uniform("u_light_eye"), 1, kLightEye);
  float stops[preview::kColormapStops * 3];
  for (int i = 0; i < preview::kColormapStops * 3; ++i) stops[i] = preview::kViridis[i / 3][i % 3] / 255.0f;
  glUniform3fv(spheres.uniform("u_colormap"), preview::kColormapStops, stops);

  glBindVertexArray(particle_vao);
  const auto bytes = static_cast<GLsizeiptr>(g.count * 3 * sizeof(float));
  glBindBuffer(GL_ARRAY_BUFFER, position_vbo);
  glBufferData(GL_ARRAY_BUFFER, bytes, g.positions, GL_STREAM_DRAW);
  if (g.velocities) {
    glBindBuffer(GL_ARRAY_BUFFER, velocity_vbo);
    glBufferData(GL_ARRAY_BUFFER, bytes, g.velocities, GL_STREAM_DRAW);
    glEnableVertexAttribArray(1);
  } else {
    glDisableVertexAttribArray(1);  // a disabled attribute reads the constant below
    glVertexAttrib3f(1, 0, 0, 0);
  }
  glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(g.count));
}

void PreviewRenderer::Impl::draw_colliders(const Scene& scene, double t, const CameraMatrices& m) const {
  const std::vector<float> vertices = preview::collider_triangles(scene, t);
  if (vertices.empty()) return;
  // Translucent so fluid behind or inside a collider stays visible. Culling back faces leaves
  // one layer per box or ball (convex) and no sorting is needed; a concave mesh may show two
  // layers where it folds, blended in drawing order.
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glEnable(GL_CULL_FACE);
  glUseProgram(solids.id());
  set_matrices(solids, m);
  glUniform4fv(solids.uniform("u_colour"), 1, kCollider);
  glUniform3fv(solids.uniform("u_light_eye"), 1, kLightEye);
  glBindVertexArray(colliders.vao);
  colliders.upload(vertices);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices.size() / 6));
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
}

Image PreviewRenderer::Impl::read_image() {
  const std::vector<std::uint8_t>& rgba = context.finish();
  Image image;
  image.width = context.width();
  image.height = context.height();
  image.channels = 3;
  image.pixels.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  for (std::size_t i = 0, n = image.pixels.size() / 3; i < n; ++i)
    std::copy_n(&rgba[i * 4], 3, &image.pixels[i * 3]);
  return image;
}

PreviewRenderer::PreviewRenderer() : impl_(std::make_unique<Impl>()) {}
PreviewRenderer::~PreviewRenderer() = default;

Image PreviewRenderer::render(const Scene& scene, const ParticleFrame& frame, const PreviewOptions& options) {
  const auto& size = scene.output.preview;
  if (size.width <= 0 || size.height <= 0)
    throw InputError("output.preview: width and height must be positive, got " + std::to_string(size.width) +
                     "x" + std::to_string(size.height));
  const FrameGeometry geometry = check_frame(frame);
  const CameraMatrices matrices = preview_camera_matrices(scene);

  impl_->context.make_current(size.width, size.height);
  glViewport(0, 0, size.width, size.height);
  glClear(GL_DEPTH_BUFFER_BIT);
  impl_->draw_background();
  impl_->draw_outline(scene, frame.time, matrices);
  impl_->draw_particles(scene, geometry, matrices);
  // Whitewater: white spheres of a quarter spacing, hidden inside the fluid by depth like bubbles.
  FrameGeometry white;
  white.positions = frame.whitewater.positions.data();
  white.count = frame.whitewater.positions.size() / 3;
  impl_->draw_spheres(white, matrices, scene.solver.particle_spacing / 4, 1, kWhitewater);
  impl_->draw_colliders(scene, frame.time, matrices);

  Image image = impl_->read_image();
  if (options.overlay) preview::draw_overlay(image, frame.frame, frame.time, preview_speed_max(scene));
  return image;
}

void PreviewRenderer::write(const Scene& scene, const ParticleFrame& frame, const std::filesystem::path& png_path,
                            const PreviewOptions& options) {
  const Image image = render(scene, frame, options);
  // Encoded in memory, written (and its failures reported) by the one atomic writer.
  write_text_atomically(png_path, encode_png(image, png_path));
}

}  // namespace pbf
