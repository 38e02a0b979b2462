foreach(app caldera caldera-point)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${app}.cpp)
    add_executable(${app} ${app}.cpp)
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
