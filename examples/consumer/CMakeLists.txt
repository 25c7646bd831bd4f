# An outside project using the installed package:
#   cmake -S examples/consumer -B B -DCMAKE_PREFIX_PATH=<prefix> && cmake --build B
cmake_minimum_required(VERSION 3.25)
project(wristcompass_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(WristCompass 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE WristCompass::wristcompass)
