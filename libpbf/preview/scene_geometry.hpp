#pragma once
/// @file scene_geometry.hpp
/// @brief What the preview draws besides particles, as flat float arrays ready for a GL buffer.
#include <vector>

#include "pbf/scene.hpp"

namespace pbf::preview {

/// Appends the 12 edges of box as 24 vertices (x, y, z) for GL_LINES.
void append_box_edges(const Box& box, std::vector<float>& lines);

/// Appends triangles (x, y, z, nx, ny, nz per vertex), outward normals, counter-clockwise
/// seen from outside, so back faces can be culled.
void append_box_faces(const Box& box, std::vector<float>& triangles);
void append_sphere_faces(const Sphere& sphere, std::vector<float>& triangles);

/// The domain at time t (animated wall included), the box colliders' edges, and the emitters'
/// and sinks' outlines, as lines.
std::vector<float> outline_lines(const Scene& scene, double t);
/// All colliders as lit triangles.
std::vector<float> collider_triangles(const Scene& scene, double t);

}  // namespace pbf::preview
