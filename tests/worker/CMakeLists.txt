# Unit tests of the worker without DDS: the attempt state machine on synthetic steady-clock times
# (no sleeping, no timed assertions). The worker over DDS is tested in tests/integration/.
spingrasp_test(worker_attempt_test SOURCES attempt_test.cc DEPS spingrasp::worker LABELS worker)
