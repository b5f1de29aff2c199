/// @file test_preview.cpp
/// @brief Preview renderer: PNG format, what lands where in a known scene, depth, sprite size,
/// colormap, camera framing, determinism, and `pbf preview` against inline rendering.
///
/// Scenes are built in code with a camera from the front (on the +z side, looking at the domain
/// centre), so world x maps to image columns and the domain's middle lands on the middle column.
/// Expected pixels come from independent answers: an empty render of the same scene (what the
/// background and outline look like), the pinhole projection of a sphere, viridis' hues.
#include <catch2/catch.hpp>

#include <png.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "pbf/io.hpp"
#include "pbf/preview.hpp"
#include "pbf/scene.hpp"
#include "support/failing_writes.hpp"
#include "support/files.hpp"
#include "support/particles.hpp"
#include "support/run_pbf.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace pbf;
using namespace pbf::test;

namespace {

/// The seed's dam-break domain, a small image, no fluid yet.
Scene box_scene(int width = 320, int height = 180) {
  Scene scene;
  scene.name = "block";
  scene.domain.box = {{0, 0, 0}, {1.6, 0.8, 0.6}};
  scene.solver.particle_spacing = 0.02;
  scene.output.preview.width = width;
  scene.output.preview.height = height;
  FluidVolume column;  // a valid scene needs fluid; the frames rendered say where it is
  column.box = {{0, 0, 0}, {0.4, 0.6, 0.6}};
  scene.fluid.push_back(column);
  return scene;
}

/// Looking along -z at the domain centre from 2.5 m in front of the domain's front face.
Camera front_camera(const Scene& scene) {
  const Box& b = scene.domain.box;
  const Vec3 centre{(b.min[0] + b.max[0]) / 2, (b.min[1] + b.max[1]) / 2, (b.min[2] + b.max[2]) / 2};
  return Camera{{centre[0], centre[1], b.max[2] + 2.5}, centre, 40};
}

/// Particles on the lattice of `spacing` filling box (cell centres), all moving with velocity.
ParticleFrame lattice_block(const Box& box, double spacing, const Vec3& velocity = {0, 0, 0}) {
  ParticleFrame frame;
  int n[3];
  for (int c = 0; c < 3; ++c) n[c] = static_cast<int>(std::floor((box.max[c] - box.min[c]) / spacing + 1e-9));
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        add_particle(frame,
                     {box.min[0] + (i + 0.5) * spacing, box.min[1] + (j + 0.5) * spacing,
                      box.min[2] + (k + 0.5) * spacing},
                     velocity);
  return frame;
}

/// Normalised device coordinates of world point p through the matrices (column-major).
std::array<double, 3> to_ndc(const CameraMatrices& m, const Vec3& p) {
  const double world[4] = {p[0], p[1], p[2], 1};
  double eye[4] = {0, 0, 0, 0}, clip[4] = {0, 0, 0, 0};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) eye[r] += m.view[c * 4 + r] * world[c];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) clip[r] += m.projection[c * 4 + r] * eye[c];
  return {clip[0] / clip[3], clip[1] / clip[3], clip[2] / clip[3]};
}

/// The pixel (column, row from the top) where the scene's preview camera sees world point p.
std::pair<int, int> to_pixel(const Scene& scene, const Vec3& p) {
  const auto ndc = to_ndc(preview_camera_matrices(scene), p);
  const auto& size = scene.output.preview;
  return {static_cast<int>((ndc[0] * 0.5 + 0.5) * size.width), static_cast<int>((0.5 - ndc[1] * 0.5) * size.height)};
}

bool same_pixel(const Image& a, const Image& b, int x, int y) {
  return std::equal(a.pixel(x, y), a.pixel(x, y) + a.channels, b.pixel(x, y));
}

int count_differences(const Image& a, const Image& b, int x0, int x1, int y0, int y1) {
  int count = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) count += !same_pixel(a, b, x, y);
  return count;
}

/// Viridis' low end is purple (blue over green), its high end yellow (green over blue).
bool looks_slow(const std::uint8_t* rgb) { return rgb[2] > rgb[1] + 20; }
bool looks_fast(const std::uint8_t* rgb) { return rgb[1] > rgb[2] + 40; }

std::string describe(const std::uint8_t* rgb) {
  return "rgb(" + std::to_string(rgb[0]) + ", " + std::to_string(rgb[1]) + ", " + std::to_string(rgb[2]) + ")";
}

/// PNG header fields as libpng's low-level reader sees them (independent of read_png).
struct PngHeader {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0, channels = 0;
};

bool read_png_header(const fs::path& path, PngHeader& header) {
  FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return false;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  bool ok = false;
  if (info && !setjmp(png_jmpbuf(png))) {
    png_init_io(png, file);
    png_read_info(png, info);
    header.width = png_get_image_width(png, info);
    header.height = png_get_image_height(png, info);
    header.bit_depth = png_get_bit_depth(png, info);
    header.color_type = png_get_color_type(png, info);
    header.channels = png_get_channels(png, info);
    ok = true;
  }
  png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
  std::fclose(file);
  return ok;
}

/// Three frames of a block falling and sliding right, as a run would write them.
std::vector<ParticleFrame> falling_block_frames(const Scene& scene) {
  std::vector<ParticleFrame> frames;
  for (int f = 0; f < 3; ++f) {
    const double t = f / scene.output.fps;
    const Box block{{0.05 + 0.2 * f, 0.3 - 0.1 * f, 0.1}, {0.45 + 0.2 * f, 0.7 - 0.1 * f, 0.5}};
    ParticleFrame frame = lattice_block(block, 0.04, {1.0 * f, -0.8 * f, 0});
    frame.frame = f;
    frame.time = t;
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace

TEST_CASE("write_preview writes an 8-bit RGB PNG of the configured size atomically", "[preview][png]") {
  const fs::path dir = fresh_dir("preview-png");
  Scene scene = box_scene(200, 120);
  const ParticleFrame frame = lattice_block({{0.1, 0.0, 0.1}, {0.5, 0.4, 0.5}}, 0.04);
  const fs::path path = dir / "preview" / frame_file_name(scene.name, 7, "png");

  write_preview(scene, frame, path);

  PngHeader header;
  REQUIRE(read_png_header(path, header));
  CHECK(header.width == 200);
  CHECK(header.height == 120);
  CHECK(header.bit_depth == 8);
  CHECK(header.color_type == PNG_COLOR_TYPE_RGB);
  CHECK(header.channels == 3);
  // Nothing but the final file is left behind in the folder.
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(path.parent_path())) entries += !entry.path().empty();
  CHECK(entries == 1);

  SECTION("the file holds exactly the rendered pixels") {
    PreviewRenderer renderer;
    const Image rendered = renderer.render(scene, frame);
    const Image decoded = read_png(path);
    CHECK(decoded.width == rendered.width);
    CHECK(decoded.height == rendered.height);
    CHECK(decoded.channels == 3);
    CHECK(decoded.pixels == rendered.pixels);
  }
}

TEST_CASE("a preview write that fails part-way keeps the previous PNG intact", "[preview][png][atomic]") {
  const fs::path dir = fresh_dir("preview-png_fail");
  const Scene scene = box_scene(200, 120);
  const fs::path path = dir / frame_file_name(scene.name, 3, "png");
  write_preview(scene, lattice_block({{0.1, 0.0, 0.1}, {0.5, 0.4, 0.5}}, 0.04), path);
  pbf::test::check_failed_write_keeps_previous(
      path, [&] { write_preview(scene, lattice_block({{0.6, 0.0, 0.1}, {1.2, 0.6, 0.5}}, 0.04), path); });
  CHECK(read_png(path).width == 200);
}

TEST_CASE("write_png and read_png round-trip RGB and RGBA pixels", "[preview][png]") {
  const fs::path dir = fresh_dir("preview-roundtrip");
  for (int channels : {3, 4}) {
    Image image;
    image.width = 17;
    image.height = 5;
    image.channels = channels;
    for (int i = 0; i < image.width * image.height * channels; ++i)
      image.pixels.push_back(static_cast<std::uint8_t>((i * 37) % 256));
    const fs::path path = dir / ("image" + std::to_string(channels) + ".png");
    write_png(image, path);
    const Image back = read_png(path);
    CHECK(back.width == 17);
    CHECK(back.height == 5);
    CHECK(back.channels == channels);
    CHECK(back.pixels == image.pixels);
  }
  CHECK_THROWS_AS(read_png(dir / "missing.png"), IoError);
}

TEST_CASE("A block of fluid in the left half shows in the left half only", "[preview][scene]") {
  Scene scene = box_scene();
  scene.output.preview.camera = front_camera(scene);
  const ParticleFrame block = lattice_block({{0.0, 0.0, 0.0}, {0.7, 0.5, 0.6}}, 0.02);
  PreviewRenderer renderer;
  const PreviewOptions plain{false};
  const Image image = renderer.render(scene, block, plain);
  const Image empty = renderer.render(scene, ParticleFrame{}, plain);
  const int w = image.width, h = image.height;

  // Right half: exactly the empty scene (background and domain outline).
  CHECK(count_differences(image, empty, w / 2, w, 0, h) == 0);
  // Left half: the block covers at least its front face's projection...
  const auto [x0, y0] = to_pixel(scene, {0.0, 0.5, 0.6});
  const auto [x1, y1] = to_pixel(scene, {0.7, 0.0, 0.6});
  const int front_face = (x1 - x0) * (y1 - y0);
  CHECK(front_face > 2000);
  // (a lattice seen head-on lets the odd line of sight through between its columns)
  CHECK(count_differences(image, empty, x0, x1, y0, y1) > 0.98 * front_face);
  CHECK(count_differences(image, empty, 0, w / 2, 0, h) >= 0.98 * front_face);
  // ...in the colour of fluid at rest, here at the middle of the block's front face.
  const auto [x, y] = to_pixel(scene, {0.35, 0.25, 0.6});
  REQUIRE(x > 0);
  REQUIRE(x < w / 2);
  INFO("pixel at the block's centre " << describe(image.pixel(x, y)));
  CHECK(looks_slow(image.pixel(x, y)));
}

TEST_CASE("Whitewater shows as white points of a quarter spacing, hidden inside the fluid", "[preview][whitewater]") {
  Scene scene = box_scene(1280, 720);
  scene.output.preview.camera = front_camera(scene);
  PreviewRenderer renderer;
  const PreviewOptions plain{false};
  // A foam particle in the open, right of the domain's middle, and a bubble deep inside a block.
  ParticleFrame frame = lattice_block({{0.0, 0.0, 0.0}, {0.7, 0.5, 0.6}}, 0.02);
  const Image without = renderer.render(scene, frame, plain);
  const Vec3 open{1.2, 0.4, 0.3}, inside{0.35, 0.25, 0.3};
  for (const Vec3& x : {open, inside}) {
    for (int a = 0; a < 3; ++a) frame.whitewater.positions.push_back(static_cast<float>(x[a]));
    for (int a = 0; a < 3; ++a) frame.whitewater.velocities.push_back(0.0f);
    frame.whitewater.types.push_back(WhitewaterFrame::kFoam);
    frame.whitewater.ages.push_back(0.5f);
    frame.whitewater.ids.push_back(static_cast<std::uint32_t>(frame.whitewater.ids.size()));
  }
  const Image image = renderer.render(scene, frame, plain);
  // White, lit: the brightest pixel of its disc is grey (no hue) and light.
  const auto [x, y] = to_pixel(scene, open);
  const std::uint8_t* rgb = image.pixel(x, y);
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx)
      if (!same_pixel(image, without, x + dx, y + dy) && image.pixel(x + dx, y + dy)[0] > rgb[0])
        rgb = image.pixel(x + dx, y + dy);
  INFO("the foam particle's brightest pixel " << describe(rgb));
  CHECK(std::min({rgb[0], rgb[1], rgb[2]}) > 180);
  CHECK(std::max({rgb[0], rgb[1], rgb[2]}) - std::min({rgb[0], rgb[1], rgb[2]}) < 12);
  // Its disc: the projection of a sphere of radius spacing / 4 (0.005 m), not a fluid particle's
  // (spacing / 2), which covers four times the area.
  const int w = image.width, h = image.height;
  const int changed = count_differences(image, without, w / 2, w, 0, h);
  const CameraMatrices m = preview_camera_matrices(scene);
  const double radius_pixels =
      (to_ndc(m, {open[0] + 0.005, open[1], open[2]})[0] - to_ndc(m, open)[0]) * 0.5 * w;
  INFO(changed << " pixels changed; the disc's radius is " << radius_pixels << " pixels");
  REQUIRE(radius_pixels > 1.5);
  CHECK(changed > 0.5 * 3.14159 * radius_pixels * radius_pixels);
  CHECK(changed < 3.14159 * (radius_pixels + 1) * (radius_pixels + 1));
  // The bubble inside the block is hidden by the fluid in front of it.
  CHECK(count_differences(image, without, 0, w / 2, 0, h) == 0);
}

TEST_CASE("A particle in front hides the one behind it whatever the drawing order", "[preview][depth]") {
  Scene scene = box_scene();
  scene.solver.particle_spacing = 0.1;
  scene.output.preview.camera = front_camera(scene);
  const Vec3 near{0.8, 0.4, 0.35}, far{0.8, 0.4, 0.15};  // both on the line of sight
  const Vec3 still{0, 0, 0}, fast{5, 0, 0};
  const int cx = scene.output.preview.width / 2, cy = scene.output.preview.height / 2;
  PreviewRenderer renderer;
  const PreviewOptions plain{false};

  ParticleFrame far_only;
  add_particle(far_only, far, fast);
  const Image behind = renderer.render(scene, far_only, plain);
  INFO("far particle alone " << describe(behind.pixel(cx, cy)));
  REQUIRE(looks_fast(behind.pixel(cx, cy)));

  ParticleFrame near_first, near_last;
  add_particle(near_first, near, still);
  add_particle(near_first, far, fast);
  add_particle(near_last, far, fast);
  add_particle(near_last, near, still);
  const Image a = renderer.render(scene, near_first, plain);
  const Image b = renderer.render(scene, near_last, plain);
  INFO("both, near drawn first " << describe(a.pixel(cx, cy)));
  CHECK(looks_slow(a.pixel(cx, cy)));
  CHECK(a.pixels == b.pixels);
}

TEST_CASE("Intersecting spheres cut each other along their surfaces (per-fragment depth)", "[preview][depth]") {
  // Two spheres of radius 0.1 whose centres are 0.12 apart along x at the same depth: flat
  // sprites would overlap by draw order; with sphere depth the seam lies halfway between them.
  Scene scene = box_scene(640, 360);
  scene.solver.particle_spacing = 0.2;
  scene.output.preview.camera = front_camera(scene);
  PreviewRenderer renderer;
  const PreviewOptions plain{false};
  ParticleFrame ab, ba;
  add_particle(ab, {0.74, 0.4, 0.3}, {0, 0, 0});
  add_particle(ab, {0.86, 0.4, 0.3}, {5, 0, 0});
  add_particle(ba, {0.86, 0.4, 0.3}, {5, 0, 0});
  add_particle(ba, {0.74, 0.4, 0.3}, {0, 0, 0});
  const Image first = renderer.render(scene, ab, plain);
  const Image second = renderer.render(scene, ba, plain);
  const int cy = scene.output.preview.height / 2;
  const int cx = scene.output.preview.width / 2;
  const int offset = 4;  // pixels either side of the seam
  CHECK(looks_slow(first.pixel(cx - offset, cy)));
  CHECK(looks_fast(first.pixel(cx + offset, cy)));
  CHECK(looks_slow(second.pixel(cx - offset, cy)));
  CHECK(looks_fast(second.pixel(cx + offset, cy)));
}

TEST_CASE("A particle's disc has the area of the sphere's perspective projection", "[preview][size]") {
  Scene scene = box_scene(640, 360);
  scene.solver.particle_spacing = 0.2;  // radius 0.1
  const Camera camera = front_camera(scene);
  scene.output.preview.camera = camera;
  PreviewRenderer renderer;
  const PreviewOptions plain{false};
  for (double z : {0.1, 0.5}) {
    ParticleFrame one;
    add_particle(one, {0.8, 0.4, z}, {0, 0, 0});
    const Image image = renderer.render(scene, one, plain);
    const Image empty = renderer.render(scene, ParticleFrame{}, plain);
    const int covered = count_differences(image, empty, 0, image.width, 0, image.height);
    // Pinhole camera: radius in pixels = r / distance * (H / 2) / tan(fov / 2).
    const double distance = camera.position[2] - z;
    const double pixels = 0.1 / distance * (image.height / 2.0) / std::tan(camera.fov * M_PI / 360);
    INFO("distance " << distance << ": " << covered << " pixels, expected about " << M_PI * pixels * pixels);
    CHECK(covered == Approx(M_PI * pixels * pixels).epsilon(0.12));
  }
}

TEST_CASE("The speed colormap tells still fluid from fast fluid", "[preview][colormap]") {
  SECTION("viridis end points and increasing lightness") {
    CHECK(speed_color(0) == std::array<std::uint8_t, 3>{0x44, 0x01, 0x54});
    CHECK(speed_color(1) == std::array<std::uint8_t, 3>{0xfd, 0xe7, 0x25});
    CHECK(speed_color(-1) == speed_color(0));
    CHECK(speed_color(7) == speed_color(1));
    double previous = -1;
    for (int i = 0; i <= 100; ++i) {
      const auto c = speed_color(i / 100.0);
      const double luma = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
      CHECK(luma > previous);
      previous = luma;
    }
  }
  SECTION("rendered: a still block and a fast one get different colours") {
    Scene scene = box_scene();
    scene.output.preview.camera = front_camera(scene);
    const Box block{{0.5, 0.2, 0.1}, {1.1, 0.6, 0.5}};
    PreviewRenderer renderer;
    const PreviewOptions plain{false};
    const Image still = renderer.render(scene, lattice_block(block, 0.02), plain);
    const Image fast = renderer.render(scene, lattice_block(block, 0.02, {0, -preview_speed_max(scene), 0}), plain);
    const int cx = scene.output.preview.width / 2, cy = scene.output.preview.height / 2;
    INFO("still " << describe(still.pixel(cx, cy)) << ", fast " << describe(fast.pixel(cx, cy)));
    CHECK(looks_slow(still.pixel(cx, cy)));
    CHECK(looks_fast(fast.pixel(cx, cy)));
  }
}

TEST_CASE("The colormap's top speed is fixed per scene: free fall over the domain height", "[preview][colormap]") {
  Scene scene = box_scene();
  CHECK(preview_speed_max(scene) == Approx(std::sqrt(2 * 9.81 * 0.8)));
  scene.solver.gravity = {-2, 0, 0};  // "down" along x: height is the x extent
  CHECK(preview_speed_max(scene) == Approx(std::sqrt(2 * 2 * 1.6)));
  scene.solver.gravity = {0, 0, 0};
  CHECK(preview_speed_max(scene) == Approx(1.0));
  FluidVolume thrown;
  thrown.velocity = {3, 4, 0};
  scene.fluid.push_back(thrown);
  CHECK(preview_speed_max(scene) == Approx(5.0));
}

TEST_CASE("The automatic camera frames the whole domain and a scene camera is used as given", "[preview][camera]") {
  for (auto size : {std::pair{1280, 720}, std::pair{360, 640}}) {
    Scene scene = box_scene(size.first, size.second);
    const CameraMatrices m = preview_camera_matrices(scene);
    const Box& b = scene.domain.box;
    double largest = 0;
    for (int i = 0; i < 8; ++i) {
      const auto ndc = to_ndc(m, {i & 1 ? b.max[0] : b.min[0], i & 2 ? b.max[1] : b.min[1], i & 4 ? b.max[2] : b.min[2]});
      for (int axis = 0; axis < 3; ++axis) CHECK(std::abs(ndc[axis]) < 1.0);
      largest = std::max({largest, std::abs(ndc[0]), std::abs(ndc[1])});
    }
    INFO(size.first << "x" << size.second);
    CHECK(largest > 0.85);  // framed tightly, not lost in the middle
  }
  Scene scene = box_scene();
  const Camera chosen{{3, 2, 4}, {0.5, 0.2, 0.3}, 30};
  scene.output.preview.camera = chosen;
  const Camera used = preview_camera(scene);
  CHECK(used.position == chosen.position);
  CHECK(used.look_at == chosen.look_at);
  CHECK(used.fov == chosen.fov);
  scene.output.preview.camera = Camera{{1, 1, 1}, {1, 1, 1}, 40};
  CHECK_THROWS_AS(preview_camera_matrices(scene), InputError);
}

TEST_CASE("The domain outline follows the animated wall", "[preview][scene]") {
  Scene scene = box_scene();
  scene.output.preview.camera = front_camera(scene);
  scene.domain.animation = WallAnimation{WallAnimation::Type::Sine, WallAnimation::Wall::MaxX, 0.4, 2.0};
  PreviewRenderer renderer;
  const PreviewOptions plain{false};
  ParticleFrame at_rest, half_period, full_period;
  half_period.time = 1.0;  // wall fully in
  full_period.time = 2.0;  // wall back out
  const Image start = renderer.render(scene, at_rest, plain);
  const Image moved = renderer.render(scene, half_period, plain);
  const Image back = renderer.render(scene, full_period, plain);
  const int w = start.width, h = start.height;
  CHECK(count_differences(start, moved, w / 2, w, 0, h) > 0);  // the max_x wall is on the right
  CHECK(count_differences(start, moved, 0, w / 4, 0, h) == 0);
  CHECK(count_differences(start, back, 0, w, 0, h) == 0);
}

TEST_CASE("Colliders are drawn where they are", "[preview][scene]") {
  Scene scene = box_scene();
  scene.output.preview.camera = front_camera(scene);
  PreviewRenderer renderer;
  const PreviewOptions plain{false};
  const Image without = renderer.render(scene, ParticleFrame{}, plain);
  Collider box;
  box.box = {{1.1, 0.0, 0.2}, {1.3, 0.3, 0.4}};  // right of centre, low
  Collider ball;
  ball.shape = Collider::Shape::Sphere;
  ball.sphere = {{0.4, 0.4, 0.3}, 0.1};  // left of centre, middle height
  scene.colliders = {box, ball};
  const Image with = renderer.render(scene, ParticleFrame{}, plain);
  const int w = with.width, h = with.height;
  const auto [sx, sy] = to_pixel(scene, ball.sphere.center);
  CHECK_FALSE(same_pixel(with, without, sx, sy));
  const auto [bx0, by0] = to_pixel(scene, {1.1, 0.3, 0.4});  // the box's front face
  const auto [bx1, by1] = to_pixel(scene, {1.3, 0.0, 0.4});
  CHECK(count_differences(with, without, bx0 + 1, bx1 - 1, by0 + 1, by1 - 1) == (bx1 - bx0 - 2) * (by1 - by0 - 2));
  CHECK(count_differences(with, without, 0, w, 0, h / 4) == 0);  // nothing above them
  CHECK(count_differences(with, without, w / 2 - 5, w / 2 + 5, 0, h) == 0);  // nor between them
}

TEST_CASE("Emitters and sinks are outlined where they are, and nowhere else", "[preview][scene]") {
  Scene scene = box_scene();
  scene.output.preview.camera = front_camera(scene);
  PreviewRenderer renderer;
  const PreviewOptions plain{false};
  const Image without = renderer.render(scene, ParticleFrame{}, plain);
  Sink drain;
  drain.box = {{1.1, -0.5, 0.2}, {1.3, 0.3, 0.4}};  // right of centre, low, reaching through the floor
  Emitter nozzle;
  nozzle.shape = Emitter::Shape::Disc;
  nozzle.sphere = {{0.4, 0.4, 0.3}, 0.1};  // left of centre, facing the camera: a circle
  nozzle.normal = {0, 0, 1};
  scene.sinks = {drain};
  scene.emitters = {nozzle};
  const Image with = renderer.render(scene, ParticleFrame{}, plain);
  const int w = with.width, h = with.height;
  // The drain's projection (cut at the floor, y = 0): the pixel box of its 8 corners.
  int bx0 = w, by0 = h, bx1 = 0, by1 = 0;
  for (double x : {1.1, 1.3})
    for (double y : {0.0, 0.3})
      for (double z : {0.2, 0.4}) {
        const auto [px, py] = to_pixel(scene, {x, y, z});
        bx0 = std::min(bx0, px), bx1 = std::max(bx1, px), by0 = std::min(by0, py), by1 = std::max(by1, py);
      }
  const auto [cx, cy] = to_pixel(scene, nozzle.sphere.center);
  const auto [rx, ry] = to_pixel(scene, {0.5, 0.4, 0.3});  // the rim's right end
  const int r = rx - cx;
  REQUIRE(r > 3);
  const int in_drain = count_differences(with, without, bx0 - 1, bx1 + 2, by0 - 1, by1 + 2);
  const int in_nozzle = count_differences(with, without, cx - r - 2, cx + r + 3, cy - r - 2, cy + r + 3);
  CHECK(in_drain > 2 * (bx1 - bx0));  // its edges
  CHECK(in_nozzle > 4 * r);           // its rim
  CHECK(same_pixel(with, without, cx, cy));  // an outline: the disc's centre is not drawn
  CHECK(count_differences(with, without, 0, w, 0, h) == in_drain + in_nozzle);  // nothing elsewhere
}

TEST_CASE("The overlay labels the frame and the speed scale at the top only", "[preview][overlay]") {
  Scene scene = box_scene(640, 360);
  PreviewRenderer renderer;
  ParticleFrame frame = lattice_block({{0.0, 0.0, 0.0}, {0.6, 0.5, 0.6}}, 0.04);
  frame.frame = 12;
  frame.time = 0.4;
  const Image with = renderer.render(scene, frame, PreviewOptions{true});
  const Image without = renderer.render(scene, frame, PreviewOptions{false});
  const int w = with.width, h = with.height;
  CHECK(count_differences(with, without, 0, w / 3, 0, h / 10) > 50);      // "frame 12  t 0.40 s"
  CHECK(count_differences(with, without, w * 2 / 3, w, 0, h / 10) > 500);  // colour bar
  CHECK(count_differences(with, without, 0, w, h / 10, h) == 0);
}

TEST_CASE("Rendering is deterministic", "[preview]") {
  Scene scene = box_scene();
  const ParticleFrame frame = lattice_block({{0.0, 0.0, 0.0}, {0.6, 0.6, 0.6}}, 0.02, {0.5, 0.1, 0});
  PreviewRenderer first;
  const Image a = first.render(scene, frame);
  const Image b = first.render(scene, frame);
  PreviewRenderer second;
  const Image c = second.render(scene, frame);
  CHECK(a.pixels == b.pixels);
  CHECK(a.pixels == c.pixels);
}

TEST_CASE("One renderer renders scenes of different sizes", "[preview]") {
  PreviewRenderer renderer;
  const ParticleFrame frame = lattice_block({{0.0, 0.0, 0.0}, {0.6, 0.6, 0.6}}, 0.04);
  const Image small = renderer.render(box_scene(64, 36), frame);
  const Image large = renderer.render(box_scene(400, 300), frame);
  CHECK(small.width == 64);
  CHECK(small.height == 36);
  CHECK(small.pixels.size() == 64u * 36u * 3u);
  CHECK(large.width == 400);
  CHECK(large.height == 300);
  CHECK(large.pixels.size() == 400u * 300u * 3u);
}

TEST_CASE("A malformed frame or image size is refused with InputError", "[preview]") {
  PreviewRenderer renderer;
  ParticleFrame frame;
  frame.positions = {0.1f, 0.2f, 0.3f, 0.4f};
  CHECK_THROWS_AS(renderer.render(box_scene(), frame), InputError);
  frame.positions = {0.1f, 0.2f, 0.3f};
  frame.velocities = {0, 0, 0, 0, 0, 0};
  CHECK_THROWS_AS(renderer.render(box_scene(), frame), InputError);
  frame.velocities.clear();  // no velocities: drawn at rest
  CHECK_NOTHROW(renderer.render(box_scene(), frame));
  CHECK_THROWS_AS(renderer.render(box_scene(0, 10), frame), InputError);
}

// ---- The pbf binary (needs apps/main.cpp to register `preview`; the last case needs `run`) ----

TEST_CASE("pbf preview on a folder equals inline previews of the same frames, whitewater included", "[preview][binary]") {
  const fs::path dir = fresh_dir("preview-folder");
  Scene scene = box_scene(256, 144);
  scene.name = "falling";
  // Everything the preview reads from the scene goes through scene.yaml: camera, walls, colliders.
  scene.output.preview.camera = Camera{{2.6, 1.3, 2.1}, {0.8, 0.3, 0.3}, 35};
  scene.domain.animation = WallAnimation{WallAnimation::Type::Sine, WallAnimation::Wall::MaxX, 0.3, 0.2};
  Collider ball;
  ball.shape = Collider::Shape::Sphere;
  ball.sphere = {{1.2, 0.15, 0.3}, 0.12};
  scene.colliders.push_back(ball);
  scene.whitewater.enabled = true;  // read from whitewater/<name>.<FFFF>.ply beside the particles
  write_text_atomically(dir / "scene.yaml", to_yaml(scene));
  std::vector<ParticleFrame> frames = falling_block_frames(scene);
  for (ParticleFrame& f : frames) {
    write_vtu(f, dir / "particles" / frame_file_name(scene.name, f.frame, "vtu"));
    WhitewaterFrame& w = f.whitewater;  // spray above the block, more each frame
    for (int k = 0; k <= 3 * f.frame; ++k) {
      for (float c : {0.9f + 0.05f * k, 0.6f, 0.3f}) w.positions.push_back(c);
      for (int a = 0; a < 3; ++a) w.velocities.push_back(0.0f);
      w.types.push_back(WhitewaterFrame::kSpray);
      w.ages.push_back(0.1f * k);
      w.ids.push_back(static_cast<std::uint32_t>(k));
    }
    w.frame = f.frame;
    w.time = f.time;
    write_whitewater_ply(w, dir / "whitewater" / frame_file_name(scene.name, f.frame, "ply"));
  }

  const CommandResult r = run_pbf("preview " + shell_arg(dir));
  INFO(r.output);
  REQUIRE(r.status == 0);

  PreviewRenderer renderer;
  for (const ParticleFrame& f : frames) {
    const Image inline_image = renderer.render(scene, f);
    const Image from_folder = read_png(dir / "preview" / frame_file_name(scene.name, f.frame, "png"));
    INFO("frame " << f.frame);
    CHECK(from_folder.width == inline_image.width);
    CHECK(from_folder.height == inline_image.height);
    CHECK(from_folder.pixels == inline_image.pixels);
  }
}

TEST_CASE("pbf preview --frames renders that range and a broken frame fails alone", "[preview][binary]") {
  const fs::path dir = fresh_dir("preview-range");
  Scene scene = box_scene(128, 72);
  scene.name = "falling";
  write_text_atomically(dir / "scene.yaml", to_yaml(scene));
  for (const ParticleFrame& f : falling_block_frames(scene))
    write_vtu(f, dir / "particles" / frame_file_name(scene.name, f.frame, "vtu"));
  const fs::path preview_dir = dir / "preview";
  const std::string folder = shell_arg(dir);

  SECTION("only the frames asked for") {
    const CommandResult r = run_pbf("preview " + folder + " --frames 1:2");
    REQUIRE(r.status == 0);
    CHECK_FALSE(fs::exists(preview_dir / frame_file_name(scene.name, 0, "png")));
    CHECK(fs::exists(preview_dir / frame_file_name(scene.name, 1, "png")));
    CHECK(fs::exists(preview_dir / frame_file_name(scene.name, 2, "png")));
    const std::string& progress = r.output;
    CHECK(progress.find("frame 1") != std::string::npos);
    CHECK(progress.find("frame 2") != std::string::npos);
  }
  SECTION("a corrupt frame fails alone, exit status 1") {
    std::ofstream(dir / "particles" / frame_file_name(scene.name, 1, "vtu"), std::ios::trunc) << "not a vtu";
    const CommandResult r = run_pbf("preview " + folder + " --quiet");
    CHECK(r.status == 1);
    const std::string& message = r.output;
    INFO(message);
    CHECK(message.find(frame_file_name(scene.name, 1, "vtu")) != std::string::npos);
    CHECK(fs::exists(preview_dir / frame_file_name(scene.name, 0, "png")));
    CHECK_FALSE(fs::exists(preview_dir / frame_file_name(scene.name, 1, "png")));
    CHECK(fs::exists(preview_dir / frame_file_name(scene.name, 2, "png")));
  }
  SECTION("bad input exits 2") {
    CHECK(run_pbf("preview " + shell_arg(dir / "missing")).status == 2);
    CHECK(run_pbf("preview " + folder + " --frames 2:1").status == 2);
    CHECK(run_pbf("preview " + folder + " --frames 7:9").status == 2);  // no such frames
  }
}

TEST_CASE("pbf preview --help explains the command", "[preview][binary]") {
  const CommandResult r = run_pbf("preview --help");
  REQUIRE(r.status == 0);
  const std::string& help = r.output;
  CHECK(help.find("--frames") != std::string::npos);
  CHECK(help.find("DIR") != std::string::npos);
}

TEST_CASE("pbf run's inline previews equal pbf preview of the frames it wrote", "[preview][binary][run]") {
  const fs::path dir = fresh_dir("preview-run");
  const fs::path scene_file = dir / "tiny.yaml";
  std::ofstream(scene_file) << "name: tiny\n"
                               "output: { fps: 30, frames: 2, preview: { enabled: true, width: 160, height: 90 } }\n"
                               "solver: { particle_spacing: 0.05 }\n"
                               "domain: { min: [0, 0, 0], max: [0.8, 0.4, 0.3] }\n"
                               "fluid:\n"
                               "  - box: { min: [0, 0, 0], max: [0.3, 0.3, 0.3] }\n";
  const fs::path out = dir / "out";
  const CommandResult run = run_pbf("run " + shell_arg(scene_file) + " -o " + shell_arg(out) + " --quiet");
  INFO(run.output);
  REQUIRE(run.status == 0);
  std::vector<Image> inline_images;
  for (int f = 0; f <= 2; ++f) inline_images.push_back(read_png(out / "preview" / frame_file_name("tiny", f, "png")));

  fs::remove_all(out / "preview");
  REQUIRE(run_pbf("preview " + shell_arg(out) + " --quiet").status == 0);
  for (int f = 0; f <= 2; ++f) {
    INFO("frame " << f);
    CHECK(read_png(out / "preview" / frame_file_name("tiny", f, "png")).pixels == inline_images[f].pixels);
  }
}

TEST_CASE("a preview write that fails names the final file and its reason", "[preview][png][limits]") {
  const fs::path dir = fresh_dir("preview-full");
  const Scene scene = box_scene(320, 180);
  const ParticleFrame frame = lattice_block({{0.1, 0.0, 0.1}, {0.5, 0.4, 0.5}}, 0.04);
  const fs::path path = dir / "c.0001.png";
  PreviewRenderer renderer;
  // The bytes written are the PNG encode_png makes, and write_png writes the same file.
  renderer.write(scene, frame, path);
  const Image image = renderer.render(scene, frame);
  write_png(image, dir / "direct.png");
  const std::string bytes = read_file(path), direct = read_file(dir / "direct.png");
  CHECK(bytes == direct);
  CHECK(bytes == encode_png(image, path));
  fs::remove(path);
  std::string message;
  {
    pbf::test::FileSizeLimit limit(bytes.size() / 2);  // as on a full disk, with EFBIG
    try {
      renderer.write(scene, frame, path);
    } catch (const IoError& e) {
      message = e.what();
    }
  }
  CHECK(message == path.string() + ": cannot write (File too large)");
  CHECK_FALSE(fs::exists(path));
}
