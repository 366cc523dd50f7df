# cmake --install BUILD --prefix P: the libraries, their headers under
# P/include/lamina (included as "render/render_session.h", ...) and the CMake
# package, so that another project writes
#   find_package(lamina REQUIRED)
#   target_link_libraries(app PRIVATE lamina::lamina)   # or lamina::core: the GL-free libraries
# The shaders are compiled into lamina_shaders, so nothing is read at run time.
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

set(lamina_install_include ${CMAKE_INSTALL_INCLUDEDIR}/lamina)
install(TARGETS lamina_all lamina_core lamina_common lamina_image lamina_volume lamina_transfer lamina_geometry
                lamina_reference lamina_paging lamina_interaction lamina_gl lamina_render lamina_shaders glad
        EXPORT lamina_targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${lamina_install_include})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/ DESTINATION ${lamina_install_include}
        FILES_MATCHING PATTERN "*.h" PATTERN "cli" EXCLUDE PATTERN "bench" EXCLUDE PATTERN "serve" EXCLUDE)
install(DIRECTORY ${GLAD_DIR}/include/ DESTINATION ${lamina_install_include})
install(EXPORT lamina_targets NAMESPACE lamina:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lamina)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/laminaConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/laminaConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lamina)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/laminaConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/laminaConfig.cmake ${PROJECT_BINARY_DIR}/laminaConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lamina)
