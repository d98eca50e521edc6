# A robot software of your own, built out of the bed's tree against its
# installed package:
#   cmake --install build --prefix ~/trailbed          # once, from the bed's checkout
#   cmake -S examples/cpp_tracker -B build-mine -DCMAKE_PREFIX_PATH=~/trailbed
#   cmake --build build-mine
#   trailbed run examples/cpp_tracker/colour_follower.yaml   # names build-mine/libcolour_follower.so
cmake_minimum_required(VERSION 3.22)
project(colour_follower LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(trailbed 0.1 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(nlohmann_json 3.10 REQUIRED)

add_library(colour_follower MODULE colour_follower.cpp)
target_link_libraries(colour_follower PRIVATE trailbed::robot_software opencv_imgproc nlohmann_json::nlohmann_json)
set_target_properties(colour_follower PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
