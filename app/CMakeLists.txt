file(GLOB TRAJOPT_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(trajopt ${TRAJOPT_APP_SOURCES})
target_link_libraries(trajopt PRIVATE trajopt_lib trajopt_warnings CLI11::CLI11)
# The commit the binary is built from (summary.csv: trajopt_commit), re-read at every build.
add_custom_target(trajopt_commit_id
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/commit_id.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/commit_id.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/commit_id.hpp)
add_dependencies(trajopt trajopt_commit_id)
target_include_directories(trajopt PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
