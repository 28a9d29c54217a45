# The docs' rules, checked by the suite so that they cannot drift: every figure section of
# docs/benchmarks.md names its date, its machine and a command whose program exists
# (bench/check_figures.py), and the checker itself refuses what it must (check_figures_test.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs_benchmarks_figures_test
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/bench/check_figures.py
                 --repo ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR})
add_test(NAME docs_check_figures_test
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_figures_test.py
                 ${PROJECT_SOURCE_DIR}/bench/check_figures.py)
set_tests_properties(docs_benchmarks_figures_test docs_check_figures_test PROPERTIES LABELS docs TIMEOUT 60)
