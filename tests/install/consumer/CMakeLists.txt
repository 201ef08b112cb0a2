# The consumer of an installed hexframe: find_package and one target.
cmake_minimum_required(VERSION 3.16)
project(hexframe_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(hexframe CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hexframe::hexframe)
