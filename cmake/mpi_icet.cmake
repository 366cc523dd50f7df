# lamina-mpi: OpenMPI and IceT 2.2 as Debian ships it inside ParaView 5.11
# (paraview-dev). The two IceT libraries are linked by path: they need no GL
# context and no python3-paraview (which find_package(ParaView) would).
find_package(MPI REQUIRED COMPONENTS CXX)
find_path(ICET_INCLUDE_DIR IceT.h PATHS /usr/include/paraview-5.11/vtkicet/src/include REQUIRED)
find_library(ICET_CORE_LIBRARY NAMES vtkIceTCore-pv5.11 REQUIRED)
find_library(ICET_MPI_LIBRARY NAMES vtkIceTMPI-pv5.11 REQUIRED)

file(GLOB mpi_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/distributed/mpi/*.cpp)
list(FILTER mpi_sources EXCLUDE REGEX "(render|serve)_mpi\\.cpp$")
add_library(lamina_mpi STATIC ${mpi_sources})
target_include_directories(lamina_mpi SYSTEM PUBLIC ${ICET_INCLUDE_DIR})
target_link_libraries(lamina_mpi PUBLIC lamina_distributed lamina_image lamina_serve MPI::MPI_CXX ${ICET_MPI_LIBRARY}
                      ${ICET_CORE_LIBRARY})

add_executable(lamina-mpi ${PROJECT_SOURCE_DIR}/src/distributed/mpi/render_mpi.cpp
               ${PROJECT_SOURCE_DIR}/src/distributed/mpi/serve_mpi.cpp)
target_link_libraries(lamina-mpi PRIVATE lamina_mpi lamina_render lamina_cli_options nlohmann_json::nlohmann_json)
install(TARGETS lamina-mpi)
