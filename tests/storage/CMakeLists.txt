# Tests of spingrasp::storage, on real SQLite files in a temporary directory and on :memory:.
foreach(test schema read_only read_only_dir lease commit crash lookup validation entry_file)
  spingrasp_test(storage_${test}_test
    SOURCES ${test}_test.cc test_support.cc
    DEPS spingrasp::storage SQLite::SQLite3
    LABELS storage)
endforeach()
