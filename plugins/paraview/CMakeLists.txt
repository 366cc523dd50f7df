# The ParaView plugin (docs/paraview-plugin.md): the "lamina" representation
# of image data, rendered by slice3d in ParaView's GL context. Built into
# ${CMAKE_BINARY_DIR}/lib/paraview-plugins/LaminaPlugin/LaminaPlugin.so.
include(${CMAKE_CURRENT_SOURCE_DIR}/paraview_package.cmake)
set(plugin_file ${CMAKE_BINARY_DIR}/lib/paraview-plugins/LaminaPlugin/LaminaPlugin.so)
if(NOT LAMINA_PARAVIEW_DIR)
  message(STATUS "lamina: ParaView's SDK (paraview-dev) not found: the ParaView plugin is not built, its tests skip")
  set(plugin_file "")
endif()
# ParaView's expat fix (expat_reparse_off.cpp), preloaded by
# scripts/paraview_python.sh; not sanitized, since it is loaded into ParaView.
if(NOT LAMINA_SANITIZE)
  add_library(lamina_expat_compat SHARED ${CMAKE_CURRENT_SOURCE_DIR}/expat_reparse_off.cpp)
  set_target_properties(lamina_expat_compat PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  target_link_libraries(lamina_expat_compat PRIVATE ${CMAKE_DL_LIBS})
endif()
if(LAMINA_TESTS)
  # pvbatch with the plugin against `lamina render` (tests/*.py); skipped
  # (77) with its reason where the plugin is not built.
  set(run_test ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_paraview_test.sh "${plugin_file}" $<TARGET_FILE:lamina>)
  add_test(NAME paraview_plugin
           COMMAND ${run_test} ct_engine_256x256x128_u8.vti ${CMAKE_CURRENT_BINARY_DIR}/paraview_plugin_test
                   lamina_representation.py)
  set_tests_properties(paraview_plugin PROPERTIES SKIP_RETURN_CODE 77 LABELS paraview TIMEOUT 300)
  # What lamina cannot render: a rectilinear grid; an OpenGL 3.2 context
  # (Mesa told to give no more), where lamina needs 3.3 core.
  add_test(NAME paraview_plugin_fallback
           COMMAND ${run_test} ct_engine_256x256x128_u8.vti ${CMAKE_CURRENT_BINARY_DIR}/paraview_plugin_fallback_test
                   lamina_fallback.py)
  add_test(NAME paraview_plugin_gl32
           COMMAND ${run_test} ct_engine_256x256x128_u8.vti ${CMAKE_CURRENT_BINARY_DIR}/paraview_plugin_gl32_test
                   lamina_fallback.py)
  set_tests_properties(paraview_plugin_fallback paraview_plugin_gl32 PROPERTIES
                       SKIP_RETURN_CODE 77 LABELS paraview TIMEOUT 300)
  set_tests_properties(paraview_plugin_gl32 PROPERTIES ENVIRONMENT
                       "LAMINA_EXPECT_GL_FALLBACK=1;MESA_GL_VERSION_OVERRIDE=3.2;MESA_GLSL_VERSION_OVERRIDE=150")
  # `mpiexec -np 4 pvbatch`: the ranks' parts composited by IceT.
  add_test(NAME paraview_plugin_mpi
           COMMAND ${run_test} ct_engine_256x256x128_u8.vti ${CMAKE_CURRENT_BINARY_DIR}/paraview_plugin_mpi_test
                   lamina_mpi.py 4)
  set_tests_properties(paraview_plugin_mpi PROPERTIES SKIP_RETURN_CODE 77 LABELS "paraview;mpi" TIMEOUT 300)
  if(TARGET lamina_expat_compat)
    set_property(TEST paraview_plugin paraview_plugin_fallback paraview_plugin_gl32 paraview_plugin_mpi APPEND
                 PROPERTY ENVIRONMENT "LAMINA_EXPAT_COMPAT=$<TARGET_FILE:lamina_expat_compat>")
  endif()
endif()
if(NOT LAMINA_PARAVIEW_DIR)
  return()
endif()
# VTK::Python names Python3::Module, which the package does not look for
# itself: Debian's Python, the one ParaView is built with (not a pyenv or
# virtualenv interpreter earlier on PATH).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(ParaView 5.11 REQUIRED COMPONENTS RemotingViews PATHS "${LAMINA_PARAVIEW_DIR}" NO_DEFAULT_PATH)

# A plugin is a shared object ParaView loads (lamina's own libraries stay static).
set(BUILD_SHARED_LIBS ON)
paraview_plugin_scan(
  PLUGIN_FILES ${CMAKE_CURRENT_SOURCE_DIR}/LaminaPlugin/paraview.plugin
  PROVIDES_PLUGINS plugins
  ENABLE_BY_DEFAULT ON)
paraview_plugin_build(
  PLUGINS ${plugins}
  RUNTIME_DESTINATION bin
  LIBRARY_DESTINATION lib
  LIBRARY_SUBDIRECTORY paraview-plugins
  AUTOLOAD ${plugins})
