# Embedding medskel in perception code: the four stages on in-memory PCL data, no files.
cmake_minimum_required(VERSION 3.16)
project(medskel_embed LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(medskel REQUIRED)
add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE medskel::pipeline)
