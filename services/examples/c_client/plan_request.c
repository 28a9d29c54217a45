/* A client of spingrasp-daemon in plain C, written against Cyclone DDS's C API and the C types that
 * idlc generates from proto/spingrasp.idl, and nothing else of this repository: the example of
 * docs/client-protocol.md. It sends one PlanRequest and prints the reply's status, grasp time and
 * a few figures as "name: value" lines.
 *
 *   spingrasp-c-client --domain 7 --table NAME [--key-at-grasp [--send-key]] PHI1 PHI2 PHI3 SPIN
 *
 * PHI1..3 [deg] and SPIN [deg/s] are the Target's Cardan angles and spin rate at the request's
 * epoch, or with --key-at-grasp the table's key at the paper-mode grasp time (12.5 s after the
 * epoch for the reference scenario), which the client turns into the epoch state it sends as a
 * quaternion and an angular velocity (docs/client-protocol.md, "The target state"), or with
 * --send-key sends as it is (kind TARGET_KEY_AT_GRASP, the daemon converts it).
 *
 * Exit codes: 0 a success reply, 1 any other reply, 2 a usage error, 3 no reply in time or DDS
 * failed. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, getpid */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dds/dds.h"
#include "proto/plan_v1.h" /* only to recognise a daemon of protocol version 1 */
#include "proto/spingrasp.h"

#define EXIT_NOT_SUCCESS 1
#define EXIT_USAGE 2
#define EXIT_NO_REPLY 3

static const double kPi = 3.14159265358979323846;

/* ---- the Cardan convention ------------------------------------------------------------------ */

typedef struct {
  double m[3][3];
} Rotation;

static Rotation Multiply(const Rotation* a, const Rotation* b) {
  Rotation r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      r.m[i][j] = 0.0;
      for (int k = 0; k < 3; ++k) r.m[i][j] += a->m[i][k] * b->m[k][j];
    }
  return r;
}

/* Rotation about axis 0 (x), 1 (y) or 2 (z) by `angle` [rad]. */
static Rotation AxisRotation(int axis, double angle) {
  Rotation r;
  memset(&r, 0, sizeof r);
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  const double c = cos(angle), s = sin(angle);
  r.m[axis][axis] = 1.0;
  r.m[a][a] = c;
  r.m[a][b] = -s;
  r.m[b][a] = s;
  r.m[b][b] = c;
  return r;
}

static Rotation FromQuaternion(const double q[4]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Rotation r = {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                 {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                 {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
  return r;
}

/* The unit quaternion (w >= 0) of a rotation matrix (Shepperd's method). */
static void ToQuaternion(const Rotation* r, double q[4]) {
  const double (*m)[3] = r->m;
  const double trace = m[0][0] + m[1][1] + m[2][2];
  if (trace > 0) {
    const double s = 2.0 * sqrt(1.0 + trace);
    q[0] = 0.25 * s;
    q[1] = (m[2][1] - m[1][2]) / s;
    q[2] = (m[0][2] - m[2][0]) / s;
    q[3] = (m[1][0] - m[0][1]) / s;
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const double s = 2.0 * sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]);
    q[0] = (m[2][1] - m[1][2]) / s;
    q[1] = 0.25 * s;
    q[2] = (m[0][1] + m[1][0]) / s;
    q[3] = (m[0][2] + m[2][0]) / s;
  } else if (m[1][1] > m[2][2]) {
    const double s = 2.0 * sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]);
    q[0] = (m[0][2] - m[2][0]) / s;
    q[1] = (m[0][1] + m[1][0]) / s;
    q[2] = 0.25 * s;
    q[3] = (m[1][2] + m[2][1]) / s;
  } else {
    const double s = 2.0 * sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]);
    q[0] = (m[1][0] - m[0][1]) / s;
    q[1] = (m[0][2] + m[2][0]) / s;
    q[2] = (m[1][2] + m[2][1]) / s;
    q[3] = 0.25 * s;
  }
  if (q[0] < 0)
    for (int i = 0; i < 4; ++i) q[i] = -q[i];
}

/* R_pre: the minimal rotation taking the grasp point's direction u = p_TG / |p_TG| (Target axes)
 * onto -x, as the half-angle quaternion (1 - u_x, 0, -u_z, u_y), normalised. */
static Rotation PreRotation(const double p_TG[3]) {
  const double r = sqrt(p_TG[0] * p_TG[0] + p_TG[1] * p_TG[1] + p_TG[2] * p_TG[2]);
  const double u[3] = {p_TG[0] / r, p_TG[1] / r, p_TG[2] / r};
  if (u[1] == 0.0 && u[2] == 0.0 && u[0] > 0.0) return AxisRotation(2, kPi);
  const double s2 = u[1] * u[1] + u[2] * u[2];
  double q[4] = {u[0] > 0.0 ? s2 / (1.0 + u[0]) : 1.0 - u[0], 0.0, -u[2], u[1]};
  const double n = sqrt(q[0] * q[0] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i) q[i] /= n;
  return FromQuaternion(q);
}

/* The epoch state of a key at the grasp time: R_OT(t_grasp) = Rz(phi1) Ry(phi2) Rx(phi3) R_pre,
 * and the Target spins about its body z axis (the reference Target's major axis) at `spin`, so
 * R_OT(0) = R_OT(t_grasp) Rz(-spin t_grasp) and omega_O = R_OT(0) (0, 0, spin). */
static void EpochStateOfKey(const double phi_deg[3], double spin_deg_s, double grasp_time_s, const double p_TG[3],
                            double q_wxyz[4], double omega_O[3]) {
  const double d = kPi / 180.0;
  const Rotation rz = AxisRotation(2, phi_deg[0] * d), ry = AxisRotation(1, phi_deg[1] * d),
                 rx = AxisRotation(0, phi_deg[2] * d), pre = PreRotation(p_TG);
  const Rotation zy = Multiply(&rz, &ry), zyx = Multiply(&zy, &rx);
  const Rotation at_grasp = Multiply(&zyx, &pre);
  const Rotation back = AxisRotation(2, -spin_deg_s * d * grasp_time_s);
  const Rotation at_epoch = Multiply(&at_grasp, &back);
  ToQuaternion(&at_epoch, q_wxyz);
  for (int i = 0; i < 3; ++i) omega_O[i] = at_epoch.m[i][2] * spin_deg_s * d;
}

/* ---- the command line ----------------------------------------------------------------------- */

typedef struct {
  int domain;
  const char* table;
  char client_id[spingrasp_msg_MAX_ID_LENGTH + 1];
  char request_id[spingrasp_msg_MAX_ID_LENGTH + 1];
  int key_at_grasp;
  int send_key;
  double grasp_time_s;
  double p_TG[3];
  int extended;
  double epoch_unix_s; /* 0: now */
  double budget_s, deadline_s, window_s, timeout_s, resend_s;
  double state[4];
} Options;

static void Usage(FILE* out) {
  fprintf(out,
          "usage: spingrasp-c-client --table NAME [options] PHI1 PHI2 PHI3 SPIN\n"
          "  PHI1 PHI2 PHI3 [deg], SPIN [deg/s]: the Target's Cardan angles and spin rate at the epoch\n"
          "  --key-at-grasp        the four numbers are the key at the paper-mode grasp time instead\n"
          "  --send-key            with --key-at-grasp: send the key itself (kind TARGET_KEY_AT_GRASP)\n"
          "  --grasp-time S        its grasp time after the epoch (default 12.5, the reference scenario)\n"
          "  --grasp-point X Y Z   the grasp point p_TG in Target axes [m] (default -0.62 0.35 0)\n"
          "  --domain N            DDS domain id (default 0)\n"
          "  --client-id ID        default c-client-<pid>\n"
          "  --request-id ID       default r<unix ms>\n"
          "  --mode paper|extended default paper\n"
          "  --epoch UNIX_S        the state's time (default now; the same request sent again needs the same)\n"
          "  --budget S            planning time budget (default 5)\n"
          "  --deadline S          the reply is useless this many seconds after the epoch (default budget + 5)\n"
          "  --window S            prediction window (default 100)\n"
          "  --timeout S           give up waiting after this many seconds (default deadline + 5)\n"
          "  --resend S            re-send the request every this many seconds (default 2)\n");
}

static int ParseNumber(const char* text, const char* what, double* out) {
  char* end = NULL;
  const double v = strtod(text, &end);
  if (end == text || *end != '\0' || !isfinite(v)) {
    fprintf(stderr, "spingrasp-c-client: %s: '%s' is not a finite number\n", what, text);
    return 0;
  }
  *out = v;
  return 1;
}

static int ParseId(const char* text, const char* what, char* out) {
  if (strlen(text) == 0 || strlen(text) > spingrasp_msg_MAX_ID_LENGTH) {
    fprintf(stderr, "spingrasp-c-client: %s: 1 to %d bytes, got %zu\n", what, (int)spingrasp_msg_MAX_ID_LENGTH,
            strlen(text));
    return 0;
  }
  strcpy(out, text);
  return 1;
}

static double UnixNow(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* 1 when the options are usable; prints why not otherwise. */
static int ParseOptions(int argc, char** argv, Options* o) {
  memset(o, 0, sizeof *o);
  o->grasp_time_s = 12.5;
  o->p_TG[0] = -0.62;
  o->p_TG[1] = 0.35;
  o->budget_s = 5.0;
  o->deadline_s = -1.0;
  o->window_s = 100.0;
  o->timeout_s = -1.0;
  o->resend_s = 2.0;
  snprintf(o->client_id, sizeof o->client_id, "c-client-%ld", (long)getpid());
  snprintf(o->request_id, sizeof o->request_id, "r%lld", (long long)(UnixNow() * 1000.0));
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const int has_value = i + 1 < argc;
    double v = 0;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      Usage(stdout);
      exit(0);
    } else if (strcmp(a, "--key-at-grasp") == 0) {
      o->key_at_grasp = 1;
    } else if (strcmp(a, "--send-key") == 0) {
      o->send_key = 1;
    } else if (strcmp(a, "--grasp-point") == 0 && i + 3 < argc) {
      for (int k = 0; k < 3; ++k)
        if (!ParseNumber(argv[++i], "--grasp-point", &o->p_TG[k])) return 0;
      if (o->p_TG[0] == 0 && o->p_TG[1] == 0 && o->p_TG[2] == 0) {
        fprintf(stderr, "spingrasp-c-client: --grasp-point: the grasp point must not be the centre of mass\n");
        return 0;
      }
    } else if (strcmp(a, "--table") == 0 && has_value) {
      o->table = argv[++i];
      if (strlen(o->table) > spingrasp_msg_MAX_ID_LENGTH) {
        fprintf(stderr, "spingrasp-c-client: --table: at most %d bytes\n", (int)spingrasp_msg_MAX_ID_LENGTH);
        return 0;
      }
    } else if (strcmp(a, "--client-id") == 0 && has_value) {
      if (!ParseId(argv[++i], "--client-id", o->client_id)) return 0;
    } else if (strcmp(a, "--request-id") == 0 && has_value) {
      if (!ParseId(argv[++i], "--request-id", o->request_id)) return 0;
    } else if (strcmp(a, "--mode") == 0 && has_value) {
      const char* m = argv[++i];
      if (strcmp(m, "paper") != 0 && strcmp(m, "extended") != 0) {
        fprintf(stderr, "spingrasp-c-client: --mode: paper or extended, got '%s'\n", m);
        return 0;
      }
      o->extended = strcmp(m, "extended") == 0;
    } else if (strcmp(a, "--domain") == 0 && has_value) {
      if (!ParseNumber(argv[++i], "--domain", &v)) return 0;
      if (v < 0 || v > 232 || v != floor(v)) {
        fprintf(stderr, "spingrasp-c-client: --domain: a whole number in [0, 232], got %s\n", argv[i]);
        return 0;
      }
      o->domain = (int)v;
    } else if ((strcmp(a, "--epoch") == 0 || strcmp(a, "--grasp-time") == 0 || strcmp(a, "--budget") == 0 || strcmp(a, "--deadline") == 0 ||
                strcmp(a, "--window") == 0 || strcmp(a, "--timeout") == 0 || strcmp(a, "--resend") == 0) &&
               has_value) {
      if (!ParseNumber(argv[++i], a, &v)) return 0;
      if (!(v > 0)) {
        fprintf(stderr, "spingrasp-c-client: %s: must be positive, got %s\n", a, argv[i]);
        return 0;
      }
      if (strcmp(a, "--epoch") == 0) o->epoch_unix_s = v;
      if (strcmp(a, "--grasp-time") == 0) o->grasp_time_s = v;
      if (strcmp(a, "--budget") == 0) o->budget_s = v;
      if (strcmp(a, "--deadline") == 0) o->deadline_s = v;
      if (strcmp(a, "--window") == 0) o->window_s = v;
      if (strcmp(a, "--timeout") == 0) o->timeout_s = v;
      if (strcmp(a, "--resend") == 0) o->resend_s = v;
    } else if (a[0] == '-' && a[1] == '-') {
      fprintf(stderr, "spingrasp-c-client: unknown option or missing value: %s\n", a);
      return 0;
    } else if (positional < 4) {
      static const char* const names[4] = {"PHI1", "PHI2", "PHI3", "SPIN"};
      if (!ParseNumber(a, names[positional], &o->state[positional])) return 0;
      ++positional;
    } else {
      fprintf(stderr, "spingrasp-c-client: more than four numbers: %s\n", a);
      return 0;
    }
  }
  if (o->table == NULL) {
    fprintf(stderr, "spingrasp-c-client: --table is required\n");
    return 0;
  }
  if (positional != 4) {
    fprintf(stderr, "spingrasp-c-client: give PHI1 PHI2 PHI3 SPIN (%d of 4 given)\n", positional);
    return 0;
  }
  if (o->send_key && !o->key_at_grasp) {
    fprintf(stderr, "spingrasp-c-client: --send-key needs --key-at-grasp\n");
    return 0;
  }
  if (o->deadline_s <= 0) o->deadline_s = o->budget_s + 5.0;
  if (o->timeout_s <= 0) o->timeout_s = o->deadline_s + 5.0;
  return 1;
}

/* ---- DDS ------------------------------------------------------------------------------------ */

/* The QoS of both topics' readers and writers (proto/messages.h): reliable, volatile, keep-last 1. */
static dds_qos_t* PlanQos(void) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  return qos;
}

static int Fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "spingrasp-c-client: %s failed: %s\n", what, dds_strretcode(rc));
  return EXIT_NO_REPLY;
}

static const char* StatusName(spingrasp_msg_PlanStatus status) {
  switch (status) {
    case spingrasp_msg_PLAN_STATUS_UNKNOWN: return "unknown";
    case spingrasp_msg_PLAN_SUCCESS: return "success";
    case spingrasp_msg_PLAN_INFEASIBLE: return "infeasible";
    case spingrasp_msg_PLAN_NO_ENTRY: return "no-entry";
    case spingrasp_msg_PLAN_BAD_REQUEST: return "bad-request";
    case spingrasp_msg_PLAN_DEADLINE: return "deadline";
    case spingrasp_msg_PLAN_INTERNAL_ERROR: return "internal-error";
  }
  return "unknown";
}

static const char* PhaseName(spingrasp_msg_PlanPhase phase) {
  switch (phase) {
    case spingrasp_msg_PHASE_APPROACH: return "approach";
    case spingrasp_msg_PHASE_TRACKING: return "tracking";
    case spingrasp_msg_PHASE_STABILISATION: return "stabilisation";
    default: return "unknown";
  }
}

static void PrintReply(const spingrasp_msg_PlanReply* r, double round_trip_s) {
  printf("status: %s (%d)\n", StatusName(r->status), (int)r->status);
  printf("message: %s\n", r->message != NULL ? r->message : "");
  printf("round_trip_s: %.3f\n", round_trip_s);
  printf("epoch_unix_s: %.6f\n", r->epoch_unix_s);
  /* The request's key at the paper-mode grasp time, as the daemon read the state (every status). */
  if (r->request_key_known)
    printf("request_key: %.9f %.9f %.9f %.9f at %.6f\n", r->request_key[0], r->request_key[1], r->request_key[2],
           r->request_key[3], r->request_key_time_s);
  else
    printf("request_key: unknown\n");
  /* Every status: the look-up distance to the entry used (for no-entry the nearest); -1: none. */
  printf("entry_distance: %.6g\n", r->entry_distance);
  if (r->status != spingrasp_msg_PLAN_SUCCESS) return;
  printf("grasp_time_s: %.6f\n", r->grasp_time_s);
  printf("entry: task %lld start %d key %.6g %.6g %.6g %.6g\n", (long long)r->entry_task_id,
         (int)r->entry_start_index, r->entry_key[0], r->entry_key[1], r->entry_key[2], r->entry_key[3]);
  printf("mating_point_m: %.6f %.6f\n", r->mating_point_x, r->mating_point_z);
  printf("gamma_energy: %.6g\n", r->gamma_energy);
  printf("min_signed_distance_m: %.6f\n", r->min_signed_distance);
  printf("params: p1 %u p3 %u\n", (unsigned)r->p1._length, (unsigned)r->p3._length);
  printf("solve_s: %.3f\n", r->solve_s);
  const uint32_t n = r->trajectory._length;
  printf("trajectory_samples: %u\n", (unsigned)n);
  for (uint32_t i = 0; i < r->phases._length; ++i) {
    const spingrasp_msg_PhaseSpan* p = &r->phases._buffer[i];
    printf("phase: %s %.6f %.6f %d %d\n", PhaseName(p->phase), p->start_s, p->end_s, (int)p->first_sample,
           (int)p->sample_count);
  }
  if (n > 0) {
    const spingrasp_msg_JointSample* first = &r->trajectory._buffer[0];
    const spingrasp_msg_JointSample* last = &r->trajectory._buffer[n - 1];
    printf("trajectory_t_s: %.6f %.6f\n", first->t_s, last->t_s);
    printf("theta_at_grasp_rad:");
    for (uint32_t i = 0; i < n; ++i) {
      if (r->trajectory._buffer[i].t_s >= r->grasp_time_s - 1e-9) {
        for (int j = 0; j < spingrasp_msg_NUM_JOINTS; ++j) printf(" %.6f", r->trajectory._buffer[i].theta_rad[j]);
        break;
      }
    }
    printf("\n");
  }
}

/* Takes what the reply reader holds into `sample` (allocated by the caller, so no loan to return);
 * 1 when one of them is this request's reply, which is then what `sample` holds. */
static int TakeReply(dds_entity_t reader, const Options* o, spingrasp_msg_PlanReply* sample) {
  while (1) {
    void* samples[1] = {sample};
    dds_sample_info_t info;
    if (dds_take(reader, samples, &info, 1, 1) <= 0) return 0;
    /* After each reply the daemon unregisters its instance: that arrives as a sample without data
     * (valid_data false, only the key fields set; status 0 is PLAN_STATUS_UNKNOWN and
     * protocol_version 0, so it could not pass for a plan). The reader is in this client's reply
     * partition, so it holds only this client's replies: keep the one to this request. */
    if (info.valid_data && strcmp(sample->client_id, o->client_id) == 0 &&
        strcmp(sample->request_id, o->request_id) == 0)
      return 1;
  }
}

int main(int argc, char** argv) {
  Options o;
  if (!ParseOptions(argc, argv, &o)) {
    Usage(stderr);
    return EXIT_USAGE;
  }

  spingrasp_msg_PlanRequest request;
  memset(&request, 0, sizeof request);
  strcpy(request.client_id, o.client_id);
  strcpy(request.request_id, o.request_id);
  strcpy(request.table_name, o.table);
  request.protocol_version = spingrasp_msg_PLAN_PROTOCOL_VERSION;
  request.mode = o.extended ? spingrasp_msg_MODE_EXTENDED : spingrasp_msg_MODE_PAPER;
  request.epoch_unix_s = o.epoch_unix_s > 0 ? o.epoch_unix_s : UnixNow();
  request.prediction_window_s = o.window_s;
  request.time_budget_s = o.budget_s;
  request.deadline_unix_s = request.epoch_unix_s + o.deadline_s;
  request.orientation_wxyz[0] = 1.0;
  if (o.key_at_grasp && o.send_key) {
    request.kind = spingrasp_msg_TARGET_KEY_AT_GRASP;
    request.phi1_deg = o.state[0];
    request.phi2_deg = o.state[1];
    request.phi3_deg = o.state[2];
    request.spin_deg_s = o.state[3];
    request.key_grasp_time_s = o.grasp_time_s;
  } else if (o.key_at_grasp) {
    request.kind = spingrasp_msg_TARGET_QUATERNION;
    EpochStateOfKey(o.state, o.state[3], o.grasp_time_s, o.p_TG, request.orientation_wxyz,
                    request.angular_velocity_rad_s);
    printf("request_quaternion_wxyz: %.12f %.12f %.12f %.12f\n", request.orientation_wxyz[0],
           request.orientation_wxyz[1], request.orientation_wxyz[2], request.orientation_wxyz[3]);
    printf("request_omega_rad_s: %.12f %.12f %.12f\n", request.angular_velocity_rad_s[0],
           request.angular_velocity_rad_s[1], request.angular_velocity_rad_s[2]);
  } else {
    request.kind = spingrasp_msg_TARGET_CARDAN;
    request.phi1_deg = o.state[0];
    request.phi2_deg = o.state[1];
    request.phi3_deg = o.state[2];
    request.spin_deg_s = o.state[3];
  }
  printf("request: %s/%s table %s\n", o.client_id, o.request_id, o.table);
  fflush(stdout);

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)o.domain, NULL, NULL);
  if (participant < 0) return Fail("dds_create_participant", participant);
  int rc = EXIT_NO_REPLY;
  dds_qos_t* qos = PlanQos();
  const dds_entity_t request_topic =
      dds_create_topic(participant, &spingrasp_msg_PlanRequest_desc, "spingrasp_PlanRequest", qos, NULL);
  const dds_entity_t reply_topic =
      dds_create_topic(participant, &spingrasp_msg_PlanReply_desc, "spingrasp_PlanReply", qos, NULL);
  if (request_topic < 0 || reply_topic < 0) {
    rc = Fail("dds_create_topic", request_topic < 0 ? request_topic : reply_topic);
    goto done;
  }
  const dds_entity_t writer = dds_create_writer(participant, request_topic, qos, NULL);
  /* The daemon writes this client's replies only in its reply partition, "spingrasp.reply." and
   * the client id's bytes in lower-case hex, once a reader is matched there. A reader created on
   * the participant gets the partition of its QoS (Cyclone creates its subscriber with it). */
  char partition[sizeof "spingrasp.reply." + 2 * spingrasp_msg_MAX_ID_LENGTH];
  int at = snprintf(partition, sizeof partition, "spingrasp.reply.");
  for (const char* c = o.client_id; *c != '\0'; ++c) at += snprintf(partition + at, sizeof partition - at, "%02x", (unsigned char)*c);
  dds_qos_t* reader_qos = PlanQos();
  dds_qset_partition1(reader_qos, partition);
  const dds_entity_t reader = dds_create_reader(participant, reply_topic, reader_qos, NULL);
  dds_delete_qos(reader_qos);
  /* A request writer of protocol version 1 that never writes: matched while ours is not, it shows
   * a daemon built before protocol versions (docs/client-protocol.md, "Versions"). */
  const dds_entity_t v1_topic =
      dds_create_topic(participant, &spingrasp_msg_v1_PlanRequest_desc, "spingrasp_PlanRequest", qos, NULL);
  const dds_entity_t v1_probe = v1_topic < 0 ? v1_topic : dds_create_writer(participant, v1_topic, qos, NULL);
  if (writer < 0 || reader < 0 || v1_probe < 0) {
    rc = Fail(writer < 0 ? "dds_create_writer" : "dds_create_reader", writer < 0 ? writer : reader);
    goto done;
  }

  /* One waitset for both events: the daemon's request reader matched, a reply arrived. */
  const dds_entity_t waitset = dds_create_waitset(participant);
  const dds_entity_t reply_ready = dds_create_readcondition(reader, DDS_ANY_STATE);
  dds_set_status_mask(writer, DDS_PUBLICATION_MATCHED_STATUS);
  dds_waitset_attach(waitset, reply_ready, 1);
  dds_waitset_attach(waitset, writer, 2);

  const double start = UnixNow();
  const double give_up = start + o.timeout_s;
  double next_send = start;
  int sent = 0;
  spingrasp_msg_PlanReply* reply = spingrasp_msg_PlanReply__alloc();
  int have_reply = 0;
  dds_publication_matched_status_t v1_matched;
  while (!have_reply) {
    const double now = UnixNow();
    if (now >= give_up) break;
    dds_publication_matched_status_t matched;
    dds_get_publication_matched_status(writer, &matched);
    /* A request written before the daemon's reader matched is lost (volatile): wait for it, and
     * re-send now and then, which the daemon answers from its cache once it has planned. */
    if (matched.current_count > 0 && now >= next_send) {
      const dds_return_t w = dds_write(writer, &request);
      if (w != DDS_RETCODE_OK) {
        rc = Fail("dds_write", w);
        goto done;
      }
      if (sent++ > 0) fprintf(stderr, "spingrasp-c-client: re-sent %s/%s\n", o.client_id, o.request_id);
      next_send = now + o.resend_s;
    }
    double wait_s = give_up - now;
    if (matched.current_count > 0 && next_send - now < wait_s) wait_s = next_send - now;
    dds_waitset_wait(waitset, NULL, 0, wait_s > 0 ? (dds_duration_t)(wait_s * 1e9) : 0);
    have_reply = TakeReply(reader, &o, reply);
  }
  if (have_reply && reply->protocol_version != spingrasp_msg_PLAN_PROTOCOL_VERSION) {
    fprintf(stderr, "spingrasp-c-client: the reply is of plan protocol %d, this client speaks %d\n",
            (int)reply->protocol_version, (int)spingrasp_msg_PLAN_PROTOCOL_VERSION);
    rc = EXIT_NOT_SUCCESS;
  } else if (have_reply) {
    PrintReply(reply, UnixNow() - start);
    rc = reply->status == spingrasp_msg_PLAN_SUCCESS ? 0 : EXIT_NOT_SUCCESS;
  } else if (sent == 0 && (dds_get_publication_matched_status(v1_probe, &v1_matched), v1_matched.current_count > 0)) {
    fprintf(stderr,
            "spingrasp-c-client: the daemon on domain %d speaks plan protocol 1 (only its version-1 request reader "
            "matched); this client speaks plan protocol %d: update the daemon\n",
            o.domain, (int)spingrasp_msg_PLAN_PROTOCOL_VERSION);
  } else {
    fprintf(stderr, "spingrasp-c-client: no reply to %s/%s within %g s (%s)\n", o.client_id, o.request_id,
            o.timeout_s, sent > 0 ? "the request was written" : "no daemon's request reader matched");
  }
  /* The request is finished: free its instance in the daemon's reader. */
  if (sent > 0) dds_unregister_instance(writer, &request);
  spingrasp_msg_PlanReply_free(reply, DDS_FREE_ALL);

done:
  dds_delete_qos(qos);
  dds_delete(participant);
  return rc;
}
