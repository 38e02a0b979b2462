# `caldera --version` (and caldera-point's): the version and the git commit of the build,
# regenerated on every build by cmake/version.cmake (rewritten only when it changes).
set(version_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(caldera_git_describe
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${version_cpp}
          -DVERSION=${PROJECT_VERSION} "-DCALDERA_GIT_COMMIT=${CALDERA_GIT_COMMIT}"
          -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${version_cpp} VERBATIM)
add_library(caldera_version OBJECT ${version_cpp})
target_include_directories(caldera_version PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(caldera_version caldera_git_describe)

foreach(app caldera caldera-point)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${app}.cpp)
    add_executable(${app} ${app}.cpp $<TARGET_OBJECTS:caldera_version>)
    target_link_libraries(${app} PRIVATE caldera_lib)
  endif()
endforeach()

# Benchmarks print numbers; they are not tests.
file(GLOB BENCHMARKS CONFIGURE_DEPENDS bench/*.cpp)
foreach(src ${BENCHMARKS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE caldera_lib)
endforeach()
