# A project outside the medskel tree that uses the installed package.
cmake_minimum_required(VERSION 3.16)
project(medskel_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(medskel REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE medskel::medial medskel::common)
