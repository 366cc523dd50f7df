# Shaders are the .glsl files under shaders/, compiled into the binary so the
# executables run from any folder. Each becomes an entry of the table behind
# lamina::shader_source() (src/gl/shaders.h), keyed by its file name.
# lamina_embed_shaders(TARGET FOLDER FUNCTION): a static library TARGET whose
# FUNCTION() returns the table of FOLDER/*.glsl (a program's own shaders, such
# as the viewer's, are registered with lamina::register_shaders()).
function(lamina_embed_shaders target folder function)
  file(GLOB files CONFIGURE_DEPENDS ${folder}/*.glsl)
  set(cpp ${CMAKE_BINARY_DIR}/generated/${target}.cpp)
  add_custom_command(
    OUTPUT ${cpp}
    COMMAND ${CMAKE_COMMAND} -DOUT=${cpp} "-DFILES=${files}" -DFUNCTION=${function}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders_script.cmake
    DEPENDS ${files} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders_script.cmake
    COMMENT "Embedding ${folder}"
    VERBATIM)
  add_library(${target} STATIC ${cpp})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${LAMINA_INCLUDE_DIR}>)
endfunction()

lamina_embed_shaders(lamina_shaders ${PROJECT_SOURCE_DIR}/shaders embedded_shaders)
