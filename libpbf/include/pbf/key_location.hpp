#pragma once
/// @file key_location.hpp
/// @brief Where a key is written in a scene file, for refusals decided after loading (the
/// device-memory estimate knows the key at fault, `solver.particle_spacing`, not its line).
#include <string>

#include "pbf/errors.hpp"
#include "pbf/scene.hpp"

namespace pbf {

/// The position (1-based) of key_path's value in the file the scene was loaded from, e.g.
/// "solver.particle_spacing" or "fluid[1].box"; a key the file leaves out gives the position of
/// its nearest enclosing key that is written, and the file's start when none is. A scene that
/// did not come from a readable file gives FileLoc{scene.source} (no line).
FileLoc locate_key(const Scene& scene, const std::string& key_path);

/// `error` itself when it has a line; otherwise the same message at locate_key(scene, its key path).
SceneError with_location(const Scene& scene, const SceneError& error);

}  // namespace pbf
