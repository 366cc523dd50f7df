# libFuzzer targets, one per volume reader plus the transfer-function parser
# and lamina serve's message parser.
# Configured only with -DLAMINA_FUZZ=ON and clang (scripts/test builds them
# with LAMINA_GL=OFF); scripts/fuzz.sh runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LAMINA_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

set(LAMINA_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
# The libraries under test get coverage instrumentation and the sanitizers.
foreach(lib lamina_common lamina_volume lamina_transfer lamina_geometry lamina_reference lamina_serve_protocol)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${LAMINA_FUZZ_FLAGS})
endforeach()

function(lamina_fuzzer name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${LAMINA_FUZZ_FLAGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${LAMINA_FUZZ_FLAGS})
endfunction()

lamina_fuzzer(nrrd lamina_volume)
lamina_fuzzer(nifti lamina_volume)
lamina_fuzzer(vti lamina_volume)
lamina_fuzzer(raw lamina_volume)
lamina_fuzzer(transfer_function lamina_transfer)
lamina_fuzzer(pvti lamina_volume)
lamina_fuzzer(vtk_legacy lamina_volume)
lamina_fuzzer(dicom lamina_volume)
lamina_fuzzer(preset_collection lamina_transfer)
lamina_fuzzer(categorical lamina_reference)
lamina_fuzzer(serve_message lamina_serve_protocol)
lamina_fuzzer(zarr_metadata lamina_volume)
lamina_fuzzer(zarr_chunk lamina_volume)
