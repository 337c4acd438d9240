# A tiny host of the installed package: what docs/embedding.md ("Installing and find_package")
# tells a consumer to write. Built by tests/install/run_install_test.cmake against a fresh prefix.
cmake_minimum_required(VERSION 3.25)
project(lightshafts_consumer LANGUAGES CXX)

find_package(lightshafts 0.1 CONFIG REQUIRED)

# The test passes the prefix it installed into: the package must come from there, not from the
# build tree or a system copy.
if(DEFINED LIGHTSHAFTS_EXPECT_PREFIX)
  cmake_path(IS_PREFIX LIGHTSHAFTS_EXPECT_PREFIX "${lightshafts_DIR}" NORMALIZE from_prefix)
  if(NOT from_prefix)
    message(FATAL_ERROR "lightshafts was found at ${lightshafts_DIR}, not under ${LIGHTSHAFTS_EXPECT_PREFIX}")
  endif()
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lightshafts::engine)
