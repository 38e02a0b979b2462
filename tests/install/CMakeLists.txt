# A program built against an installed Caldera (tests/scripted/install.sh): only find_package.
cmake_minimum_required(VERSION 3.20)
project(CalderaConsumer LANGUAGES C CXX)
find_package(Caldera 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE Caldera::caldera)
