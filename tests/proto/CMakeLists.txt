# Tests of spingrasp::proto over real Cyclone DDS on loopback (deploy/cyclonedds-loopback.xml, a
# domain id per test process).
spingrasp_test(proto_dds_test SOURCES dds_test.cc test_support.cc DEPS spingrasp::proto TIMEOUT 120 LABELS dds)
spingrasp_test(proto_messages_test SOURCES messages_test.cc test_support.cc DEPS spingrasp::proto TIMEOUT 120 LABELS dds)
spingrasp_test(proto_validate_test SOURCES validate_test.cc test_support.cc DEPS spingrasp::proto)
spingrasp_test(proto_fork_test SOURCES fork_test.cc test_support.cc DEPS spingrasp::proto TIMEOUT 120 LABELS dds)
spingrasp_test(proto_id_control_test SOURCES id_control_test.cc DEPS spingrasp::proto)
