# libFuzzer targets for the CPU-side file readers (scene JSON, glTF, .npy volumes). Clang only; no Vulkan.
# Configure a separate build with -DSTEPMAP_FUZZ=ON (tests/fuzz/run.sh does it all).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STEPMAP_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(stepmap_fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

# Instrument the code under test too (coverage feedback and ASan checks inside the parsers).
# tinygltf itself comes from Debian's prebuilt libtinygltf.so and is not instrumented.
target_compile_options(stepmap_scene PRIVATE -fsanitize=fuzzer-no-link ${stepmap_fuzz_flags})

foreach(target fuzz_scene fuzz_gltf fuzz_npy)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE stepmap_scene stepmap_core)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${stepmap_fuzz_flags})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
