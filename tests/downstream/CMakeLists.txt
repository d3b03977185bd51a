# A tiny downstream project: proves that find_package(landscape_slam) and the exported target work.
cmake_minimum_required(VERSION 3.16)
# C++ only: the package asks for no PCL component that pulls in VTK (which needs MPI::MPI_C)
project(landscape_downstream CXX)
find_package(landscape_slam REQUIRED)
# A user of the filter links its module alone (with io, registration and core, not the
# simulators, SLAM or the pipelines) ...
add_executable(downstream_app main.cpp)
target_link_libraries(downstream_app PRIVATE landscape_slam::classifier)
# ... or everything.
add_executable(downstream_all main.cpp)
target_link_libraries(downstream_all PRIVATE landscape_slam::landscape_slam)
