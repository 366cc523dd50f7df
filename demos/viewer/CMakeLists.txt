# lamina-viewer: the desktop slice viewer (GLFW window, Dear ImGui controls).
# Debian's libimgui-dev is a static libimgui.a with the GLFW and OpenGL3
# backends compiled in; its OpenGL3 backend loads GL through its own loader,
# everything else goes through glad (the GlfwContext fills it).
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The viewer takes the same volume arguments and flag syntax as `lamina`.
add_executable(lamina-viewer ${viewer_sources})
# The viewer's own shaders (panels, lines), registered at start-up; lamina's stay in lamina_shaders.
lamina_embed_shaders(lamina_viewer_shaders ${CMAKE_CURRENT_SOURCE_DIR}/shaders viewer_shaders)
target_compile_definitions(lamina-viewer PRIVATE GLFW_INCLUDE_NONE)
target_link_libraries(lamina-viewer PRIVATE lamina_render lamina_cli_options lamina_viewer_shaders PkgConfig::IMGUI PkgConfig::GLFW3 ${CMAKE_DL_LIBS})
install(TARGETS lamina-viewer)

if(LAMINA_TESTS)
  # Crops the 3D panel out of a viewer screenshot and compares it with `lamina render`.
  add_executable(viewer_check ${PROJECT_SOURCE_DIR}/tests/viewer/viewer_check.cpp)
  target_link_libraries(viewer_check PRIVATE lamina_image)
  # The isosurface worker (GL-free): the latest isovalue asked for wins.
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(viewer_surface_worker_test ${PROJECT_SOURCE_DIR}/tests/viewer/surface_worker_test.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/surface_worker.cpp)
  target_include_directories(viewer_surface_worker_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(viewer_surface_worker_test PRIVATE lamina_surface GTest::gtest GTest::gtest_main)
  gtest_discover_tests(viewer_surface_worker_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS viewer)
  find_program(LAMINA_XVFB Xvfb)
  if(LAMINA_XVFB AND TARGET lamina)
    add_test(NAME viewer_screenshot
             COMMAND ${PROJECT_SOURCE_DIR}/tests/viewer/run_viewer_test.sh $<TARGET_FILE:lamina-viewer>
                     $<TARGET_FILE:lamina> $<TARGET_FILE:viewer_check> ${CMAKE_CURRENT_BINARY_DIR}/viewer_test
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(viewer_screenshot PROPERTIES LABELS viewer TIMEOUT 300)
  endif()
endif()
