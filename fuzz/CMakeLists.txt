# libFuzzer targets for the lab-file readers (docs/analysis.md, "Fuzzing"). Clang only:
#   CXX=clang++ CC=clang cmake -S . -B build-fuzz -G Ninja -DGRAINLAB_FUZZ=ON -DGRAINLAB_BUILD_TESTS=OFF -DGRAINLAB_BUILD_BENCH=OFF
#   cmake --build build-fuzz --target fuzz_lab_csv fuzz_gdslab fuzz_mapping_toml fuzz_config
option(GRAINLAB_FUZZ "Build the libFuzzer targets of the lab-file readers (needs clang)" OFF)
if(NOT GRAINLAB_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "GRAINLAB_FUZZ needs clang (libFuzzer); the fuzz targets are not built with ${CMAKE_CXX_COMPILER_ID}")
  return()
endif()
# Coverage and sanitizers in the code under test, libFuzzer's main in the targets.
foreach(lib grainlab_core grainlab_analysis grainlab_labdata grainlab_config)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
endforeach()
foreach(name fuzz_lab_csv fuzz_gdslab fuzz_mapping_toml)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE grainlab_flags grainlab::labdata grainlab::analysis)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
# The study/specimen config reader (src/config).
add_executable(fuzz_config fuzz_config.cpp)
target_link_libraries(fuzz_config PRIVATE grainlab_flags grainlab::config)
target_compile_options(fuzz_config PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_config PRIVATE -fsanitize=fuzzer,address,undefined)
