# app: the CLI (CLI11), configuration (toml++), the event loop and run outputs.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/app/version.h @ONLY)

# The trial pipeline (app/trial): the stages of one trial, below the commands and their run
# bookkeeping.
file(GLOB GRASPCUE_TRIAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/trial/*.cpp)
add_library(graspcue_trial STATIC ${GRASPCUE_TRIAL_SOURCES})
target_include_directories(graspcue_trial PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(graspcue_trial
  PUBLIC graspcue_core graspcue_physics graspcue_render graspcue_vision graspcue_learning
  PRIVATE graspcue_warnings)

# Library part of app: everything except main.cpp and the self-registering cmd_*.cpp files.
file(GLOB GRASPCUE_APP_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp)
add_library(graspcue_app STATIC command.cpp ${GRASPCUE_APP_LIB_SOURCES})
target_include_directories(graspcue_app PUBLIC ${PROJECT_SOURCE_DIR}
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(graspcue_app
  PUBLIC graspcue_core graspcue_trial CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE graspcue_warnings tomlplusplus::tomlplusplus)
foreach(lib graspcue_mesh graspcue_physics graspcue_render graspcue_vision graspcue_learning)
  if(TARGET ${lib})
    target_link_libraries(graspcue_app PUBLIC ${lib})
  endif()
endforeach()

file(GLOB GRASPCUE_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(graspcue main.cpp ${GRASPCUE_COMMAND_SOURCES})
target_link_libraries(graspcue PRIVATE graspcue_app graspcue_warnings Threads::Threads)

# The default experiment's TOML, embedded so the binary needs no files beside it.
file(READ ${PROJECT_SOURCE_DIR}/assets/default_experiment.toml GRASPCUE_DEFAULT_EXPERIMENT_TOML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/assets/default_experiment.toml)
configure_file(default_experiment.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/app/default_experiment.h
               @ONLY)
