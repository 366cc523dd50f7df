cmake_minimum_required(VERSION 3.25)
project(lamina VERSION 0.1 LANGUAGES C CXX)

# The pipeline, as libraries (each one a folder of src/):
#   lamina_image      float images, PNG/PFM, error metrics            (no GL)
#   lamina_volume     Volume, readers, phantoms, histogram            (no GL)
#   lamina_transfer   transfer functions, presets, tables, auto TF    (no GL)
#   lamina_geometry   box, camera, slice polygons, plane lattice      (no GL)
#   lamina_reference  the CPU ground-truth renderer                   (no GL)
#   lamina_gl         context backends, loader, RAII, embedded shaders
#   lamina_render     slice3d, slice2d, splat on top of lamina_gl
# Executables: lamina (src/cli), lamina-viewer (demos/viewer).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(LAMINA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LAMINA_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(LAMINA_GL "Build the GL layer, renderers and the lamina executable" ON)
option(LAMINA_VIEWER "Build lamina-viewer (GLFW + Dear ImGui)" ON)
option(LAMINA_TESTS "Build the tests" ON)
option(LAMINA_BENCHMARKS "Build the Google Benchmark executables" ON)

add_compile_options(-Wall -Wextra)
if(LAMINA_TESTS)
  enable_testing()  # before any add_subdirectory that registers tests (demos/viewer does)
endif()
if(LAMINA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATHS /usr/include/stb REQUIRED)

# One static library per folder of src/; sources are globbed so a new file
# needs no edit here.
function(lamina_library name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${folder}/*.cpp)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_include_directories(${name} SYSTEM PUBLIC ${GLM_INCLUDE_DIR})
  target_compile_definitions(${name} PUBLIC GLM_FORCE_XYZW_ONLY)
  target_link_libraries(${name} PUBLIC ${ARGN})
endfunction()

lamina_library(lamina_common common Threads::Threads)
lamina_library(lamina_image image lamina_common)
target_include_directories(lamina_image SYSTEM PRIVATE ${STB_INCLUDE_DIR})
lamina_library(lamina_volume volume lamina_common lamina_geometry ZLIB::ZLIB PkgConfig::TINYXML2)
lamina_library(lamina_transfer transfer lamina_volume nlohmann_json::nlohmann_json)
lamina_library(lamina_geometry geometry lamina_common)
lamina_library(lamina_paging paging lamina_volume lamina_geometry)
lamina_library(lamina_reference reference lamina_volume lamina_transfer lamina_geometry lamina_image)
add_library(lamina_core INTERFACE)
target_link_libraries(lamina_core INTERFACE lamina_image lamina_volume lamina_transfer lamina_geometry lamina_reference)

if(LAMINA_GL)
  include(cmake/glad.cmake)
  include(cmake/embed_shaders.cmake)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
  lamina_library(lamina_gl gl lamina_common glad lamina_shaders PkgConfig::OSMESA PkgConfig::EGL ${CMAKE_DL_LIBS})
  lamina_library(lamina_render render lamina_gl lamina_core lamina_paging)

  file(GLOB cli_sources CONFIGURE_DEPENDS src/cli/*.cpp)
  add_executable(lamina ${cli_sources})
  target_link_libraries(lamina PRIVATE lamina_render nlohmann_json::nlohmann_json)
  install(TARGETS lamina)

  if(LAMINA_VIEWER AND EXISTS ${PROJECT_SOURCE_DIR}/demos/viewer/CMakeLists.txt)
    add_subdirectory(demos/viewer)
  endif()
endif()

if(LAMINA_TESTS)
  add_subdirectory(tests)
endif()

if(LAMINA_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

if(LAMINA_FUZZ AND EXISTS ${PROJECT_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)
  add_subdirectory(tests/fuzz)
endif()
