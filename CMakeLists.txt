cmake_minimum_required(VERSION 3.25)
project(lamina VERSION 0.1 LANGUAGES C CXX)

# The pipeline, as libraries (each one a folder of src/):
#   lamina_image      float images, PNG/PFM, error metrics            (no GL)
#   lamina_volume     Volume, readers, phantoms, histogram            (no GL)
#   lamina_transfer   transfer functions, presets, tables, auto TF    (no GL)
#   lamina_geometry   box, camera, slice polygons, plane lattice      (no GL)
#   lamina_reference  the CPU ground-truth renderer                   (no GL)
#   lamina_surface    isosurfaces (trilinear topology), mesh checks and files (no GL)
#   lamina_shearwarp  the CPU shear-warp renderer                     (no GL)
#   lamina_distributed  k-d decomposition among ranks, visibility order (no GL, no MPI)
#   lamina_interaction  the interaction budget: each frame's quality while moving and at rest (no GL)
#   lamina_gl         context backends, loader, RAII, embedded shaders
#   lamina_render     slice3d, slice2d, splat on top of lamina_gl; RenderSession
#   lamina_bench      the harness behind `lamina bench` (sweeps, peers, report)
# Executables: lamina (src/cli), lamina-viewer (demos/viewer), lamina-mpi
# (src/distributed/mpi, with -DLAMINA_MPI=ON); the Python module (python/); the
# ParaView plugin (plugins/paraview/, with -DLAMINA_PARAVIEW=ON).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also go into shared objects (the Python module, users' plugins).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(LAMINA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LAMINA_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(LAMINA_GL "Build the GL layer, renderers and the lamina executable" ON)
option(LAMINA_VIEWER "Build lamina-viewer (GLFW + Dear ImGui)" ON)
option(LAMINA_TESTS "Build the tests" ON)
option(LAMINA_BENCHMARKS "Build the Google Benchmark executables" ON)
option(LAMINA_MPI "Build lamina-mpi: data-parallel rendering over MPI, composited by IceT (OpenMPI + ParaView's IceT)" OFF)
option(LAMINA_PYTHON "Build the Python module (python/, pybind11)" OFF)
option(LAMINA_PARAVIEW "Build the ParaView plugin (plugins/paraview/) where ParaView's SDK is found" OFF)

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
# The VTK and NRRD readers' compressors besides zlib.
find_package(BZip2 REQUIRED)
find_package(LibLZMA REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
# The chunked formats: OME-Zarr's blosc and zstd chunks, HDF5 (serial, C API).
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(HDF5 REQUIRED COMPONENTS C)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATHS /usr/include/stb REQUIRED)

# Headers are included as "lamina/<folder>/<file>.h", in lamina as in a
# program using it: the build tree's include/lamina is src/ (a link), the
# installed package's include/lamina holds the public headers.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/include/lamina SYMBOLIC)
set(LAMINA_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)

# One static library per folder of src/; sources are globbed so a new file
# needs no edit here.
function(lamina_library name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${folder}/*.cpp)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${LAMINA_INCLUDE_DIR}>)
  target_include_directories(${name} SYSTEM PUBLIC ${GLM_INCLUDE_DIR})
  target_compile_definitions(${name} PUBLIC GLM_FORCE_XYZW_ONLY)
  target_link_libraries(${name} PUBLIC ${ARGN})
endfunction()

lamina_library(lamina_common common Threads::Threads)
lamina_library(lamina_image image lamina_common)
target_include_directories(lamina_image SYSTEM PRIVATE ${STB_INCLUDE_DIR})
lamina_library(lamina_volume volume lamina_common lamina_geometry ZLIB::ZLIB PkgConfig::TINYXML2 BZip2::BZip2
               LibLZMA::LibLZMA PkgConfig::LZ4 PkgConfig::BLOSC PkgConfig::ZSTD nlohmann_json::nlohmann_json)
target_include_directories(lamina_volume SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(lamina_volume PRIVATE ${HDF5_C_LIBRARIES})
# GDCM reads DICOM. Its CMake package also demands the command-line tools
# (libgdcm-tools), so the libraries are found directly.
find_path(GDCM_INCLUDE_DIR gdcmReader.h PATH_SUFFIXES gdcm-3.0 REQUIRED)
foreach(part MSFF DSED Common DICT)
  find_library(GDCM_${part}_LIBRARY gdcm${part} REQUIRED)
endforeach()
set(GDCM_LIBRARIES ${GDCM_MSFF_LIBRARY} ${GDCM_DSED_LIBRARY} ${GDCM_Common_LIBRARY} ${GDCM_DICT_LIBRARY})
# By path rather than through a target of lamina's own, so the installed
# package (cmake/install.cmake) carries them as plain library files.
target_include_directories(lamina_volume SYSTEM PRIVATE ${GDCM_INCLUDE_DIR})
target_link_libraries(lamina_volume PRIVATE ${GDCM_LIBRARIES})
# For the DICOM tests, which call GDCM's writer.
add_library(lamina_gdcm INTERFACE)
target_include_directories(lamina_gdcm SYSTEM INTERFACE ${GDCM_INCLUDE_DIR})
target_link_libraries(lamina_gdcm INTERFACE ${GDCM_LIBRARIES})
lamina_library(lamina_transfer transfer lamina_volume nlohmann_json::nlohmann_json)
lamina_library(lamina_geometry geometry lamina_common)
lamina_library(lamina_paging paging lamina_volume lamina_geometry)
lamina_library(lamina_surface surface lamina_volume nlohmann_json::nlohmann_json)
lamina_library(lamina_reference reference lamina_volume lamina_transfer lamina_geometry lamina_image)
lamina_library(lamina_shearwarp shearwarp lamina_volume lamina_transfer lamina_geometry lamina_image)
lamina_library(lamina_distributed distributed lamina_geometry lamina_paging)
lamina_library(lamina_interaction interaction)
add_library(lamina_serve_protocol STATIC src/serve/protocol.cpp)
target_include_directories(lamina_serve_protocol PUBLIC $<BUILD_INTERFACE:${LAMINA_INCLUDE_DIR}>)
target_link_libraries(lamina_serve_protocol PUBLIC lamina_transfer lamina_geometry nlohmann_json::nlohmann_json)
add_library(lamina_core INTERFACE)
target_link_libraries(lamina_core INTERFACE lamina_image lamina_volume lamina_transfer lamina_geometry lamina_reference
                      lamina_surface lamina_shearwarp)

if(LAMINA_GL)
  include(cmake/glad.cmake)
  include(cmake/embed_shaders.cmake)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
  lamina_library(lamina_gl gl lamina_common glad lamina_shaders PkgConfig::OSMESA PkgConfig::EGL ${CMAKE_DL_LIBS})
  lamina_library(lamina_render render lamina_gl lamina_core lamina_paging lamina_interaction)
  # slice3d's parts (src/render/slice3d/).
  file(GLOB slice3d_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/render/slice3d/*.cpp)
  target_sources(lamina_render PRIVATE ${slice3d_sources})
  include(cmake/install.cmake)
  lamina_library(lamina_bench bench lamina_render nlohmann_json::nlohmann_json)
  # VolPack, the bench's shear-warp peer (libvolpack1-dev, a test package): without it the bench says so.
  find_library(VOLPACK_LIBRARY volpack)
  find_path(VOLPACK_INCLUDE_DIR volpack.h)
  if(VOLPACK_LIBRARY AND VOLPACK_INCLUDE_DIR)
    target_compile_definitions(lamina_bench PRIVATE LAMINA_VOLPACK)
    target_include_directories(lamina_bench SYSTEM PRIVATE ${VOLPACK_INCLUDE_DIR})
    target_link_libraries(lamina_bench PRIVATE ${VOLPACK_LIBRARY} m)
  endif()

  # Flag parsing and the volume arguments (--raw-*, phantom:NAME): lamina's
  # and lamina-viewer's, compiled once.
  add_library(lamina_cli_options STATIC src/cli/args.cpp src/cli/volume_args.cpp src/cli/transfer_function_args.cpp
              src/cli/scene_args.cpp src/cli/serve_args.cpp)
  target_link_libraries(lamina_cli_options PUBLIC lamina_volume lamina_render)
  # lamina serve (src/serve): civetweb's HTTP and WebSocket, turbojpeg, the
  # page compiled in; its message parser is a library of its own, GL-free (fuzzed).
  find_package(civetweb CONFIG REQUIRED)
  pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
  lamina_embed_files(lamina_serve_page ${PROJECT_SOURCE_DIR}/src/serve/page "*.html;*.js;*.css" serve_page_files
                     lamina/serve/page.h EmbeddedFile)
  add_library(lamina_serve STATIC src/serve/client.cpp src/serve/frame_schedule.cpp src/serve/http.cpp
              src/serve/jpeg.cpp src/serve/messages.cpp src/serve/page.cpp src/serve/server.cpp
              src/serve/session_renderer.cpp src/serve/slices.cpp src/serve/view_frame.cpp
              src/serve/token.cpp src/serve/volume_store.cpp)
  target_link_libraries(lamina_serve PUBLIC lamina_render lamina_serve_protocol lamina_serve_page civetweb::civetweb
                        PkgConfig::TURBOJPEG)
  file(GLOB cli_sources CONFIGURE_DEPENDS src/cli/*.cpp)
  list(REMOVE_ITEM cli_sources ${PROJECT_SOURCE_DIR}/src/cli/args.cpp ${PROJECT_SOURCE_DIR}/src/cli/volume_args.cpp
       ${PROJECT_SOURCE_DIR}/src/cli/transfer_function_args.cpp ${PROJECT_SOURCE_DIR}/src/cli/scene_args.cpp
       ${PROJECT_SOURCE_DIR}/src/cli/serve_args.cpp)
  add_executable(lamina ${cli_sources})
  target_link_libraries(lamina PRIVATE lamina_render lamina_bench lamina_cli_options lamina_serve nlohmann_json::nlohmann_json)
  install(TARGETS lamina)

  if(LAMINA_MPI)
    include(cmake/mpi_icet.cmake)
  endif()

  if(LAMINA_PYTHON)
    add_subdirectory(python)
  endif()

  if(LAMINA_PARAVIEW)
    add_subdirectory(plugins/paraview)
  endif()

  if(LAMINA_VIEWER AND EXISTS ${PROJECT_SOURCE_DIR}/demos/viewer/CMakeLists.txt)
    add_subdirectory(demos/viewer)
  endif()
endif()

if(LAMINA_TESTS)
  add_subdirectory(tests)
endif()

if(LAMINA_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()

if(LAMINA_FUZZ AND EXISTS ${PROJECT_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)
  add_subdirectory(tests/fuzz)
endif()
