find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per folder of tests/, linked to what that folder tests.
# Tests run from the project root, so the test volumes are data/.
function(lamina_test name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  cmake_parse_arguments(T "" "LABEL;TIMEOUT" "LIBS" ${ARGN})
  add_executable(${name} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${T_LABEL}" TIMEOUT ${T_TIMEOUT}
               ENVIRONMENT "LAMINA_SOURCE_DIR=${PROJECT_SOURCE_DIR};LAMINA_BINARY_DIR=${PROJECT_BINARY_DIR}")
endfunction()

lamina_test(test_common common LABEL core LIBS lamina_common)
lamina_test(test_image image LABEL core LIBS lamina_image)
lamina_test(test_geometry geometry LABEL core LIBS lamina_geometry lamina_volume)
lamina_test(test_volume volume LABEL core LIBS lamina_volume)
lamina_test(test_transfer transfer LABEL core LIBS lamina_transfer)
lamina_test(test_reference reference LABEL core LIBS lamina_reference)
lamina_test(test_distributed distributed LABEL core LIBS lamina_distributed)
lamina_test(test_dicom dicom LABEL core LIBS lamina_core lamina_gdcm nlohmann_json::nlohmann_json)
lamina_test(test_paging paging LABEL core LIBS lamina_paging)
lamina_test(test_surface surface LABEL core LIBS lamina_surface)
lamina_test(test_shearwarp shearwarp LABEL core LIBS lamina_shearwarp lamina_reference)
lamina_test(test_interaction interaction LABEL core LIBS lamina_interaction)
if(LAMINA_GL)
  lamina_test(test_gl gl LABEL gl LIBS lamina_gl)
  lamina_test(test_render render LABEL gl LIBS lamina_render lamina_distributed)
  lamina_test(test_cli cli LABEL cli LIBS lamina_core)
  lamina_test(test_stress stress LABEL stress LIBS lamina_render)
  lamina_test(test_bench bench LABEL core LIBS lamina_bench)
  # lamina mesh's files read back by VTK's own readers, and its bad-input lines (python3-vtk9).
  add_test(NAME mesh_files COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/surface/mesh_files_test.py
                                   $<TARGET_FILE:lamina>)
  set_tests_properties(mesh_files PROPERTIES LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 600)
  lamina_test(test_shearwarp_cli shearwarp/cli LABEL cli LIBS lamina_core nlohmann_json::nlohmann_json)
  lamina_test(test_serve serve LABEL core LIBS lamina_serve)
  if(TARGET lamina)
    foreach(t test_cli test_stress test_dicom test_shearwarp_cli)
      if(TARGET ${t})
        add_dependencies(${t} lamina)
        target_compile_definitions(${t} PRIVATE LAMINA_EXE="$<TARGET_FILE:lamina>")
      endif()
    endforeach()
  endif()
endif()

# lamina serve on loopback: a Python WebSocket client walks the protocol
# (python3-websocket), headless Chromium opens the page (DevTools protocol).
if(LAMINA_GL AND TARGET lamina)
  foreach(t protocol browser fairness)
    add_test(NAME serve_${t} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/serve/${t}_test.py $<TARGET_FILE:lamina>
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(serve_${t} PROPERTIES LABELS serve TIMEOUT 300
                         ENVIRONMENT "LAMINA_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
  # It compares frame rates: it runs alone, and stays out of the sanitizer run with the stress tests.
  set_tests_properties(serve_fairness PROPERTIES LABELS "serve;stress" RUN_SERIAL TRUE)
endif()

# lamina-mpi under a real mpirun (-DLAMINA_MPI=ON).
if(LAMINA_MPI AND TARGET lamina-mpi)
  lamina_test(test_mpi mpi LABEL mpi LIBS lamina_image lamina_volume nlohmann_json::nlohmann_json)
  add_dependencies(test_mpi lamina lamina-mpi)
  target_compile_definitions(test_mpi PRIVATE LAMINA_EXE="$<TARGET_FILE:lamina>"
                             LAMINA_MPI_EXE="$<TARGET_FILE:lamina-mpi>" MPIEXEC="${MPIEXEC_EXECUTABLE}")
  # lamina-mpi serve on 2 ranks, walked by the serve tests' client.
  add_test(NAME serve_mpi COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/serve/mpi_test.py $<TARGET_FILE:lamina>
           $<TARGET_FILE:lamina-mpi> ${MPIEXEC_EXECUTABLE} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(serve_mpi PROPERTIES LABELS "serve;mpi" TIMEOUT 300
                       ENVIRONMENT "LAMINA_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# The installed package: a program outside the tree builds and renders with it.
if(LAMINA_GL)
  set(install_flags "")
  if(LAMINA_SANITIZE)
    set(install_flags "-fsanitize=address,undefined")
  endif()
  add_test(NAME install_package
           COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/install
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_package "-DFLAGS=${install_flags}"
                   -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
  set_tests_properties(install_package PROPERTIES LABELS install TIMEOUT 600)
endif()

# The repository's test volumes are the files data/README.md describes.
add_test(NAME data_checksums COMMAND sha256sum --quiet --strict -c SHA256SUMS WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(data_checksums PROPERTIES LABELS core)
