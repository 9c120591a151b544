/* The C API (lode/lode.h), compiled as C11: a sphere at mine coordinates built in C, updated
 * through a handle so it passes through a control ring and an arc; the errors (NULL pointers, bad
 * ids, unmatched control points, a raised cancel flag) come back as status codes with a message
 * in the handle and leave the model unchanged; two handles updated at once from two threads give
 * the same bytes as one after the other. Exit 0 when every check passes. */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "lode/lode.h"

static int failures = 0;

#define CHECK(cond)                                                    \
  do {                                                                 \
    if (!(cond)) {                                                     \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                      \
    }                                                                  \
  } while (0)

enum { NLAT = 24, NLON = 48 };
static const double CX = 500000.37, CY = 7000000.81, CZ = 250.0, R = 100.0;
static const double PI = 3.14159265358979323846;

/* A latitude-longitude sphere: poles plus NLAT-1 rings of NLON vertices, faces outward. */
static size_t sphere(double** xyz_out, uint32_t** tri_out, size_t* nf_out) {
  const size_t nv = 2 + (size_t)(NLAT - 1) * NLON;
  const size_t nf = 2 * (size_t)NLON * (size_t)(NLAT - 1);
  double* xyz = malloc(3 * nv * sizeof(double));
  uint32_t* tri = malloc(3 * nf * sizeof(uint32_t));
  size_t v = 0, f = 0;
  xyz[0] = CX, xyz[1] = CY, xyz[2] = CZ + R;
  v = 1;
  for (int i = 1; i < NLAT; ++i) {
    const double theta = PI * i / NLAT;
    for (int j = 0; j < NLON; ++j, ++v) {
      const double phi = 2 * PI * j / NLON;
      xyz[3 * v] = CX + R * sin(theta) * cos(phi);
      xyz[3 * v + 1] = CY + R * sin(theta) * sin(phi);
      xyz[3 * v + 2] = CZ + R * cos(theta);
    }
  }
  const uint32_t south = (uint32_t)v;
  xyz[3 * v] = CX, xyz[3 * v + 1] = CY, xyz[3 * v + 2] = CZ - R;
#define RING(i, j) ((uint32_t)(1 + (size_t)((i) - 1) * NLON + (size_t)(((j) + NLON) % NLON)))
  for (int j = 0; j < NLON; ++j) {
    tri[3 * f] = 0, tri[3 * f + 1] = RING(1, j), tri[3 * f + 2] = RING(1, j + 1), ++f;
  }
  for (int i = 1; i < NLAT - 1; ++i)
    for (int j = 0; j < NLON; ++j) {
      const uint32_t a = RING(i, j), b = RING(i + 1, j), c = RING(i + 1, j + 1), d = RING(i, j + 1);
      tri[3 * f] = a, tri[3 * f + 1] = b, tri[3 * f + 2] = c, ++f;
      tri[3 * f] = a, tri[3 * f + 1] = c, tri[3 * f + 2] = d, ++f;
    }
  for (int j = 0; j < NLON; ++j) {
    tri[3 * f] = south, tri[3 * f + 1] = RING(NLAT - 1, j + 1), tri[3 * f + 2] = RING(NLAT - 1, j), ++f;
  }
#undef RING
  *xyz_out = xyz;
  *tri_out = tri;
  *nf_out = f;
  return nv;
}

/* Control polylines: a closed ring 2 m outside at 60 degrees from the pole, an open arc 1.5 m
 * outside along a meridian. */
enum { RING_POINTS = 40, ARC_POINTS = 15, LINE_POINTS = RING_POINTS + ARC_POINTS };
static double lines_xyz[3 * LINE_POINTS];
static const uint32_t lines_start[3] = {0, RING_POINTS, LINE_POINTS};
static const uint8_t lines_closed[2] = {1, 0};

static void make_lines(void) {
  const double theta = PI / 3;
  for (int k = 0; k < RING_POINTS; ++k) {
    const double phi = 2 * PI * k / RING_POINTS + 0.037;
    lines_xyz[3 * k] = CX + (R + 2) * sin(theta) * cos(phi);
    lines_xyz[3 * k + 1] = CY + (R + 2) * sin(theta) * sin(phi);
    lines_xyz[3 * k + 2] = CZ + (R + 2) * cos(theta);
  }
  for (int k = 0; k < ARC_POINTS; ++k) {
    const double t = (100.0 + 40.0 * k / (ARC_POINTS - 1)) * PI / 180, phi = 1.0;
    const int p = RING_POINTS + k;
    lines_xyz[3 * p] = CX + (R + 1.5) * sin(t) * cos(phi);
    lines_xyz[3 * p + 1] = CY + (R + 1.5) * sin(t) * sin(phi);
    lines_xyz[3 * p + 2] = CZ + (R + 1.5) * cos(t);
  }
}

typedef struct {
  double* xyz;
  uint32_t* tri;
  size_t nv, nf;
} mesh_copy;

static mesh_copy copy_out(lode_model* m) {
  mesh_copy c;
  c.nv = lode_model_vertex_count(m);
  c.nf = lode_model_face_count(m);
  c.xyz = malloc(3 * c.nv * sizeof(double) + 1);
  c.tri = malloc(3 * c.nf * sizeof(uint32_t) + 1);
  CHECK(lode_model_copy_vertices(m, c.xyz, 3 * c.nv) == LODE_OK);
  CHECK(lode_model_copy_faces(m, c.tri, 3 * c.nf) == LODE_OK);
  return c;
}

static int same(const mesh_copy* a, const mesh_copy* b) {
  return a->nv == b->nv && a->nf == b->nf && memcmp(a->xyz, b->xyz, 3 * a->nv * sizeof(double)) == 0 &&
         memcmp(a->tri, b->tri, 3 * a->nf * sizeof(uint32_t)) == 0;
}

static void free_copy(mesh_copy* c) {
  free(c->xyz);
  free(c->tri);
}

typedef struct {
  double last;
  int calls, monotone;
  int* cancel_at_first; /* when set, raised on the first call */
} progress_state;

static void on_progress(const char* stage, double fraction, void* user) {
  progress_state* s = user;
  CHECK(stage != NULL && stage[0] != '\0');
  if (fraction < s->last) s->monotone = 0;
  s->last = fraction;
  ++s->calls;
  if (s->cancel_at_first) __atomic_store_n(s->cancel_at_first, 1, __ATOMIC_RELEASE);
}

typedef struct {
  lode_model* model;
  int status;
} job;

static void* run_update(void* arg) {
  job* j = arg;
  j->status = lode_model_update(j->model, lines_xyz, lines_start, lines_closed, 2, NULL);
  return NULL;
}

int main(void) {
  double* xyz;
  uint32_t* tri;
  size_t nf;
  const size_t nv = sphere(&xyz, &tri, &nf);
  make_lines();
  CHECK(strcmp(lode_version(), "0.1.0") == 0);
  CHECK(strcmp(lode_status_string(LODE_CANCELLED), "cancelled") == 0);

  /* Defaults are the C++ defaults. */
  const lode_update_params d = lode_update_params_default();
  CHECK(d.rings == 8);
  CHECK(d.sample_interval == 0);
  CHECK(d.simplify_tolerance == 0.001);
  CHECK(d.energy == LODE_ENERGY_LAPLACIAN && d.weights == LODE_WEIGHTS_COTANGENT);
  CHECK(isinf(d.max_distance));
  CHECK(d.check_self_intersections == 1 && d.repair_rounds == 6);
  CHECK(d.cancel == NULL && d.progress == NULL);

  /* Bad input: no handle, a message in the caller's buffer. */
  lode_model* bad = (lode_model*)1;
  char message[256];
  message[0] = '\0';
  tri[5] = (uint32_t)nv + 7;
  CHECK(lode_model_create_ex(xyz, nv, tri, nf, &bad, message, sizeof message) == LODE_INVALID_INPUT);
  CHECK(bad == NULL);
  CHECK(strlen(message) > 0);
  free(xyz); /* a fresh, valid sphere */
  free(tri);
  sphere(&xyz, &tri, &nf);
  char tiny[8];
  CHECK(lode_model_create_ex(NULL, nv, tri, nf, &bad, tiny, sizeof tiny) == LODE_INVALID_INPUT);
  CHECK(strlen(tiny) == sizeof tiny - 1); /* truncated, terminated */
  CHECK(lode_model_create(xyz, nv, tri, nf, NULL) == LODE_INVALID_INPUT);

  /* A good model keeps what it was given. */
  lode_model* m = NULL;
  CHECK(lode_model_create(xyz, nv, tri, nf, &m) == LODE_OK);
  if (!m) return 1;
  CHECK(lode_model_vertex_count(m) == nv);
  CHECK(lode_model_face_count(m) == nf);
  mesh_copy before = copy_out(m);
  CHECK(memcmp(before.xyz, xyz, 3 * nv * sizeof(double)) == 0);
  CHECK(memcmp(before.tri, tri, 3 * nf * sizeof(uint32_t)) == 0);
  CHECK(lode_model_copy_vertices(m, before.xyz, 3 * nv - 1) == LODE_INVALID_INPUT);
  CHECK(strlen(lode_last_error(m)) > 0);
  CHECK(lode_model_set_threads(m, -1) == LODE_INVALID_INPUT);
  CHECK(lode_model_set_threads(m, 2) == LODE_OK);
  CHECK(strcmp(lode_last_error(m), "") == 0);

  /* Errors leave the model unchanged. */
  lode_update_params p = lode_update_params_default();
  p.max_distance = 0.5; /* the lines lie 1.5 and 2 m outside */
  CHECK(lode_model_update(m, lines_xyz, lines_start, lines_closed, 2, &p) == LODE_CONSTRAINT);
  CHECK(strlen(lode_last_error(m)) > 0);
  CHECK(lode_model_update(m, NULL, lines_start, lines_closed, 2, NULL) == LODE_INVALID_INPUT);
  CHECK(lode_model_update(m, lines_xyz, lines_start, lines_closed, 0, NULL) == LODE_INVALID_INPUT);
  p = lode_update_params_default();
  p.energy = 7;
  CHECK(lode_model_update(m, lines_xyz, lines_start, lines_closed, 2, &p) == LODE_INVALID_INPUT);
  int cancel = 1;
  p = lode_update_params_default();
  p.cancel = &cancel;
  CHECK(lode_model_update(m, lines_xyz, lines_start, lines_closed, 2, &p) == LODE_CANCELLED);
  cancel = 0;
  progress_state cancel_progress = {0, 0, 1, &cancel};
  p.progress = on_progress;
  p.progress_user_data = &cancel_progress;
  CHECK(lode_model_update(m, lines_xyz, lines_start, lines_closed, 2, &p) == LODE_CANCELLED); /* raised mid-run */
  CHECK(cancel_progress.calls == 1);
  {
    mesh_copy after_errors = copy_out(m);
    CHECK(same(&before, &after_errors));
    free_copy(&after_errors);
  }
  CHECK(lode_model_update(NULL, lines_xyz, lines_start, lines_closed, 2, NULL) == LODE_INVALID_INPUT);

  /* The update: every control point becomes a vertex at its exact coordinates. */
  progress_state progress = {0, 0, 1, NULL};
  p = lode_update_params_default();
  p.progress = on_progress;
  p.progress_user_data = &progress;
  CHECK(lode_model_update(m, lines_xyz, lines_start, lines_closed, 2, &p) == LODE_OK);
  CHECK(strcmp(lode_last_error(m), "") == 0);
  CHECK(progress.calls >= 3 && progress.monotone && progress.last == 1.0);
  lode_update_report r;
  CHECK(lode_model_last_report(m, &r) == LODE_OK);
  CHECK(r.snap_ratio == 1.0);
  CHECK(r.max_snap_gap < 1e-6);
  CHECK(r.output_valid == 1);
  CHECK(r.input_faces == nf && r.output_faces == lode_model_face_count(m));
  CHECK(r.volume_after > r.volume_before);
  mesh_copy updated = copy_out(m);
  CHECK(updated.nv > nv);
  int found = 0;
  for (int k = 0; k < LINE_POINTS; ++k)
    for (size_t i = 0; i < updated.nv; ++i)
      if (updated.xyz[3 * i] == lines_xyz[3 * k] && updated.xyz[3 * i + 1] == lines_xyz[3 * k + 1] &&
          updated.xyz[3 * i + 2] == lines_xyz[3 * k + 2]) {
        ++found;
        break;
      }
  CHECK(found == LINE_POINTS);

  /* Two handles updated at once from two threads: the same bytes as the sequential update. */
  job jobs[2];
  pthread_t threads[2];
  for (int t = 0; t < 2; ++t) {
    jobs[t].model = NULL;
    CHECK(lode_model_create(xyz, nv, tri, nf, &jobs[t].model) == LODE_OK);
    CHECK(lode_model_set_threads(jobs[t].model, 1 + t) == LODE_OK);
  }
  for (int t = 0; t < 2; ++t) CHECK(pthread_create(&threads[t], NULL, run_update, &jobs[t]) == 0);
  for (int t = 0; t < 2; ++t) pthread_join(threads[t], NULL);
  for (int t = 0; t < 2; ++t) {
    CHECK(jobs[t].status == LODE_OK);
    mesh_copy c = copy_out(jobs[t].model);
    CHECK(same(&c, &updated));
    free_copy(&c);
    lode_model_destroy(jobs[t].model);
  }

  /* From files: the sphere as OBJ and the lines as CSV (17 digits: the same doubles) give the
   * model and the update the arrays give, bit for bit. */
  {
    char obj[] = "/tmp/lode_c_api_XXXXXX";
    const int fd = mkstemp(obj);
    CHECK(fd >= 0);
    char mesh_path[64], lines_path[64];
    snprintf(mesh_path, sizeof mesh_path, "%s.obj", obj);
    snprintf(lines_path, sizeof lines_path, "%s.csv", obj);
    FILE* f = fopen(mesh_path, "w");
    for (size_t i = 0; i < nv; ++i) fprintf(f, "v %.17g %.17g %.17g\n", xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    for (size_t i = 0; i < nf; ++i) fprintf(f, "f %u %u %u\n", tri[3 * i] + 1, tri[3 * i + 1] + 1, tri[3 * i + 2] + 1);
    fclose(f);
    f = fopen(lines_path, "w");
    fprintf(f, "id,x,y,z\n");
    for (int k = 0; k <= RING_POINTS; ++k) { /* the ring closed by repeating its first point */
      const int q = k % RING_POINTS;
      fprintf(f, "1,%.17g,%.17g,%.17g\n", lines_xyz[3 * q], lines_xyz[3 * q + 1], lines_xyz[3 * q + 2]);
    }
    for (int k = RING_POINTS; k < LINE_POINTS; ++k)
      fprintf(f, "2,%.17g,%.17g,%.17g\n", lines_xyz[3 * k], lines_xyz[3 * k + 1], lines_xyz[3 * k + 2]);
    fclose(f);

    lode_model *from_arrays = NULL, *from_file = NULL;
    CHECK(lode_model_create(xyz, nv, tri, nf, &from_arrays) == LODE_OK);
    CHECK(lode_model_create_from_file(mesh_path, NULL, &from_file, message, sizeof message) == LODE_OK);
    if (from_arrays && from_file) {
      mesh_copy a = copy_out(from_arrays), b = copy_out(from_file);
      CHECK(same(&a, &b));
      free_copy(&a);
      free_copy(&b);
      CHECK(strcmp(lode_model_units(from_file), "") == 0);
      CHECK(strcmp(lode_model_warnings(from_file), "") == 0);
      CHECK(lode_model_update(from_arrays, lines_xyz, lines_start, lines_closed, 2, NULL) == LODE_OK);
      CHECK(lode_model_update_from_file(from_file, lines_path, NULL, NULL) == LODE_OK);
      a = copy_out(from_arrays), b = copy_out(from_file);
      CHECK(same(&a, &b));
      free_copy(&a);
      free_copy(&b);
      /* Errors name what is wrong and leave the model as it was. */
      CHECK(lode_model_update_from_file(from_file, "/nonexistent/lines.csv", NULL, NULL) == LODE_IO);
      CHECK(strstr(lode_last_error(from_file), "/nonexistent/lines.csv") != NULL);
      CHECK(lode_model_update_from_file(from_file, NULL, NULL, NULL) == LODE_INVALID_INPUT);
    }
    lode_model_destroy(from_arrays);
    lode_model_destroy(from_file);
    remove(mesh_path);
    remove(lines_path);
    if (fd >= 0) close(fd);
    remove(obj);

    /* An OMF file: several surfaces need an element; the others are reported as warnings. */
    const char* omf = LODE_REAL_DATA_DIR "/omf/one_of_everything.omf";
    lode_model* e = (lode_model*)1;
    CHECK(lode_model_create_from_file(omf, NULL, &e, message, sizeof message) == LODE_INVALID_INPUT);
    CHECK(e == NULL && strstr(message, "Pyramid surface") != NULL);
    CHECK(lode_model_create_from_file(omf, "no such surface", &e, message, sizeof message) == LODE_INVALID_INPUT);
    CHECK(strstr(message, "no such surface") != NULL);
    CHECK(lode_model_create_from_file(omf, "Pyramid surface", &e, message, sizeof message) == LODE_OK);
    if (e) {
      CHECK(lode_model_face_count(e) > 0);
      CHECK(strstr(lode_model_warnings(e), "BlockModel") != NULL);
      CHECK(lode_model_update_from_file(e, omf, "no such line set", NULL) == LODE_INVALID_INPUT);
      CHECK(strstr(lode_last_error(e), "no such line set") != NULL);
    }
    lode_model_destroy(e);
    CHECK(lode_model_create_from_file("/nonexistent/mesh.obj", NULL, &e, message, sizeof message) == LODE_IO);
    CHECK(e == NULL);
  }

  free_copy(&updated);
  free_copy(&before);
  lode_model_destroy(m);
  lode_model_destroy(NULL);
  free(xyz);
  free(tri);
  if (failures) fprintf(stderr, "c_api_test: %d check(s) failed\n", failures);
  else printf("c_api_test: all checks passed\n");
  return failures ? 1 : 0;
}
