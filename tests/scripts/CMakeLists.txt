# The study analysis scripts (scripts/*.py, Python standard library only) on constructed inputs
# with known answers; python3 is installed by scripts/setup.sh.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME AnalysisScripts.KnownAnswers
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_analysis_scripts.py
                   ${PROJECT_SOURCE_DIR}/scripts $<TARGET_FILE:bedmix>)
  set_tests_properties(AnalysisScripts.KnownAnswers PROPERTIES LABELS unit TIMEOUT 120)
else()
  message(WARNING "python3 not found: the test of scripts/*.py is not registered (bash scripts/setup.sh installs it)")
endif()
