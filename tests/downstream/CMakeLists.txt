# A tiny downstream project: proves that find_package(landscape_slam) and the exported target work.
cmake_minimum_required(VERSION 3.16)
# C++ only: the package asks for no PCL component that pulls in VTK (which needs MPI::MPI_C)
project(landscape_downstream CXX)
find_package(landscape_slam REQUIRED)
add_executable(downstream_app main.cpp)
target_link_libraries(downstream_app PRIVATE landscape_slam::landscape_slam)
