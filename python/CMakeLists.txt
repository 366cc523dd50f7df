# The Python module: python/lamina (the package) around _lamina (pybind11),
# assembled in ${CMAKE_BINARY_DIR}/python/lamina, so that
#   PYTHONPATH=build/python python3 -c "import lamina"
# works from the build tree. Debian's python3 and numpy: pyenv and virtualenv
# interpreters earlier on PATH are not what deps.sh installs pybind11 for.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(package_dir ${CMAKE_BINARY_DIR}/python/lamina)
# NO_EXTRAS: no LTO (a minute of link time on two cores for nothing measurable here).
pybind11_add_module(_lamina MODULE NO_EXTRAS src/module.cpp)
target_link_libraries(_lamina PRIVATE lamina_render nlohmann_json::nlohmann_json)
set_target_properties(_lamina PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lamina/*.py)
set(package_copies)
foreach(source ${package_sources})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name} DEPENDS ${source}
                     COMMAND ${CMAKE_COMMAND} -E copy ${source} ${package_dir}/${name})
  list(APPEND package_copies ${package_dir}/${name})
endforeach()
add_custom_target(lamina_python_package ALL DEPENDS ${package_copies})
add_dependencies(_lamina lamina_python_package)
