# GL loader generated at build time by Debian's glad generator (python3-glad).
# --reproducible uses the Khronos registry bundled with the package (no network).
# Every GL call goes through function pointers filled by gladLoadGL() from the
# active backend's GetProcAddress, so the same code runs under OSMesa, EGL and GLFW.
find_program(LAMINA_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT LAMINA_SYSTEM_PYTHON)
  message(FATAL_ERROR "lamina: /usr/bin/python3 with python3-glad is needed to generate the GL loader")
endif()
set(GLAD_DIR ${CMAKE_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${GLAD_DIR}/src/gl.c ${GLAD_DIR}/include/glad/gl.h
  COMMAND ${LAMINA_SYSTEM_PYTHON} -m glad --quiet --reproducible --api gl:core=4.5
          --extensions GL_KHR_debug,GL_ARB_debug_output,GL_EXT_shader_framebuffer_fetch --out-path ${GLAD_DIR} c
  COMMENT "Generating the GL 4.5 core loader with glad"
  VERBATIM)
add_library(glad STATIC ${GLAD_DIR}/src/gl.c)
target_include_directories(glad SYSTEM PUBLIC $<BUILD_INTERFACE:${GLAD_DIR}/include>)
set_target_properties(glad PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(glad PRIVATE -w)
