# pbf_preview: preview PNGs rendered off-screen with OSMesa (llvmpipe) and written with libpng.
# Without OSMesa or libpng (PBF_WITH_OSMESA=OFF) it is an interface target: pbf/preview.hpp then
# only offers preview_available() == false and a write_preview() that says why.
if(NOT PBF_WITH_OSMESA)
  add_library(pbf_preview INTERFACE)
  target_include_directories(pbf_preview INTERFACE ${PROJECT_SOURCE_DIR}/libpbf/include)
  target_compile_definitions(pbf_preview INTERFACE PBF_PREVIEW_AVAILABLE=0)
  return()
endif()

add_library(pbf_preview STATIC
  gl_context.cpp     # OSMesa context and its colour buffer, GLSL program building
  camera.cpp         # automatic framing, view and projection matrices
  colormap.cpp       # viridis speed colours and the per-scene speed range
  scene_geometry.cpp # domain outline and collider meshes as vertex arrays
  overlay.cpp        # frame label and speed legend drawn into the image
  png_io.cpp         # libpng write/read
  renderer.cpp       # PreviewRenderer: the draw passes
  write_preview.cpp  # write_preview(): one renderer per thread, atomic PNG
)
target_include_directories(pbf_preview PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
target_compile_definitions(pbf_preview PUBLIC PBF_PREVIEW_AVAILABLE=1)
target_link_libraries(pbf_preview PUBLIC pbf_scene pbf_io PRIVATE PkgConfig::OSMESA PNG::PNG)

