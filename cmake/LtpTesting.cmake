# ltp_add_gtest(<name> SOURCES <files...> [LIBS <targets...>] [LABELS <labels...>] [TIMEOUT <s>])
# A GoogleTest executable whose tests are registered one by one in ctest as <suite>.<test>.
find_package(GTest REQUIRED)
include(GoogleTest)

function(ltp_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${ARG_LIBS})
  ltp_project_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  # Labels go on the directory (ctest applies them to every test in it): gtest_discover_tests
  # passes PROPERTIES through generated scripts that split a label list, so "sim;can" would
  # arrive as the label "sim" alone. A directory's tests carry the union of its labels.
  set_property(DIRECTORY APPEND PROPERTY LABELS ${ARG_LABELS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()
