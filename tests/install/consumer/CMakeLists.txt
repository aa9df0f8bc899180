# A robot project outside vbc that embeds its tag pose and its servo maths through the
# installed package (tests/install/install_test.cmake builds it against a fresh prefix).
cmake_minimum_required(VERSION 3.25)
project(vbc_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(vbc 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vbc::perception vbc::control)
