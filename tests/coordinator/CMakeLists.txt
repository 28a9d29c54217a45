# Unit tests of spingrasp::coordinator (no DDS, in-memory SQLite). The processes over DDS are tested
# in tests/integration/; the messages the coordinator exchanges in tests/protocol/.
spingrasp_test(coordinator_grid_test SOURCES grid_test.cc DEPS spingrasp::coordinator LABELS coordinator)
spingrasp_test(coordinator_dispatcher_test SOURCES dispatcher_test.cc DEPS spingrasp::coordinator LABELS coordinator)
spingrasp_test(coordinator_prepare_table_test SOURCES prepare_table_test.cc DEPS spingrasp::coordinator LABELS coordinator)
spingrasp_test(coordinator_task_rows_test SOURCES task_rows_test.cc DEPS spingrasp::coordinator LABELS coordinator)

# Every entry file shipped with a scenario (scenarios/<name>/tables/*.json) was computed for it
# (spingrasp-table check exits 1 naming both hashes when the scenario changed and the file did not, 2
# when the file is missing). deploy/setup.sh run imports rim-top's protocol-dense-s10-seed5-mpf.json,
# so it is always checked.
set(main_job_entries "${PROJECT_SOURCE_DIR}/scenarios/rim-top/tables/protocol-dense-s10-seed5-mpf.json")
file(GLOB shipped_entry_files "${PROJECT_SOURCE_DIR}/scenarios/*/tables/*.json")
list(APPEND shipped_entry_files "${main_job_entries}")
list(REMOVE_DUPLICATES shipped_entry_files)
foreach(entry_file ${shipped_entry_files})
  get_filename_component(entry_name "${entry_file}" NAME_WE)
  get_filename_component(tables_dir "${entry_file}" DIRECTORY)
  get_filename_component(scenario_dir "${tables_dir}" DIRECTORY)
  get_filename_component(scenario_name "${scenario_dir}" NAME)
  add_test(NAME shipped_entries_match_scenario_${scenario_name}_${entry_name}
           COMMAND spingrasp-table check --file "${entry_file}" --scenario "${scenario_dir}/scenario.yaml")
  set_tests_properties(shipped_entries_match_scenario_${scenario_name}_${entry_name} PROPERTIES LABELS coordinator TIMEOUT 60)
endforeach()
