# Unit tests of spingrasp::protocol: both directions of the table's messages on real generated DDS
# structs, without DDS traffic (fast). The plan request/reply is tested with the daemon's clients in
# tests/services/ (plan_codec_test), which share its reference-scenario set-up.
spingrasp_test(protocol_table_codec_test SOURCES table_codec_test.cc DEPS spingrasp::protocol spingrasp::storage LABELS protocol)
