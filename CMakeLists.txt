cmake_minimum_required(VERSION 3.25)
project(manylight LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# The robustness build (tools/run-sanitizers.sh): AddressSanitizer and UndefinedBehaviorSanitizer on
# everything, every report fatal; with MANYLIGHT_FUZZ (clang only) also libFuzzer's coverage and the
# gltf_fuzzer target.
option(MANYLIGHT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MANYLIGHT_FUZZ "Build the libFuzzer target for the glTF loader and the BVH builder (clang)" OFF)
if(MANYLIGHT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MANYLIGHT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MANYLIGHT_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json REQUIRED)
# Compressed glTF meshes: KHR_draco_mesh_compression and EXT_meshopt_compression.
find_package(draco REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

include(cmake/EmbedShaders.cmake)

# Every compute shader is one pass; each becomes an embedded SPIR-V blob, named by its file stem.
# shaders/lib: the headers every pass shares (and the shared passes); shaders/<method>: a method's passes.
file(GLOB_RECURSE SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp)
manylight_embed_shaders(manylight_shaders ${SHADER_SOURCES})

# The commit a benchmark ran, refreshed at every build.
set(BUILD_INFO ${CMAKE_BINARY_DIR}/build_info.cpp)
add_custom_target(manylight_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${BUILD_INFO} -P ${CMAKE_SOURCE_DIR}/cmake/WriteBuildInfo.cmake
  BYPRODUCTS ${BUILD_INFO}
  COMMENT "build info")

# The layers, each a folder: gpu (Vulkan plumbing) -> scene (glTF, BVH, the scene on the device) ->
# render (what every method shares, images and their comparison included; render/pt the path tracer,
# render/many_light the many-light pipeline and its stages, render/auto the plan that picks a method) ->
# eval (stats, sweep, bench) -> app (the command line). Includes name their layer from src/
# ("render/many_light/gather.h"), and the host<->shader headers from the repository root
# ("shaders/many_light/vpl_types.h"); those headers include each other from shaders/ ("lib/...").
set(SOURCE_LAYERS gpu scene render render/pt render/many_light render/settings render/auto render/methods eval)
set(CORE_SOURCES "")
foreach(layer ${SOURCE_LAYERS})
  file(GLOB layer_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${layer}/*.cpp)
  list(APPEND CORE_SOURCES ${layer_sources})
endforeach()
add_library(manylight_core STATIC ${CORE_SOURCES} ${BUILD_INFO})
add_dependencies(manylight_core manylight_build_info)
target_include_directories(manylight_core PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/shaders)
target_compile_options(manylight_core PRIVATE -Wall -Wextra -Wno-missing-field-initializers $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
target_compile_definitions(manylight_core PUBLIC GLM_FORCE_XYZW_ONLY
  MANYLIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" MANYLIGHT_GLSLANG="${GLSLANG_VALIDATOR}")
target_link_libraries(manylight_core PUBLIC manylight_shaders Vulkan::Vulkan glm::glm
  tinygltf nlohmann_json::nlohmann_json OpenEXR::OpenEXR PkgConfig::STB draco::draco meshoptimizer::meshoptimizer)

file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/app/*.cpp)
add_executable(manylight ${APP_SOURCES})
target_link_libraries(manylight PRIVATE manylight_core)
target_compile_options(manylight PRIVATE -Wall -Wextra -Wno-missing-field-initializers $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

if(MANYLIGHT_FUZZ)
  add_executable(gltf_fuzzer tests/fuzz/gltf_fuzzer.cpp)
  target_link_libraries(gltf_fuzzer PRIVATE manylight_core)
  target_link_options(gltf_fuzzer PRIVATE -fsanitize=fuzzer)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
