# ParaView's CMake package (paraview-dev), as the plugin uses it.
#
# Debian's package, used as it is, cannot build a plugin here:
# - it names every file ParaView ships, among them python3-paraview's
#   (pvpython, the Python modules); that package cannot be installed beside
#   python3-vtk9, which the rest of lamina's tests use, and the package's
#   targets files fail on the first file absent. The plugin needs none of
#   them: the copy made here has no such existence check, and its import
#   prefixes (the targets' and configure_package_config_file's) are fixed to
#   where the package was found, wherever the build folder lies.
# - it names each module's wrapping hierarchy (the classes and their
#   superclasses, which the client-server wrapping of the plugin's classes
#   reads), and Debian ships none of them. ParaView's own plugins, built with
#   them, installed theirs, which hold their modules' dependencies too: the
#   union of those, with the volume mappers' chain they lack, stands in for
#   every module's (a wrapper reads its direct dependencies' alone).
# Sets LAMINA_PARAVIEW_DIR to the copy, or leaves it unset where
# paraview-dev is absent.
find_path(LAMINA_PARAVIEW_PACKAGE paraview-config.cmake
          PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/paraview-5.11 /usr/lib/cmake/paraview-5.11
          NO_CACHE)
if(NOT LAMINA_PARAVIEW_PACKAGE)
  return()
endif()
# Four levels up, as the package's own paraview-prefix.cmake counts.
get_filename_component(prefix "${LAMINA_PARAVIEW_PACKAGE}/../../../.." ABSOLUTE)
set(copy "${CMAKE_BINARY_DIR}/paraview-package")
file(REMOVE_RECURSE "${copy}")
file(COPY "${LAMINA_PARAVIEW_PACKAGE}/" DESTINATION "${copy}")
file(GLOB_RECURSE package_files "${copy}/*.cmake")
foreach(file IN LISTS package_files)
  file(READ "${file}" text)
  string(REPLACE "\${_IMPORT_PREFIX}" "${prefix}" text "${text}")
  string(REPLACE "if(NOT EXISTS \"\${_cmake_file}\")" "if(FALSE)" text "${text}")
  # configure_package_config_file's prefix, counted up from the file's folder,
  # would land wherever the build folder is: it is the package's prefix too.
  string(REGEX REPLACE "get_filename_component\\(PACKAGE_PREFIX_DIR \"[$]{CMAKE_CURRENT_LIST_DIR}/[./]*\" ABSOLUTE\\)"
         "set(PACKAGE_PREFIX_DIR \"${prefix}\")" text "${text}")
  if(file MATCHES "-prefix\\.cmake$")
    set(text "set(_vtk_module_import_prefix \"${prefix}\")\n")
  endif()
  file(WRITE "${file}" "${text}")
endforeach()

set(hierarchy "${copy}/hierarchy")
file(MAKE_DIRECTORY "${hierarchy}")
file(GLOB_RECURSE installed_hierarchies "${prefix}/lib/${CMAKE_LIBRARY_ARCHITECTURE}/paraview-5.11/plugins/*-hierarchy.txt")
execute_process(COMMAND sort -u ${installed_hierarchies} OUTPUT_FILE "${hierarchy}/known-classes.txt"
                RESULT_VARIABLE sorted)
if(NOT sorted EQUAL 0)
  message(FATAL_ERROR "lamina: could not merge ParaView's installed wrapping hierarchies")
endif()
file(APPEND "${hierarchy}/known-classes.txt"
     "vtkVolumeMapper : vtkAbstractVolumeMapper ; vtkVolumeMapper.h ; vtkRenderingCore\n"
     "vtkVolumeMapper::Superclass = vtkAbstractVolumeMapper ; vtkVolumeMapper.h ; vtkRenderingCore\n")
file(GLOB_RECURSE property_files "${copy}/*-vtk-module-properties.cmake")
foreach(file IN LISTS property_files)
  file(READ "${file}" text)
  string(REGEX MATCHALL "\"[$]{_vtk_module_import_prefix}/[^\"]*-hierarchy\.txt\"" paths "${text}")
  foreach(path IN LISTS paths)
    string(REGEX REPLACE ".*/([^/]*-hierarchy\.txt)\"$" "\\1" name "${path}")
    file(CREATE_LINK known-classes.txt "${hierarchy}/${name}" SYMBOLIC)
    string(REPLACE "${path}" "\"${hierarchy}/${name}\"" text "${text}")
  endforeach()
  file(WRITE "${file}" "${text}")
endforeach()
set(LAMINA_PARAVIEW_DIR "${copy}")
