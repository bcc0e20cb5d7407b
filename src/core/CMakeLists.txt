execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE GRAINLAB_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GRAINLAB_GIT_REVISION)
  set(GRAINLAB_GIT_REVISION "unknown")
endif()
set(GRAINLAB_BUILD_FLAGS "${CMAKE_BUILD_TYPE} native=${GRAINLAB_NATIVE} ${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}")
configure_file(version.hpp.in ${PROJECT_BINARY_DIR}/generated/core/version.hpp @ONLY)

grainlab_add_module(NAME core SOURCES rng.cpp output_dir.cpp PUBLIC_DEPS fmt::fmt)
target_include_directories(grainlab_core PUBLIC ${PROJECT_BINARY_DIR}/generated)
