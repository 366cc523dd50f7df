# Shaders are the .glsl files under shaders/, compiled into the binary so the
# executables run from any folder. Each becomes an entry of the table behind
# lamina::shader_source() (src/gl/shaders.h), keyed by its file name.
file(GLOB LAMINA_SHADER_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
set(LAMINA_SHADER_CPP ${CMAKE_BINARY_DIR}/generated/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${LAMINA_SHADER_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${LAMINA_SHADER_CPP} "-DFILES=${LAMINA_SHADER_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders_script.cmake
  DEPENDS ${LAMINA_SHADER_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders_script.cmake
  COMMENT "Embedding shaders"
  VERBATIM)
add_library(lamina_shaders STATIC ${LAMINA_SHADER_CPP})
target_include_directories(lamina_shaders PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
