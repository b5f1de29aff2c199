#pragma once
/// @file shaders.hpp
/// @brief GLSL 3.30 core sources of the preview's draw passes.
///
/// Lighting is done in eye space with one directional light from the upper left, behind the
/// viewer, plus ambient, so every surface keeps some colour and shape reads from shading.

namespace pbf::preview::shaders {

/// A vertical gradient behind everything; a full-screen triangle from gl_VertexID (no buffer).
constexpr const char* kBackgroundVertex = R"(#version 330 core
out float v_height;
void main() {
  vec2 corner = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  v_height = corner.y * 0.5 + 0.5;
  gl_Position = vec4(corner, 0.0, 1.0);
}
)";

constexpr const char* kBackgroundFragment = R"(#version 330 core
in float v_height;
uniform vec3 u_top;
uniform vec3 u_bottom;
out vec4 colour;
void main() { colour = vec4(mix(u_bottom, u_top, clamp(v_height, 0.0, 1.0)), 1.0); }
)";

/// Domain and collider outlines: one flat colour.
constexpr const char* kLineVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_view;
uniform mat4 u_projection;
void main() { gl_Position = u_projection * u_view * vec4(a_position, 1.0); }
)";

constexpr const char* kLineFragment = R"(#version 330 core
uniform vec4 u_colour;
out vec4 colour;
void main() { colour = u_colour; }
)";

/// Colliders: lit, translucent triangles.
constexpr const char* kSolidVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_view;
uniform mat4 u_projection;
out vec3 v_normal_eye;
void main() {
  v_normal_eye = mat3(u_view) * a_normal;  // the view matrix is a rotation plus a translation
  gl_Position = u_projection * u_view * vec4(a_position, 1.0);
}
)";

constexpr const char* kSolidFragment = R"(#version 330 core
in vec3 v_normal_eye;
uniform vec4 u_colour;
uniform vec3 u_light_eye;
out vec4 colour;
void main() {
  float diffuse = max(dot(normalize(v_normal_eye), u_light_eye), 0.0);
  colour = vec4(u_colour.rgb * (0.45 + 0.55 * diffuse), u_colour.a);
}
)";

/// Particles: each GL_POINT is a screen-aligned square covering the sphere's projection; the
/// fragment shader keeps the disc, takes the sphere's normal from the position in the disc and
/// writes the depth of the sphere's surface, so spheres intersect and hide each other correctly.
constexpr const char* kSphereVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_velocity;
uniform mat4 u_view;
uniform mat4 u_projection;
uniform float u_radius;          // world units
uniform float u_viewport_height; // pixels
uniform float u_speed_max;       // speed at the top of the colormap
uniform vec3 u_colormap[11];     // viridis at t = 0, 0.1, ..., 1
uniform vec4 u_flat_colour;      // used instead of the colormap where its alpha is 1 (whitewater)
flat out vec3 v_centre_eye;
flat out vec3 v_colour;

vec3 colormap(float t) {
  float x = clamp(t, 0.0, 1.0) * 10.0;
  int i = min(int(x), 9);
  return mix(u_colormap[i], u_colormap[i + 1], x - float(i));
}

void main() {
  vec4 eye = u_view * vec4(a_position, 1.0);
  v_centre_eye = eye.xyz;
  gl_Position = u_projection * eye;
  // Diameter in pixels: 2 r, scaled by the projection's focal length (u_projection[1][1] maps
  // eye units at depth w to half the viewport height), divided by the depth.
  gl_PointSize = u_radius * u_projection[1][1] * u_viewport_height / gl_Position.w;
  v_colour = u_flat_colour.a > 0.5 ? u_flat_colour.rgb : colormap(length(a_velocity) / u_speed_max);
}
)";

constexpr const char* kSphereFragment = R"(#version 330 core
flat in vec3 v_centre_eye;
flat in vec3 v_colour;
uniform mat4 u_projection;
uniform float u_radius;
uniform vec3 u_light_eye;
out vec4 colour;
void main() {
  // gl_PointCoord runs left to right, top to bottom across the point.
  vec2 disc = vec2(2.0 * gl_PointCoord.x - 1.0, 1.0 - 2.0 * gl_PointCoord.y);
  float r2 = dot(disc, disc);
  if (r2 > 1.0) discard;
  vec3 normal = vec3(disc, sqrt(1.0 - r2));

  vec4 clip = u_projection * vec4(v_centre_eye + u_radius * normal, 1.0);
  gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;

  float diffuse = max(dot(normal, u_light_eye), 0.0);
  vec3 halfway = normalize(u_light_eye + vec3(0.0, 0.0, 1.0));
  float specular = pow(max(dot(normal, halfway), 0.0), 32.0);
  colour = vec4(v_colour * (0.35 + 0.65 * diffuse) + vec3(0.25 * specular), 1.0);
}
)";

}  // namespace pbf::preview::shaders
