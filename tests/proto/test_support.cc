// Test environment, sample messages and comparisons for the proto tests (see test_support.h).
#include "tests/proto/test_support.h"

#include <unistd.h>

#include <cstdlib>
#include <string>

#include "tests/support/dds_test_domain.h"

namespace spingrasp::dds::testing {

dds_domainid_t TestDomain() {
  static const dds_domainid_t domain = [] {
    const char* source_dir = std::getenv("SPINGRASP_SOURCE_DIR");
    const std::string root = source_dir != nullptr ? source_dir : ".";
    return static_cast<dds_domainid_t>(spingrasp::testing::UseLoopbackTestDomain(root + "/deploy/cyclonedds-loopback.xml"));
  }();
  return domain;
}

namespace {

// Distinct, exactly representable values, one per field in the order asked for.
class Values {
 public:
  explicit Values(uint64_t seed) : next_(static_cast<double>(seed) * 1000.0) {}
  double Next() { return next_ += 0.25; }
  int32_t NextInt() { return static_cast<int32_t>(Next() * 4); }
  std::string NextId(const char* prefix) { return std::string(prefix) + "-" + std::to_string(NextInt()); }

 private:
  double next_;
};

std::vector<double> Params(Values& v, uint32_t n) {
  std::vector<double> p(n);
  for (double& x : p) x = v.Next();
  return p;
}

#define EXPECT_FIELD(f) EXPECT_EQ(a.f, b.f) << #f
#define EXPECT_STRING(f) EXPECT_EQ(GetString(a.f), GetString(b.f)) << #f
#define EXPECT_SEQUENCE(f) EXPECT_EQ(ToVector(a.f), ToVector(b.f)) << #f
#define EXPECT_ARRAY(f)                                                            \
  for (size_t i = 0; i < sizeof(a.f) / sizeof(a.f[0]); ++i) EXPECT_EQ(a.f[i], b.f[i]) << #f "[" << i << "]"

}  // namespace

Owned<spingrasp_msg_ScenarioAnnouncement> MakeScenarioAnnouncement(uint64_t seed) {
  Values v(seed);
  Owned<spingrasp_msg_ScenarioAnnouncement> m;
  SetString(m->scenario_hash, v.NextId("hash"), "scenario_hash");
  SetString(m->name, v.NextId("scenario"), "name");
  SetString(m->content, "robot: 7dof\n# bundle " + v.NextId("content") + "\n" + std::string(2000, 'x'), "content");
  SetString(m->build_version, v.NextId("build"), "build_version");
  return m;
}

Owned<spingrasp_msg_WorkerStatus> MakeWorkerStatus(uint64_t seed) {
  Values v(seed);
  Owned<spingrasp_msg_WorkerStatus> m;
  SetString(m->worker_id, v.NextId("worker"), "worker_id");
  SetString(m->host, v.NextId("host"), "host");
  m->pid = v.NextInt();
  SetString(m->build_version, v.NextId("build"), "build_version");
  m->state = spingrasp_msg_WORKER_BUSY;
  m->table_id = v.NextInt();
  m->task_id = v.NextInt();
  m->attempt = v.NextInt();
  m->timestamp_unix_s = 1.7e9 + v.Next();
  m->tasks_done = static_cast<uint64_t>(v.NextInt());
  return m;
}

Owned<spingrasp_msg_WorkRequest> MakeWorkRequest(uint64_t seed) {
  Values v(seed);
  Owned<spingrasp_msg_WorkRequest> m;
  SetString(m->worker_id, v.NextId("worker"), "worker_id");
  SetString(m->build_version, v.NextId("build"), "build_version");
  SetScenarioHashes(*m, {v.NextId("hash"), v.NextId("hash"), v.NextId("hash")});
  m->timestamp_unix_s = 1.7e9 + v.Next();
  return m;
}

Owned<spingrasp_msg_TaskAssignment> MakeTaskAssignment(uint64_t seed) {
  Values v(seed);
  Owned<spingrasp_msg_TaskAssignment> m;
  SetString(m->worker_id, v.NextId("worker"), "worker_id");
  m->table_id = v.NextInt();
  m->task_id = v.NextInt();
  m->attempt = 1 + v.NextInt();
  m->phi1_deg = v.Next();
  m->phi2_deg = v.Next();
  m->phi3_deg = v.Next();
  m->spin_deg_s = -v.Next();
  m->n_starts = 100;
  m->seed = 0xfedcba9876543210ull ^ seed;
  SetString(m->scenario_hash, v.NextId("hash"), "scenario_hash");
  SetString(m->solver_options, R"({"max_iter": 300, "tol": 1e-6})", "solver_options");
  m->lease_deadline_unix_s = 1.7e9 + v.Next();
  SetString(m->build_version, v.NextId("build"), "build_version");
  m->attempt_timeout_s = 1.0 + v.Next();
  return m;
}

Owned<spingrasp_msg_TaskResult> MakeTaskResult(uint64_t seed, uint32_t n_starts, uint32_t n_params) {
  Values v(seed);
  Owned<spingrasp_msg_TaskResult> m;
  m->table_id = v.NextInt();
  m->task_id = v.NextInt();
  m->attempt = 1 + v.NextInt();
  SetString(m->worker_id, v.NextId("worker"), "worker_id");
  SetString(m->scenario_hash, v.NextId("hash"), "scenario_hash");
  SetString(m->build_version, v.NextId("build"), "build_version");
  m->elapsed_s = v.Next();
  SetString(m->error, "", "error");
  spingrasp_msg_StartOutcome* starts = ResizeSequence(m->starts, n_starts, "starts");
  for (uint32_t i = 0; i < n_starts; ++i) {
    spingrasp_msg_StartOutcome& s = starts[i];
    s.start_index = static_cast<int32_t>(i);
    s.seed = seed * 1000003u + i;
    s.approach_status = static_cast<spingrasp_msg_SolveStatus>(i % 5);
    s.stabilisation_status = static_cast<spingrasp_msg_SolveStatus>((i + 2) % 5);
    s.feasible = i % 3 == 0;
    s.gamma_energy = v.Next();
    s.gamma_margin = -v.Next();
    SetSequence(s.p1, Params(v, n_params), "p1");
    SetSequence(s.p3, Params(v, n_params), "p3");
    s.iterations_approach = v.NextInt();
    s.iterations_stabilisation = v.NextInt();
    s.time_s = v.Next();
    s.worst_violation = v.Next() * 1e-9;
    // Starts with and without a mating point in one result (a table frees it for every start or for
    // none, but the wire carries each start's own flag).
    s.has_mating_point = i % 2 == 1;
    if (s.has_mating_point) {
      s.mating_point_x = v.Next() * 1e-3;
      s.mating_point_z = -v.Next() * 1e-3;
    }
  }
  return m;
}

Owned<spingrasp_msg_ResultAck> MakeResultAck(uint64_t seed) {
  Values v(seed);
  Owned<spingrasp_msg_ResultAck> m;
  m->table_id = v.NextInt();
  m->task_id = v.NextInt();
  m->attempt = 1 + v.NextInt();
  SetString(m->worker_id, v.NextId("worker"), "worker_id");
  m->outcome = spingrasp_msg_ACK_DUPLICATE;
  SetString(m->message, v.NextId("already committed by attempt"), "message");
  return m;
}

Owned<spingrasp_msg_CoordinatorStatus> MakeCoordinatorStatus(uint64_t seed) {
  Values v(seed);
  Owned<spingrasp_msg_CoordinatorStatus> m;
  SetString(m->table_name, v.NextId("table"), "table_name");
  m->table_id = v.NextInt();
  m->done = v.NextInt();
  m->failed = v.NextInt();
  m->leased = v.NextInt();
  m->total = m->done + m->failed + m->leased + v.NextInt();
  m->rate_per_hour = v.Next();
  m->eta_s = v.Next();
  m->feasible_points = v.NextInt();
  m->duplicates = v.NextInt();
  m->workers = v.NextInt();
  m->timestamp_unix_s = 1.7e9 + v.Next();
  SetString(m->build_version, v.NextId("build"), "build_version");
  return m;
}

Owned<spingrasp_msg_PlanRequest> MakePlanRequest(uint64_t seed) {
  Values v(seed);
  Owned<spingrasp_msg_PlanRequest> m;
  SetString(m->client_id, v.NextId("client"), "client_id");
  SetString(m->request_id, v.NextId("request"), "request_id");
  m->protocol_version = spingrasp_msg_PLAN_PROTOCOL_VERSION;
  SetString(m->table_name, v.NextId("table"), "table_name");
  m->kind = spingrasp_msg_TARGET_QUATERNION;
  // A unit quaternion with exactly representable components.
  m->orientation_wxyz[0] = 0.5;
  m->orientation_wxyz[1] = -0.5;
  m->orientation_wxyz[2] = 0.5;
  m->orientation_wxyz[3] = 0.5;
  for (double& w : m->angular_velocity_rad_s) w = v.Next() * 1e-3;
  m->phi1_deg = v.Next();
  m->phi2_deg = v.Next();
  m->phi3_deg = v.Next();
  m->spin_deg_s = v.Next();
  m->epoch_unix_s = 1.7e9 + v.Next();
  m->prediction_window_s = 100;
  m->mode = spingrasp_msg_MODE_EXTENDED;
  m->time_budget_s = v.Next();
  m->deadline_unix_s = 1.7e9 + v.Next();
  return m;
}

Owned<spingrasp_msg_PlanReply> MakePlanReply(uint64_t seed, uint32_t n_samples, uint32_t n_params) {
  Values v(seed);
  Owned<spingrasp_msg_PlanReply> m;
  SetString(m->client_id, v.NextId("client"), "client_id");
  SetString(m->request_id, v.NextId("request"), "request_id");
  m->protocol_version = spingrasp_msg_PLAN_PROTOCOL_VERSION;
  m->status = spingrasp_msg_PLAN_SUCCESS;
  SetString(m->message, "validated", "message");
  m->epoch_unix_s = 1.7e9 + v.Next();
  m->request_key_known = true;
  for (double& k : m->request_key) k = v.Next();
  m->request_key_time_s = v.Next();
  m->grasp_time_s = v.Next();
  m->mating_point_x = v.Next();
  m->mating_point_z = -v.Next();
  SetSequence(m->p1, Params(v, n_params), "p1");
  SetSequence(m->p3, Params(v, n_params), "p3");
  spingrasp_msg_JointSample* samples = ResizeSequence(m->trajectory, n_samples, "trajectory");
  for (uint32_t i = 0; i < n_samples; ++i) {
    samples[i].t_s = 0.01 * i;
    for (double& x : samples[i].theta_rad) x = v.Next() * 1e-3;
    for (double& x : samples[i].theta_dot_rad_s) x = -v.Next() * 1e-4;
  }
  // One span over every sample (a success carries its phases).
  spingrasp_msg_PhaseSpan* span = ResizeSequence(m->phases, 1, "phases");
  span->phase = spingrasp_msg_PHASE_APPROACH;
  span->first_sample = 0;
  span->sample_count = static_cast<int32_t>(n_samples);
  span->start_s = 0.0;
  span->end_s = 0.01 * n_samples;
  m->gamma_energy = v.Next();
  m->gamma_margin = v.Next();
  m->min_signed_distance = v.Next() * 1e-2;
  m->worst_violation = v.Next() * 1e-9;
  m->entry_task_id = v.NextInt();
  m->entry_start_index = v.NextInt();
  for (double& k : m->entry_key) k = v.Next();
  m->lookup_s = v.Next() * 1e-4;
  m->solve_s = v.Next() * 1e-2;
  m->validation_s = v.Next() * 1e-3;
  m->entry_distance = v.Next();
  return m;
}

void ExpectEqual(const spingrasp_msg_ScenarioAnnouncement& a, const spingrasp_msg_ScenarioAnnouncement& b) {
  EXPECT_STRING(scenario_hash);
  EXPECT_STRING(name);
  EXPECT_STRING(content);
  EXPECT_STRING(build_version);
}

void ExpectEqual(const spingrasp_msg_WorkerStatus& a, const spingrasp_msg_WorkerStatus& b) {
  EXPECT_STRING(worker_id);
  EXPECT_STRING(host);
  EXPECT_FIELD(pid);
  EXPECT_STRING(build_version);
  EXPECT_FIELD(state);
  EXPECT_FIELD(table_id);
  EXPECT_FIELD(task_id);
  EXPECT_FIELD(attempt);
  EXPECT_FIELD(timestamp_unix_s);
  EXPECT_FIELD(tasks_done);
}

void ExpectEqual(const spingrasp_msg_WorkRequest& a, const spingrasp_msg_WorkRequest& b) {
  EXPECT_STRING(worker_id);
  EXPECT_STRING(build_version);
  EXPECT_EQ(GetScenarioHashes(a), GetScenarioHashes(b)) << "scenario_hashes";
  EXPECT_FIELD(timestamp_unix_s);
}

void ExpectEqual(const spingrasp_msg_TaskAssignment& a, const spingrasp_msg_TaskAssignment& b) {
  EXPECT_STRING(worker_id);
  EXPECT_FIELD(table_id);
  EXPECT_FIELD(task_id);
  EXPECT_FIELD(attempt);
  EXPECT_FIELD(phi1_deg);
  EXPECT_FIELD(phi2_deg);
  EXPECT_FIELD(phi3_deg);
  EXPECT_FIELD(spin_deg_s);
  EXPECT_FIELD(n_starts);
  EXPECT_FIELD(seed);
  EXPECT_STRING(scenario_hash);
  EXPECT_STRING(solver_options);
  EXPECT_FIELD(lease_deadline_unix_s);
  EXPECT_STRING(build_version);
  EXPECT_FIELD(attempt_timeout_s);
}

namespace {
void ExpectEqual(const spingrasp_msg_StartOutcome& a, const spingrasp_msg_StartOutcome& b) {
  EXPECT_FIELD(start_index);
  EXPECT_FIELD(seed);
  EXPECT_FIELD(approach_status);
  EXPECT_FIELD(stabilisation_status);
  EXPECT_FIELD(feasible);
  EXPECT_FIELD(gamma_energy);
  EXPECT_FIELD(gamma_margin);
  EXPECT_SEQUENCE(p1);
  EXPECT_SEQUENCE(p3);
  EXPECT_FIELD(iterations_approach);
  EXPECT_FIELD(iterations_stabilisation);
  EXPECT_FIELD(time_s);
  EXPECT_FIELD(worst_violation);
  EXPECT_FIELD(has_mating_point);
  EXPECT_FIELD(mating_point_x);
  EXPECT_FIELD(mating_point_z);
}

void ExpectEqual(const spingrasp_msg_JointSample& a, const spingrasp_msg_JointSample& b) {
  EXPECT_FIELD(t_s);
  EXPECT_ARRAY(theta_rad);
  EXPECT_ARRAY(theta_dot_rad_s);
}
}  // namespace

void ExpectEqual(const spingrasp_msg_TaskResult& a, const spingrasp_msg_TaskResult& b) {
  EXPECT_FIELD(table_id);
  EXPECT_FIELD(task_id);
  EXPECT_FIELD(attempt);
  EXPECT_STRING(worker_id);
  EXPECT_STRING(scenario_hash);
  EXPECT_STRING(build_version);
  EXPECT_FIELD(elapsed_s);
  EXPECT_STRING(error);
  ASSERT_EQ(a.starts._length, b.starts._length) << "starts";
  for (uint32_t i = 0; i < a.starts._length; ++i) {
    SCOPED_TRACE("starts[" + std::to_string(i) + "]");
    ExpectEqual(a.starts._buffer[i], b.starts._buffer[i]);
  }
}

void ExpectEqual(const spingrasp_msg_ResultAck& a, const spingrasp_msg_ResultAck& b) {
  EXPECT_FIELD(table_id);
  EXPECT_FIELD(task_id);
  EXPECT_FIELD(attempt);
  EXPECT_STRING(worker_id);
  EXPECT_FIELD(outcome);
  EXPECT_STRING(message);
}

void ExpectEqual(const spingrasp_msg_CoordinatorStatus& a, const spingrasp_msg_CoordinatorStatus& b) {
  EXPECT_STRING(table_name);
  EXPECT_FIELD(table_id);
  EXPECT_FIELD(done);
  EXPECT_FIELD(total);
  EXPECT_FIELD(failed);
  EXPECT_FIELD(leased);
  EXPECT_FIELD(rate_per_hour);
  EXPECT_FIELD(eta_s);
  EXPECT_FIELD(feasible_points);
  EXPECT_FIELD(duplicates);
  EXPECT_FIELD(workers);
  EXPECT_FIELD(timestamp_unix_s);
  EXPECT_STRING(build_version);
}

void ExpectEqual(const spingrasp_msg_PlanRequest& a, const spingrasp_msg_PlanRequest& b) {
  EXPECT_STRING(client_id);
  EXPECT_STRING(request_id);
  EXPECT_STRING(table_name);
  EXPECT_FIELD(protocol_version);
  EXPECT_FIELD(kind);
  EXPECT_ARRAY(orientation_wxyz);
  EXPECT_ARRAY(angular_velocity_rad_s);
  EXPECT_FIELD(phi1_deg);
  EXPECT_FIELD(phi2_deg);
  EXPECT_FIELD(phi3_deg);
  EXPECT_FIELD(spin_deg_s);
  EXPECT_FIELD(epoch_unix_s);
  EXPECT_FIELD(prediction_window_s);
  EXPECT_FIELD(mode);
  EXPECT_FIELD(time_budget_s);
  EXPECT_FIELD(deadline_unix_s);
}

void ExpectEqual(const spingrasp_msg_PlanReply& a, const spingrasp_msg_PlanReply& b) {
  EXPECT_STRING(client_id);
  EXPECT_STRING(request_id);
  EXPECT_FIELD(protocol_version);
  EXPECT_FIELD(status);
  EXPECT_STRING(message);
  EXPECT_FIELD(epoch_unix_s);
  EXPECT_FIELD(request_key_known);
  EXPECT_ARRAY(request_key);
  EXPECT_FIELD(request_key_time_s);
  EXPECT_FIELD(grasp_time_s);
  EXPECT_FIELD(mating_point_x);
  EXPECT_FIELD(mating_point_z);
  EXPECT_SEQUENCE(p1);
  EXPECT_SEQUENCE(p3);
  ASSERT_EQ(a.trajectory._length, b.trajectory._length) << "trajectory";
  for (uint32_t i = 0; i < a.trajectory._length; ++i) {
    SCOPED_TRACE("trajectory[" + std::to_string(i) + "]");
    ExpectEqual(a.trajectory._buffer[i], b.trajectory._buffer[i]);
  }
  EXPECT_FIELD(gamma_energy);
  EXPECT_FIELD(gamma_margin);
  EXPECT_FIELD(min_signed_distance);
  EXPECT_FIELD(worst_violation);
  EXPECT_FIELD(entry_task_id);
  EXPECT_FIELD(entry_start_index);
  EXPECT_ARRAY(entry_key);
  EXPECT_FIELD(lookup_s);
  EXPECT_FIELD(solve_s);
  EXPECT_FIELD(validation_s);
  EXPECT_FIELD(entry_distance);
}

}  // namespace spingrasp::dds::testing
