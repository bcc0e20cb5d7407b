set(GRAINLAB_BUILD_FLAGS "${CMAKE_BUILD_TYPE} native=${GRAINLAB_NATIVE} ${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}")
set(GRAINLAB_VERSION_HEADER ${PROJECT_BINARY_DIR}/generated/core/version.hpp)
set(GRAINLAB_VERSION_ARGS -DSRC=${PROJECT_SOURCE_DIR} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in
    -DOUT=${GRAINLAB_VERSION_HEADER} -DVERSION=${PROJECT_VERSION} "-DBUILD_FLAGS=${GRAINLAB_BUILD_FLAGS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/git_revision.cmake)
# Once now (so the header exists before the first build), then at every build.
execute_process(COMMAND ${CMAKE_COMMAND} ${GRAINLAB_VERSION_ARGS})
add_custom_target(grainlab_version COMMAND ${CMAKE_COMMAND} ${GRAINLAB_VERSION_ARGS}
                  BYPRODUCTS ${GRAINLAB_VERSION_HEADER} COMMENT "git revision for provenance" VERBATIM)

grainlab_add_module(NAME core SOURCES rng.cpp output_dir.cpp text.cpp eta.cpp PUBLIC_DEPS fmt::fmt)
target_include_directories(grainlab_core PUBLIC ${PROJECT_BINARY_DIR}/generated)
add_dependencies(grainlab_core grainlab_version)
