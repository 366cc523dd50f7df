# A program outside lamina's tree, built against the installed package only.
cmake_minimum_required(VERSION 3.25)
project(lamina_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(lamina 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lamina::lamina)
add_executable(consumer_core core.cpp)
target_link_libraries(consumer_core PRIVATE lamina::core)

# A program with its own GL loader: glad generated here for GL 3.3 core,
# compiled beside lamina's private one.
find_program(SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(own_glad ${CMAKE_BINARY_DIR}/own_glad)
execute_process(COMMAND ${SYSTEM_PYTHON} -m glad --quiet --reproducible --api gl:core=3.3 --out-path ${own_glad} c
                COMMAND_ERROR_IS_FATAL ANY)
add_executable(consumer_own_loader own_loader.cpp ${own_glad}/src/gl.c)
target_include_directories(consumer_own_loader PRIVATE ${own_glad}/include)
target_link_libraries(consumer_own_loader PRIVATE lamina::lamina PkgConfig::EGL)
