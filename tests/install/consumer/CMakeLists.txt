# A program outside lamina's tree, built against the installed package only.
cmake_minimum_required(VERSION 3.25)
project(lamina_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(lamina 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lamina::lamina)
add_executable(consumer_core core.cpp)
target_link_libraries(consumer_core PRIVATE lamina::core)
