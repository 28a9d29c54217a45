# Unit tests of spingrasp::runtime: no DDS, no SQLite, no planner (fast).
# The main() helpers of every executable (exception -> exit code, parse errors).
spingrasp_test(runtime_cli_main_test SOURCES cli_main_test.cc DEPS spingrasp::runtime TIMEOUT 60)
# The strict YAML reader under the scenario and grid loaders.
spingrasp_test(runtime_strict_yaml_test SOURCES strict_yaml_test.cc DEPS spingrasp::strict_yaml TIMEOUT 60)
# An option with a fixed set of words that may be given alone (runtime/choice_option.h).
spingrasp_test(runtime_choice_option_test SOURCES choice_option_test.cc DEPS spingrasp::runtime TIMEOUT 60)
# Where a relative --scenario or --grid is found (runtime/data_files.h).
spingrasp_test(runtime_data_files_test SOURCES data_files_test.cc DEPS spingrasp::runtime TIMEOUT 60)
