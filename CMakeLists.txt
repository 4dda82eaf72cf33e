cmake_minimum_required(VERSION 3.22)
project(brickkit VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BRICKKIT_BUILD_TESTS "Build the googletest suites" ON)
option(BRICKKIT_BUILD_BENCH "Build brickkit_bench (Google Benchmark)" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-deprecated-enum-enum-conversion)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(urdfdom REQUIRED)
find_package(mujoco REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# Where the models and scenes live; binaries fall back to it when run from the build tree.
set(BRICKKIT_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# One static library per module in src/; sources are picked up by glob so that adding a file
# needs no build-file edit. Module dependencies are declared here, in one place.
function(brickkit_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB _srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp")
  if(NOT _srcs)  # a module with no sources yet: headers only
    add_library(brickkit_${name} INTERFACE)
    target_include_directories(brickkit_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(brickkit_${name} INTERFACE ${M_DEPS})
    return()
  endif()
  add_library(brickkit_${name} STATIC ${_srcs})
  target_include_directories(brickkit_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(brickkit_${name} PUBLIC ${M_DEPS})
  target_compile_definitions(brickkit_${name} PRIVATE
                             BRICKKIT_SOURCE_DIR="${BRICKKIT_SOURCE_DIR}")
endfunction()

brickkit_module(core DEPS Eigen3::Eigen ${OpenCV_LIBS} yaml-cpp nlohmann_json::nlohmann_json)
brickkit_module(kinematics DEPS brickkit_core ${urdfdom_LIBRARIES})
target_include_directories(brickkit_kinematics PUBLIC ${urdfdom_INCLUDE_DIRS})
brickkit_module(motion DEPS brickkit_kinematics)
brickkit_module(perception DEPS brickkit_core)
# The colour table's build loops vectorise only when sqrt need not set errno (it is never given
# a negative number there) and when floating-point exceptions are not watched (nothing reads
# them), so that GCC may compute both sides of a select. Neither changes a result.
set_source_files_properties(src/perception/colour_lut.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math")
# ChArUco boards and camera calibration (OpenCV's aruco, from Debian's libopencv-contrib-dev).
brickkit_module(calibration DEPS brickkit_kinematics opencv_aruco opencv_calib3d)
brickkit_module(sim DEPS brickkit_motion brickkit_calibration mujoco::mujoco PkgConfig::OSMESA)
brickkit_module(backend DEPS brickkit_sim)
brickkit_module(control DEPS brickkit_backend brickkit_perception)
brickkit_module(cli DEPS brickkit_control brickkit_hw brickkit_backend brickkit_perception brickkit_motion)
target_include_directories(brickkit_cli INTERFACE ${OpenCV_INCLUDE_DIRS})  # INTERFACE: valid while cli has no sources

# --- Hardware backend (src/hw/): the libfranka-free core and the OpenCV camera build everywhere;
# src/hw/franka/*.cpp (FrankaArm, FrankaGripper over libfranka) only with BRICKKIT_WITH_FRANKA,
# which is ON when libfranka's CMake package is found. brickkit_hw then defines
# BRICKKIT_HAVE_FRANKA=1 (read only by src/hw/franka_backend.cpp).
find_package(Franka QUIET)
option(BRICKKIT_WITH_FRANKA "Build the libfranka arm and gripper (needs libfranka)" ${Franka_FOUND})
if(NOT TARGET opencv_videoio)
  message(FATAL_ERROR "OpenCV's videoio module is needed by src/hw (OpenCvCamera)")
endif()
brickkit_module(hw DEPS brickkit_motion opencv_videoio)
if(BRICKKIT_WITH_FRANKA)
  if(NOT Franka_FOUND)
    message(FATAL_ERROR "BRICKKIT_WITH_FRANKA=ON but libfranka was not found (set Franka_DIR)")
  endif()
  file(GLOB _franka_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/hw/franka/*.cpp")
  target_sources(brickkit_hw PRIVATE ${_franka_srcs})
  target_link_libraries(brickkit_hw PUBLIC Franka::Franka)
  target_compile_definitions(brickkit_hw PRIVATE BRICKKIT_HAVE_FRANKA=1)
endif()
# --- end of the hardware backend block

# The live viewer of `brickkit run --view` (src/cli/viewer.cpp) needs GLFW; without it --view
# says so and exits 2.
find_package(glfw3 3.3 CONFIG QUIET)
if(glfw3_FOUND)
  target_link_libraries(brickkit_cli PRIVATE glfw)
  target_compile_definitions(brickkit_cli PRIVATE BRICKKIT_HAVE_GLFW=1)
  message(STATUS "brickkit: GLFW found, run --view enabled")
else()
  message(STATUS "brickkit: GLFW not found, run --view disabled")
endif()

add_executable(brickkit src/main.cpp)
target_link_libraries(brickkit PRIVATE brickkit_cli)

if(BRICKKIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test binary per module folder in tests/, every TEST registered with ctest.
  function(brickkit_tests name)
    file(GLOB _srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/${name}/*_test.cpp")
    if(NOT _srcs)
      return()
    endif()
    add_executable(${name}_test ${_srcs})
    target_link_libraries(${name}_test PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
    target_include_directories(${name}_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests
                                                    ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_compile_definitions(${name}_test PRIVATE
      BRICKKIT_SOURCE_DIR="${BRICKKIT_SOURCE_DIR}"
      BRICKKIT_BINARY="$<TARGET_FILE:brickkit>")
    add_dependencies(${name}_test brickkit)
    gtest_discover_tests(${name}_test WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                         DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endfunction()
  brickkit_tests(core brickkit_core)
  brickkit_tests(kinematics brickkit_kinematics brickkit_sim)
  brickkit_tests(perception brickkit_perception brickkit_sim)
  brickkit_tests(motion brickkit_motion brickkit_sim)
  brickkit_tests(sim brickkit_sim brickkit_kinematics)
  brickkit_tests(calibration brickkit_calibration brickkit_sim)
  brickkit_tests(hw brickkit_hw)  # hardware backend: tests named Franka*/Hw*
  brickkit_tests(backend brickkit_backend)
  brickkit_tests(control brickkit_control)
  brickkit_tests(cli brickkit_cli)
  if(glfw3_FOUND AND TARGET cli_test)
    target_compile_definitions(cli_test PRIVATE BRICKKIT_HAVE_GLFW=1)
  endif()
endif()

if(BRICKKIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  # KDL is the IK peer in the benchmarks. kdl_parser's CMake package pulls in ROS's ament
  # tooling, so the library and header are found directly.
  find_package(orocos_kdl QUIET)
  find_library(KDL_PARSER_LIBRARY kdl_parser)
  find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp)
  file(GLOB _bench CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp")
  if(_bench)
    add_executable(brickkit_bench ${_bench})
    target_link_libraries(brickkit_bench PRIVATE brickkit_cli benchmark::benchmark)
    target_compile_definitions(brickkit_bench PRIVATE BRICKKIT_SOURCE_DIR="${BRICKKIT_SOURCE_DIR}")
    # The colour table's build is timed on its own (perception/colour_lut.hpp, a private header).
    target_include_directories(brickkit_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    if(orocos_kdl_FOUND AND KDL_PARSER_LIBRARY AND KDL_PARSER_INCLUDE_DIR)
      target_link_libraries(brickkit_bench PRIVATE ${orocos_kdl_LIBRARIES} ${KDL_PARSER_LIBRARY})
      target_include_directories(brickkit_bench PRIVATE ${orocos_kdl_INCLUDE_DIRS}
                                                        ${KDL_PARSER_INCLUDE_DIR})
      target_compile_definitions(brickkit_bench PRIVATE BRICKKIT_HAVE_KDL=1)
    endif()
  endif()
endif()
