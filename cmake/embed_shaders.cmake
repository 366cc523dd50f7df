# Shaders are the .glsl files under shaders/, compiled into the binary so the
# executables run from any folder. Each becomes an entry of the table behind
# lamina::shader_source() (src/gl/shaders.h), keyed by its file name.
#
# lamina_embed_files(TARGET FOLDER PATTERNS FUNCTION HEADER TYPE): a static
# library TARGET whose FUNCTION() returns a table of TYPE {name, text} (as
# HEADER declares it) for the files of FOLDER matching PATTERNS (a list of
# globs), ended by an entry whose name is null.
function(lamina_embed_files target folder patterns function header type)
  set(globs "")
  foreach(pattern IN LISTS patterns)
    list(APPEND globs ${folder}/${pattern})
  endforeach()
  file(GLOB files CONFIGURE_DEPENDS ${globs})
  set(cpp ${CMAKE_BINARY_DIR}/generated/${target}.cpp)
  add_custom_command(
    OUTPUT ${cpp}
    COMMAND ${CMAKE_COMMAND} -DOUT=${cpp} "-DFILES=${files}" -DFUNCTION=${function} -DHEADER=${header} -DTYPE=${type}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders_script.cmake
    DEPENDS ${files} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders_script.cmake
    COMMENT "Embedding ${folder}"
    VERBATIM)
  add_library(${target} STATIC ${cpp})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${LAMINA_INCLUDE_DIR}>)
endfunction()

# lamina_embed_shaders(TARGET FOLDER FUNCTION): the table of FOLDER/*.glsl (a
# program's own shaders, such as the viewer's, are registered with
# lamina::register_shaders()).
function(lamina_embed_shaders target folder function)
  lamina_embed_files(${target} ${folder} "*.glsl" ${function} lamina/gl/shaders.h EmbeddedShader)
endfunction()

lamina_embed_shaders(lamina_shaders ${PROJECT_SOURCE_DIR}/shaders embedded_shaders)
