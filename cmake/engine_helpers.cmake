# Helpers shared by every library, test and tool target.

# One place for warnings: -Wall -Wextra clean is a project rule.
function(engine_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wpedantic)
endfunction()

# engine_add_library(NAME core ALIAS engine::core SOURCES ... DEPS ... PRIVATE_DEPS ...)
# Public headers live in <folder>/include, private code in <folder>/src.
function(engine_add_library)
  cmake_parse_arguments(ARG "" "NAME;ALIAS" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SOURCES})
  add_library(${ARG_ALIAS} ALIAS ${ARG_NAME})
  target_include_directories(${ARG_NAME} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(${ARG_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  engine_set_warnings(${ARG_NAME})
endfunction()

# engine_add_test(NAME test_core SOURCES ... DEPS ... [LABELS slow;data] [TIMEOUT 300])
# One gtest executable per library; every TEST becomes a ctest test.
function(engine_add_test)
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    # a hang guard, not a timing: a test that takes 3 s alone took 20 s and more beside two other
    # jobs on the 2-core machine
    set(ARG_TIMEOUT 300)
  endif()
  if(ENGINE_SANITIZE)
    # sanitized code runs several times slower (20 times seen on a loaded 2-core machine): the
    # timeouts are hang guards, so they grow with it
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 5")
  endif()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} engine_test_support GTest::gtest_main GTest::gmock)
  engine_set_warnings(${ARG_NAME})
  set(_props TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    # gtest_discover_tests flattens list-valued PROPERTIES (LABELS "data;slow" became "data" and a
    # stray "slow" property), so several labels are joined into one, "data-slow": ctest's -L and
    # -LE take regular expressions, so -L slow, -L data and -LE slow all select it as expected.
    string(REPLACE ";" "-" _labels "${ARG_LABELS}")
    list(APPEND _props LABELS "${_labels}")
  endif()
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES ${_props})
endfunction()
