# cmake --install BUILD --prefix P: the libraries, the public headers under
# P/include/lamina and the CMake package, so that another project writes
#   find_package(lamina REQUIRED)
#   target_link_libraries(app PRIVATE lamina::lamina)   # or lamina::core: the GL-free libraries
# and includes <lamina/render/render_session.h>. The GL loader (glad) is
# private: its headers are not installed and no installed header includes
# them, so a program keeps its own GL loader. The shaders are compiled into
# lamina_shaders, so nothing is read at run time.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# What find_package(lamina) gives: lamina::lamina (everything, GL included)
# and lamina::core (volume, transfer, geometry, reference, image; no GL).
add_library(lamina_all INTERFACE)
target_link_libraries(lamina_all INTERFACE lamina_render)
set_target_properties(lamina_all PROPERTIES EXPORT_NAME lamina)
set_target_properties(lamina_core PROPERTIES EXPORT_NAME core)
add_library(lamina::lamina ALIAS lamina_all)
add_library(lamina::core ALIAS lamina_core)

install(TARGETS lamina_all lamina_core lamina_common lamina_image lamina_volume lamina_transfer lamina_geometry
                lamina_reference lamina_paging lamina_gl lamina_render lamina_shaders glad
        EXPORT lamina_targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The public headers: those of src/ (but the command line's and the bench's)
# that reach no GL loader header through their includes. A header that
# includes <glad/gl.h>, or a header that does, is GL-internal.
file(GLOB_RECURSE lamina_headers RELATIVE ${PROJECT_SOURCE_DIR}/src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.h)
list(FILTER lamina_headers EXCLUDE REGEX "^(cli|bench)/")
set(lamina_gl_headers "")
foreach(header ${lamina_headers})
  file(STRINGS ${PROJECT_SOURCE_DIR}/src/${header} glad_lines REGEX "^#include <(glad|KHR)/")
  if(glad_lines)
    list(APPEND lamina_gl_headers ${header})
  endif()
endforeach()
set(grew TRUE)
while(grew)
  set(grew FALSE)
  foreach(header ${lamina_headers})
    if(header IN_LIST lamina_gl_headers)
      continue()
    endif()
    file(STRINGS ${PROJECT_SOURCE_DIR}/src/${header} include_lines REGEX "^#include \"lamina/")
    foreach(line ${include_lines})
      string(REGEX REPLACE "^#include \"lamina/([^\"]+)\".*" "\\1" included "${line}")
      if(included IN_LIST lamina_gl_headers)
        list(APPEND lamina_gl_headers ${header})
        set(grew TRUE)
        break()
      endif()
    endforeach()
  endforeach()
endwhile()
foreach(header ${lamina_headers})
  if(NOT header IN_LIST lamina_gl_headers)
    get_filename_component(folder ${header} DIRECTORY)
    install(FILES ${PROJECT_SOURCE_DIR}/src/${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lamina/${folder})
  endif()
endforeach()
install(EXPORT lamina_targets NAMESPACE lamina:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lamina)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/laminaConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/laminaConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lamina)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/laminaConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/laminaConfig.cmake ${PROJECT_BINARY_DIR}/laminaConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lamina)
