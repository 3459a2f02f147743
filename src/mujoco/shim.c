// The few MuJoCo calls the `mujoco` feature needs, behind functions whose arguments are plain
// C types: the Rust side never depends on the layout of mjModel or mjData. Written against
// MuJoCo 4.x (the build script refuses older headers): 3.x replaced the VFS's file table by
// mj_addBufferVFS and gave mj_fullM the data instead of its qM.
//
// MuJoCo reports a fatal error through mju_user_error and exits the process if the handler
// returns; here the handler jumps back to the shim's entry point, which returns the message.
// Warnings are counted and the last one kept, instead of MuJoCo's default of printing them and
// appending them to MUJOCO_LOG.TXT in the working directory.
#include <mujoco/mujoco.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static _Thread_local jmp_buf *ot_jump = NULL;
static _Thread_local char ot_message[1024];
static _Thread_local int ot_warnings = 0;
static _Thread_local char ot_warning[1024];

static void ot_error(const char *msg) {
  snprintf(ot_message, sizeof ot_message, "%s", msg);
  if (ot_jump) longjmp(*ot_jump, 1);
  // No entry point to return to: MuJoCo exits after this handler returns.
  fprintf(stderr, "MuJoCo error outside an overturn call: %s\n", msg);
}

static void ot_warn(const char *msg) {
  ot_warnings++;
  snprintf(ot_warning, sizeof ot_warning, "%s", msg);
}

static void ot_install(void) {
  mju_user_error = ot_error;
  mju_user_warning = ot_warn;
}

// Calls `fn(arg)` with MuJoCo's errors caught (the error handler jumps back here): 0, or 1 with
// ot_last_error().
static int ot_guarded(void (*fn)(void *), void *arg) {
  ot_install();
  jmp_buf here;
  jmp_buf *outer = ot_jump;
  volatile int rc = 0;
  if (setjmp(here) == 0) {
    ot_jump = &here;
    fn(arg);
  } else {
    rc = 1;
  }
  ot_jump = outer;
  return rc;
}

const char *ot_last_error(void) { return ot_message; }
int ot_warning_count(void) { return ot_warnings; }
const char *ot_last_warning(void) { return ot_warning; }
int ot_version(void) { return mj_version(); }
const char *ot_version_string(void) { return mj_versionString(); }
int ot_header_version(void) { return mjVERSION_HEADER; }

// Compiles `xml` (MJCF text) from a virtual file; NULL and the message in `error` on failure.
mjModel *ot_load_xml(const char *xml, char *error, int error_sz) {
  ot_install();
  const char *name = "overturn_model.xml";
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  int n = (int)strlen(xml);
  mjModel *volatile m = NULL;
  jmp_buf here;
  jmp_buf *outer = ot_jump;
  if (setjmp(here) == 0) {
    ot_jump = &here;
    if (mj_addBufferVFS(&vfs, name, xml, n) != 0) {
      snprintf(error, error_sz, "MuJoCo's virtual file system refused the model file");
    } else {
      m = mj_loadXML(name, &vfs, error, error_sz);
    }
  } else {
    snprintf(error, error_sz, "%s", ot_message);
    m = NULL;
  }
  ot_jump = outer;
  mj_deleteVFS(&vfs);
  return m;
}

/* A model file by its path: MuJoCo resolves its includes and meshes from the file's folder. */
mjModel *ot_load_file(const char *path, char *error, int error_sz) {
  ot_install();
  mjModel *volatile m = NULL;
  jmp_buf here;
  jmp_buf *outer = ot_jump;
  if (setjmp(here) == 0) {
    ot_jump = &here;
    m = mj_loadXML(path, NULL, error, error_sz);
  } else {
    snprintf(error, error_sz, "%s", ot_message);
    m = NULL;
  }
  ot_jump = outer;
  return m;
}

void ot_delete_model(mjModel *m) { mj_deleteModel(m); }
mjData *ot_make_data(const mjModel *m) { return mj_makeData(m); }
void ot_delete_data(mjData *d) { mj_deleteData(d); }

int ot_nbody(const mjModel *m) { return m->nbody; }
int ot_nq(const mjModel *m) { return m->nq; }
int ot_nv(const mjModel *m) { return m->nv; }
int ot_nu(const mjModel *m) { return m->nu; }
int ot_nkey(const mjModel *m) { return m->nkey; }
int ot_njnt(const mjModel *m) { return m->njnt; }
double ot_timestep(const mjModel *m) { return m->opt.timestep; }
void ot_set_timestep(mjModel *m, double dt) { m->opt.timestep = dt; }
int ot_integrator(const mjModel *m) { return m->opt.integrator; }
const char *ot_body_name(const mjModel *m, int i) { return mj_id2name(m, mjOBJ_BODY, i); }
const char *ot_joint_name(const mjModel *m, int i) { return mj_id2name(m, mjOBJ_JOINT, i); }
int ot_joint_qposadr(const mjModel *m, int i) { return m->jnt_qposadr[i]; }
int ot_joint_dofadr(const mjModel *m, int i) { return m->jnt_dofadr[i]; }
int ot_body_parent(const mjModel *m, int i) { return m->body_parentid[i]; }
double ot_body_mass(const mjModel *m, int i) { return m->body_mass[i]; }
// Centre of mass in the body frame (3), the principal moments (3) and the quaternion (w, x, y,
// z) of the principal frame in the body frame (4).
void ot_body_inertial(const mjModel *m, int i, double *ipos, double *inertia, double *iquat) {
  for (int k = 0; k < 3; k++) {
    ipos[k] = m->body_ipos[3 * i + k];
    inertia[k] = m->body_inertia[3 * i + k];
  }
  for (int k = 0; k < 4; k++) iquat[k] = m->body_iquat[4 * i + k];
}

// Sets the state to keyframe `key` (0 on success).
int ot_reset_key(const mjModel *m, mjData *d, int key) {
  if (key < 0 || key >= m->nkey) return -1;
  mj_resetDataKeyframe(m, d, key);
  return 0;
}

double *ot_qpos(mjData *d) { return d->qpos; }
double *ot_qvel(mjData *d) { return d->qvel; }
double *ot_ctrl(mjData *d) { return d->ctrl; }
double ot_time(const mjData *d) { return d->time; }

// mj_forward then the subtree of body `i`: its centre of mass (3), the velocity of that centre
// (3) and its angular momentum about it (3), world axes. 0, or 1 with ot_last_error().
struct ot_subtree_args {
  const mjModel *m;
  mjData *d;
  int i;
  double *com, *linvel, *angmom;
};

static void ot_subtree_in(void *arg) {
  struct ot_subtree_args *a = arg;
  mj_forward(a->m, a->d);
  mj_subtreeVel(a->m, a->d);
  for (int k = 0; k < 3; k++) {
    a->com[k] = a->d->subtree_com[3 * a->i + k];
    a->linvel[k] = a->d->subtree_linvel[3 * a->i + k];
    a->angmom[k] = a->d->subtree_angmom[3 * a->i + k];
  }
}

int ot_subtree(const mjModel *m, mjData *d, int i, double *com, double *linvel, double *angmom) {
  struct ot_subtree_args a = {m, d, i, com, linvel, angmom};
  return ot_guarded(ot_subtree_in, &a);
}

// `n` steps of the model's integrator. 0, or 1 with ot_last_error().
struct ot_step_args {
  const mjModel *m;
  mjData *d;
  int n;
};

static void ot_step_in(void *arg) {
  struct ot_step_args *a = arg;
  for (int k = 0; k < a->n; k++) mj_step(a->m, a->d);
}

int ot_step(const mjModel *m, mjData *d, int n) {
  struct ot_step_args a = {m, d, n};
  return ot_guarded(ot_step_in, &a);
}

// mj_forward, then the inertia tensor (row-major 3×3) of all bodies about their common centre
// of mass, world axes, from each body's compiled mass, principal moments and world pose of its
// principal frame (xipos, ximat). 0, or 1 with ot_last_error().
struct ot_system_inertia_args {
  const mjModel *m;
  mjData *d;
  double *tensor, *com, *mass;
};

static void ot_system_inertia_in(void *arg) {
  struct ot_system_inertia_args *a = arg;
  const mjModel *m = a->m;
  mjData *d = a->d;
  double *tensor = a->tensor, *com = a->com, *mass = a->mass;
  mj_forward(m, d);
  double mt = 0, c[3] = {0, 0, 0};
  for (int b = 1; b < m->nbody; b++) {
    mt += m->body_mass[b];
    for (int k = 0; k < 3; k++) c[k] += m->body_mass[b] * d->xipos[3 * b + k];
  }
  for (int k = 0; k < 3; k++) c[k] /= mt;
  for (int k = 0; k < 9; k++) tensor[k] = 0;
  for (int b = 1; b < m->nbody; b++) {
    const double *R = d->ximat + 9 * b;
    const double *I = m->body_inertia + 3 * b;
    double r[3];
    for (int k = 0; k < 3; k++) r[k] = d->xipos[3 * b + k] - c[k];
    double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        double own = 0;
        for (int k = 0; k < 3; k++) own += R[3 * i + k] * I[k] * R[3 * j + k];
        tensor[3 * i + j] += own + m->body_mass[b] * ((i == j ? r2 : 0) - r[i] * r[j]);
      }
  }
  for (int k = 0; k < 3; k++) com[k] = c[k];
  *mass = mt;
}

int ot_system_inertia(const mjModel *m, mjData *d, double *tensor, double *com, double *mass) {
  struct ot_system_inertia_args a = {m, d, tensor, com, mass};
  return ot_guarded(ot_system_inertia_in, &a);
}

// The prescribed motions: a control function called at every evaluation of the dynamics (each
// RK4 stage), after MuJoCo has the mass matrix and the bias forces of that stage's state and
// before it applies the actuators. It is kept per thread, so runs on several threads each call
// their own.
typedef void (*ot_control_fn)(void *user, const mjModel *m, mjData *d);
static _Thread_local ot_control_fn ot_fn = NULL;
static _Thread_local void *ot_user = NULL;

static void ot_control(const mjModel *m, mjData *d) {
  if (ot_fn) ot_fn(ot_user, m, d);
}

// `n` steps with `fn(user, m, d)` as the control callback. 0, or 1 with ot_last_error().
int ot_step_driven(const mjModel *m, mjData *d, int n, ot_control_fn fn, void *user) {
  mjcb_control = ot_control;
  ot_fn = fn;
  ot_user = user;
  struct ot_step_args a = {m, d, n};
  int rc = ot_guarded(ot_step_in, &a);
  ot_fn = NULL;
  ot_user = NULL;
  return rc;
}

// The dense mass matrix (nv × nv, row-major) of the state's last forward pass.
void ot_full_mass(const mjModel *m, const mjData *d, double *dst) { mj_fullM(m, d, dst); }
const double *ot_qfrc_bias(const mjData *d) { return d->qfrc_bias; }
