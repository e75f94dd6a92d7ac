# A project of someone else's that builds against the installed toolkit:
# tests/consumer/check.sh installs it into a temporary prefix and builds
# this with CMAKE_PREFIX_PATH pointing there.
cmake_minimum_required(VERSION 3.22)
project(ident_consumer LANGUAGES CXX)

find_package(ident CONFIG REQUIRED)

add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE ident::ident)
