# spingrasp::plan_service: what the planning daemon and its clients share (table loading, request
# checks, message conversions, the re-check of a returned plan, the DDS client).
spingrasp_library(plan_service
  SOURCES plan_service.cc plan_client.cc
  DEPS spingrasp::protocol spingrasp::lookup spingrasp::proto spingrasp::storage spingrasp::model spingrasp::runtime)
# spingrasp::csv_table: the reader of the CSV files the clients read back (trajectory files, trials).
spingrasp_library(csv_table SOURCES csv_table.cc)
