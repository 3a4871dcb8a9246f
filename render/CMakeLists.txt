# render/: off-screen frames and headless video of a mission log (OSMesa + assimp + ffmpeg).
# Nothing in-project depends on render/; it only reads state.

# Shaders are checked in under shaders/ and embedded into a generated header at build time, so an
# installed binary needs no source tree.
set(TSTSIM_RENDER_SHADERS
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/lit.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/lit.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/line.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/line.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/hud.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/hud.frag
)
# The helicopter model is embedded too (fallback when the asset folder is not found).
set(TSTSIM_RENDER_EMBEDDED ${TSTSIM_RENDER_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/assets/helicopter.obj)
set(TSTSIM_RENDER_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated/render)
add_custom_command(
  OUTPUT ${TSTSIM_RENDER_GEN_DIR}/embedded_files.h
  COMMAND ${CMAKE_COMMAND} -DOUT=${TSTSIM_RENDER_GEN_DIR}/embedded_files.h
          "-DFILES=${TSTSIM_RENDER_EMBEDDED}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${TSTSIM_RENDER_EMBEDDED} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding render shaders and assets"
  VERBATIM)
add_custom_target(tstsim_render_embedded DEPENDS ${TSTSIM_RENDER_GEN_DIR}/embedded_files.h)

add_library(tstsim_render STATIC
  gl_context.cpp
  gl_objects.cpp
  mission_log.cpp
  synthetic_log.cpp
  height_grid.cpp
  image_io.cpp
  bitmap_font.cpp
  meshes.cpp
  camera.cpp
  renderer.cpp
  hud.cpp
  video.cpp
  progress.cpp
)
add_library(tstsim::render ALIAS tstsim_render)
add_dependencies(tstsim_render tstsim_render_embedded)
target_include_directories(tstsim_render PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(tstsim_render PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(tstsim_render PRIVATE
  TSTSIM_RENDER_ASSET_DIR="${CMAKE_CURRENT_SOURCE_DIR}/assets"
  TSTSIM_RENDER_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
# OSMesa only: linking -lGL before -lOSMesa silently breaks every GL call (STACK.md).
target_link_libraries(tstsim_render
  PUBLIC tstsim::common Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE tstsim_warnings PkgConfig::OSMESA assimp::assimp PNG::PNG Threads::Threads)
# Heightmaps are read with world/'s loader (one convention for the whole project).
target_link_libraries(tstsim_render PUBLIC tstsim::world)
# The synthetic log names its action types from the one table (tst/action_types.h).
target_link_libraries(tstsim_render PRIVATE tstsim::tst)

# MCAP export (its own library: tstsim::render_mcap).
add_subdirectory(mcap)
