# ctest install_package: installs the build into a fresh prefix, builds the
# consumer against it alone (no path into lamina's source or build tree) and
# runs it: the consumer as users write it (<lamina/...> includes), and one
# with its own GL loader. -D: BUILD (lamina's build dir), SOURCE (this folder), WORK, FLAGS
# (the compile and link flags of a sanitizer build), LAUNCHER.
file(REMOVE_RECURSE ${WORK})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix)
foreach(header render/render_session.h volume/volume.h gl/context.h)
  if(NOT EXISTS ${WORK}/prefix/include/lamina/${header})
    message(FATAL_ERROR "the install lacks include/lamina/${header}")
  endif()
endforeach()
# lamina's GL loader is private: no glad or KHR header is installed, and no
# installed header includes one.
file(GLOB_RECURSE loader_headers ${WORK}/prefix/include/glad/* ${WORK}/prefix/include/KHR/* ${WORK}/prefix/include/lamina/glad/*
     ${WORK}/prefix/include/lamina/KHR/*)
if(loader_headers)
  message(FATAL_ERROR "the install holds GL loader headers: ${loader_headers}")
endif()
file(GLOB_RECURSE installed_headers ${WORK}/prefix/include/lamina/*.h)
foreach(header ${installed_headers})
  file(STRINGS ${header} loader_lines REGEX "^#include [<\"](glad|KHR)/")
  if(loader_lines)
    message(FATAL_ERROR "${header} includes the GL loader: ${loader_lines}")
  endif()
endforeach()
run(${CMAKE_COMMAND} -S ${SOURCE}/consumer -B ${WORK}/build -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${WORK}/prefix "-DCMAKE_CXX_FLAGS=${FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${FLAGS}"
    -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
run(${CMAKE_COMMAND} --build ${WORK}/build)
run(${WORK}/build/consumer ${WORK}/consumer.png)
run(${WORK}/build/consumer_core)
run(${WORK}/build/consumer_own_loader)
if(NOT EXISTS ${WORK}/consumer.png)
  message(FATAL_ERROR "the consumer wrote no image")
endif()
