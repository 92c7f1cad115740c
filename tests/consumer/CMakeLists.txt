# A tiny downstream project: proves that an installed grantraj is usable through
# find_package(grantraj) and the grantraj::grantraj target.
cmake_minimum_required(VERSION 3.20)
project(grantraj_consumer LANGUAGES C CXX)
find_package(grantraj REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE grantraj::grantraj)
