file(GLOB TRAJOPT_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(trajopt ${TRAJOPT_APP_SOURCES})
target_link_libraries(trajopt PRIVATE trajopt_lib trajopt_warnings CLI11::CLI11)
