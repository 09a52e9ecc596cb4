# catkin_make builds this package with Cargo: the ROS nodes are Rust. This
# file runs scripts/build_ros.sh (cargo build with the `ros` feature, the
# nodes and the examples) and links the binaries into the devel space's
# lib/task_space_control/, where rosrun and roslaunch look for them:
#
#   mkdir -p ws/src && git clone <this repository> ws/src/task_space_control
#   cd ws && catkin_make
#   source devel/setup.bash
#   roslaunch task_space_control ur5.launch
#
# Options (catkin_make -DNAME=VALUE):
#
#   TSC_CARGO_PROFILE     the Cargo profile: release (default), or ci (the
#                         same code in about half the build time; what
#                         scripts/test.sh builds)
#   TSC_CARGO_FEATURES    Cargo features besides `ros` (for example mujoco, after
#                         scripts/install_mujoco.sh with MUJOCO_DYNAMIC_LINK_DIR
#                         set, and the library on LD_LIBRARY_PATH to run)
#   TSC_CARGO_TARGET_DIR  Cargo's target folder; default build/task_space_control/cargo
#                         of the workspace. It must be outside the package
#                         folder: roslaunch also searches the package folder
#                         for a node's executable and would find the build's
#                         copies there too.
#   CARGO                 the cargo program (default: on PATH, else
#                         $CARGO_HOME/bin or ~/.cargo/bin)
#
# Cargo runs in the package folder, so .cargo/config.toml applies: the
# message definitions come from ROSRUST_MSG_PATH alone, whatever
# CMAKE_PREFIX_PATH and ROS_PACKAGE_PATH a sourced workspace sets. Cargo
# decides what to rebuild: catkin_make with nothing changed takes seconds.
# Only the devel space is supported (no install rules).
cmake_minimum_required(VERSION 3.0.2)
project(task_space_control NONE)

find_package(catkin REQUIRED)
catkin_package()

find_program(CARGO cargo HINTS "$ENV{CARGO_HOME}/bin" "$ENV{HOME}/.cargo/bin")
if(NOT CARGO)
  message(FATAL_ERROR "task_space_control: cargo not found on PATH nor in ~/.cargo/bin: install Rust (https://rustup.rs) or give -DCARGO=/path/to/cargo")
endif()

set(TSC_CARGO_PROFILE release CACHE STRING "Cargo profile of the nodes (release or ci)")
set(TSC_CARGO_FEATURES "" CACHE STRING "Cargo features besides ros (for example mujoco)")
set(TSC_CARGO_TARGET_DIR "${CMAKE_CURRENT_BINARY_DIR}/cargo" CACHE PATH "Cargo's target folder, outside the package folder")

get_filename_component(_tsc_target "${TSC_CARGO_TARGET_DIR}" ABSOLUTE)
string(FIND "${_tsc_target}/" "${CMAKE_CURRENT_SOURCE_DIR}/" _tsc_inside)
if(_tsc_inside EQUAL 0)
  message(FATAL_ERROR "task_space_control: TSC_CARGO_TARGET_DIR ${_tsc_target} is inside the package folder ${CMAKE_CURRENT_SOURCE_DIR}: roslaunch would find two executables per node; give a folder outside it")
endif()

get_filename_component(_tsc_cargo_bin "${CARGO}" DIRECTORY)
set(_tsc_features)
if(NOT TSC_CARGO_FEATURES STREQUAL "")
  set(_tsc_features --features "${TSC_CARGO_FEATURES}")
endif()
add_custom_target(${PROJECT_NAME}_cargo ALL
  COMMAND ${CMAKE_COMMAND} -E env "CARGO_TARGET_DIR=${_tsc_target}" "PATH=${_tsc_cargo_bin}:$ENV{PATH}"
          "${CMAKE_CURRENT_SOURCE_DIR}/scripts/build_ros.sh" --profile "${TSC_CARGO_PROFILE}" ${_tsc_features} --devel "${CATKIN_DEVEL_PREFIX}"
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  COMMENT "task_space_control: cargo build (profile ${TSC_CARGO_PROFILE}, features ros ${TSC_CARGO_FEATURES}) into ${_tsc_target}, linked in ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}"
  VERBATIM
  USES_TERMINAL)
