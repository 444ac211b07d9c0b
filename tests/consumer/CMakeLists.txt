# A separate project that uses the installed toolkit the way a studio's tool would.
cmake_minimum_required(VERSION 3.25)
project(cryptomatte_consumer LANGUAGES CXX)
find_package(cryptomatte CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE cryptomatte::core)
