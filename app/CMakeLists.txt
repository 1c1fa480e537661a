file(GLOB TRAJOPT_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER TRAJOPT_APP_SOURCES EXCLUDE REGEX "sweep_world_(single|mpi)\\.cpp$")
# The subcommands once, for `trajopt` and (MPI found) its MPI twin; they differ only in how a
# sweep is split over processes (sweep_world_*.cpp).
add_library(trajopt_app OBJECT ${TRAJOPT_APP_SOURCES})
target_link_libraries(trajopt_app PRIVATE trajopt_lib trajopt_warnings CLI11::CLI11)

# The commit the binary is built from (summary.csv: trajopt_commit), re-read at every build.
add_custom_target(trajopt_commit_id
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/commit_id.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/commit_id.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/commit_id.hpp)
add_dependencies(trajopt_app trajopt_commit_id)
target_include_directories(trajopt_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

# Open MPI comes first on the link line: Ipopt's sequential MUMPS exports stand-in MPI_* symbols
# (rank 0 of 1) that would otherwise win.
add_executable(trajopt $<TARGET_OBJECTS:trajopt_app>)
if(TRAJOPT_MPI)
  # -DTRAJOPT_MPI=ON (preset mpi): `trajopt` itself splits sweeps over MPI ranks.
  target_sources(trajopt PRIVATE sweep_world_mpi.cpp)
  target_link_libraries(trajopt PRIVATE MPI::MPI_CXX trajopt_lib trajopt_warnings)
else()
  target_sources(trajopt PRIVATE sweep_world_single.cpp)
  target_link_libraries(trajopt PRIVATE trajopt_lib trajopt_warnings)
  if(MPI_CXX_FOUND AND TRAJOPT_BUILD_TESTS)
    # The MPI twin for the mpirun test only (the default `trajopt` stays MPI-free).
    add_executable(trajopt_mpi_test $<TARGET_OBJECTS:trajopt_app> sweep_world_mpi.cpp)
    target_link_libraries(trajopt_mpi_test PRIVATE MPI::MPI_CXX trajopt_lib trajopt_warnings)
  endif()
endif()
