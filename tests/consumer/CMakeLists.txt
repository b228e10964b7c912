# A downstream project that uses an installed flatquad. Built by the install_and_consume_package test.
cmake_minimum_required(VERSION 3.16)
project(flatquad_consumer CXX)
find_package(flatquad CONFIG REQUIRED COMPONENTS cvode)
add_executable(flatquad_consumer main.cpp)
target_link_libraries(flatquad_consumer PRIVATE flatquad::flatquad flatquad::cvode)
