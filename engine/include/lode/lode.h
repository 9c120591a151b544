/* Lode's C API: a resident orebody model (lode::Model) behind an opaque handle, for callers in C
 * or any language with a C FFI. No C++ type or exception crosses it: every function returns an
 * int status (LODE_OK or an error code) and the message of a handle's last error is kept in the
 * handle (lode_last_error). Nothing here has global mutable state.
 *
 * Threads: calls on one handle must not overlap (use one handle per thread, or a lock); distinct
 * handles are independent and may be updated at the same time from different threads. Each
 * handle runs its updates on its own oneTBB arena (lode_model_set_threads).
 *
 * Arrays: positions are interleaved x,y,z doubles in world coordinates (mine coordinates such as
 * X = 500000, Y = 7000000 are fine); faces are 3 vertex ids (uint32_t) per triangle,
 * counter-clockwise seen from outside. Polylines: polyline i is points [start[i], start[i+1]) of
 * xyz, so `start` has npolylines + 1 entries; closed[i] != 0 joins its last point to its first.
 * The library copies what it is given; the caller keeps ownership of every array it passes. */
#ifndef LODE_LODE_H
#define LODE_LODE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes. */
#define LODE_OK 0
#define LODE_INVALID_INPUT 1 /* malformed input or parameters (a NULL pointer, an id out of range, NaN) */
#define LODE_CONSTRAINT 2    /* a control point could not be matched (farther than max_distance, ...), or the result would not be valid */
#define LODE_IO 3            /* a file could not be read or written */
#define LODE_CANCELLED 4     /* the cancel flag was raised; the model is unchanged */
#define LODE_INTERNAL 5      /* anything else (out of memory, a bug); the model is unchanged */

/* Deformation energy and Laplacian weights (lode::Energy, lode::Weights). */
#define LODE_ENERGY_LAPLACIAN 0
#define LODE_ENERGY_BILAPLACIAN 1
#define LODE_WEIGHTS_COTANGENT 0
#define LODE_WEIGHTS_UNIFORM 1

typedef struct lode_model lode_model;

/* Called at the update's stage boundaries with the stage name and the fraction done (0..1), on
 * the thread that called lode_model_update. */
typedef void (*lode_progress_fn)(const char* stage, double fraction, void* user_data);

/* Parameters of lode_model_update; take them from lode_update_params_default() and change what
 * you need (new fields are only ever added at the end). Units are model units (metres). */
typedef struct lode_update_params {
  double sample_interval;    /* d_sam: control polylines are resampled at this interval; 0: mean edge length */
  double simplify_tolerance; /* Douglas-Peucker tolerance of the control polylines; default 0.001 */
  double corner_angle_deg;   /* turning angle (degrees) that keeps a polyline vertex; default 30 */
  double crossing_tolerance; /* polylines closer than this cross; negative: 2% of the mean edge length */
  int use_direction;         /* non-zero: project along +-direction instead of to the closest point */
  double direction[3];
  double max_distance;       /* control points farther than this fail the update; default +infinity */
  uint32_t rings;            /* ring radius r_def of the deformation neighbourhood; default 8 */
  int adaptive_rings;        /* non-zero: grow the rings with the line-to-mesh distance */
  double adaptive_factor;    /* extra rings per mean edge length of distance; default 1 */
  int energy;                /* LODE_ENERGY_*; default LODE_ENERGY_LAPLACIAN */
  int weights;               /* LODE_WEIGHTS_*; default LODE_WEIGHTS_COTANGENT */
  double snap_fraction;      /* fraction of the local edge length within which points snap to vertices; 0.15 */
  int check_self_intersections; /* non-zero (default): check and repair the ROI for self-intersections */
  int repair_rounds;         /* relaxation rounds of that repair; default 6 */
  /* Optional cancel flag: when non-NULL and *cancel becomes non-zero, the update stops at its next
   * stage boundary with LODE_CANCELLED and the model is unchanged. Another thread raises it with
   * an atomic store, e.g. __atomic_store_n(&flag, 1, __ATOMIC_RELEASE) or C11 atomic_store on an
   * atomic_int; the library reads it with an atomic load. */
  const int* cancel;
  lode_progress_fn progress; /* optional */
  void* progress_user_data;
} lode_update_params;

/* Figures of the last successful update of a handle (lode::UpdateReport, abridged). */
typedef struct lode_update_report {
  size_t input_vertices, input_faces, output_vertices, output_faces;
  size_t samples;            /* control points after preprocessing */
  size_t deformation_points; /* mesh vertices matched to control points */
  size_t roi_vertices, vertices_moved;
  double max_displacement, max_projection_distance;
  double max_snap_gap;       /* farthest control-polyline point from the output */
  double snap_ratio;         /* share of control points that are output vertices (1: all) */
  double volume_before, volume_after;
  int output_valid;          /* the ROI is closed, manifold and free of self-intersections */
  double seconds;            /* wall time of the update */
} lode_update_report;

/* "0.1.0" */
const char* lode_version(void);
/* A short name of a status code ("ok", "invalid input", ...). */
const char* lode_status_string(int status);

lode_update_params lode_update_params_default(void);

/* Builds a resident model from nv vertices and nf triangles (copied). On failure *out is NULL. */
int lode_model_create(const double* xyz, size_t nv, const uint32_t* tri, size_t nf, lode_model** out);
/* The same, and on failure writes the message (truncated, NUL-terminated) into error[0..error_size). */
int lode_model_create_ex(const double* xyz, size_t nv, const uint32_t* tri, size_t nf, lode_model** out, char* error,
                         size_t error_size);
/* Builds a resident model from a mesh file, any format `lode` reads (by extension: .obj .ply .stl
 * .off .ts .dxf .dtm .omf .vtp). element: for an OMF file, the surface to read by name or "#N" (the
 * N-th, from 1); NULL or "": the file's only surface (LODE_INVALID_INPUT listing them when there are
 * several). What the read skipped (other OMF elements, attributes) is in lode_model_warnings. On
 * failure *out is NULL and the message (naming the file, line or element) is written into
 * error[0..error_size) when error is not NULL. */
int lode_model_create_from_file(const char* path, const char* element, lode_model** out, char* error,
                                size_t error_size);
/* NULL is accepted. */
void lode_model_destroy(lode_model* model);

/* Threads of the handle's arena for its updates; 0 (the default): all cores. */
int lode_model_set_threads(lode_model* model, int threads);

/* Updates the model so it passes exactly through the control polylines (Li et al. 2021). params
 * may be NULL (the defaults). On any error the model is unchanged; an update whose result would
 * not be valid (self-intersections left, a control segment off the surface) is such an error
 * (LODE_CONSTRAINT, the message names what is wrong). */
int lode_model_update(lode_model* model, const double* xyz, const uint32_t* start, const uint8_t* closed,
                      size_t npolylines, const lode_update_params* params);
/* lode_model_update with the control polylines of a file (.csv .obj .pl .dxf .str .gmt .omf .vtp ...).
 * element: for an OMF file, the line set to read by name; NULL or "": every line set merged. The
 * read's warnings replace those in lode_model_warnings. */
int lode_model_update_from_file(lode_model* model, const char* lines_path, const char* element,
                                const lode_update_params* params);
/* What the handle's last file read skipped, one line each ("" when nothing, or no file was read);
 * valid until the next call on that handle. */
const char* lode_model_warnings(const lode_model* model);
/* The length unit the model's mesh file declared: "m" or "ft" (GOCAD AXIS_UNIT, OMF units), ""
 * when it declared none or the model was built from arrays. Lode never converts coordinates. */
const char* lode_model_units(const lode_model* model);

/* The figures of the last successful update (zeros before the first). */
int lode_model_last_report(const lode_model* model, lode_update_report* out);

size_t lode_model_vertex_count(const lode_model* model);
size_t lode_model_face_count(const lode_model* model);
/* Copies 3 * vertex_count doubles into xyz (capacity: doubles available there). */
int lode_model_copy_vertices(lode_model* model, double* xyz, size_t capacity);
/* Copies 3 * face_count vertex ids into tri (capacity: entries available there). */
int lode_model_copy_faces(lode_model* model, uint32_t* tri, size_t capacity);

/* The message of the handle's last error ("" when the last call succeeded); valid until the next
 * call on that handle. */
const char* lode_last_error(const lode_model* model);

#ifdef __cplusplus
}
#endif

#endif /* LODE_LODE_H */
