// The C API (lode/lode.h) over lode::Model: an opaque handle owning the model, its oneTBB arena,
// its last report and its last error message. Every entry point catches everything, so no C++
// exception crosses into C; errors become status codes and the handle's message.
#include "lode/lode.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/update.hpp"

struct lode_model {
  std::unique_ptr<lode::Model> model;
  std::unique_ptr<tbb::task_arena> arena;
  int threads = 0;
  lode_update_report report{};
  std::string error;
  std::string warnings;  ///< of the last file read, one per line
  std::string units;     ///< what the mesh file declared ("m", "ft" or "")
};

namespace {

// Stores a message; a failure to allocate it leaves the message empty rather than throwing.
void set_error(std::string& error, const char* message) noexcept {
  try {
    error = message;
  } catch (...) {
    error.clear();
  }
}

// Runs `f`, mapping every exception to a status code and its message into `error`.
template <class F>
int guarded(std::string& error, F&& f) noexcept {
  try {
    f();
    error.clear();
    return LODE_OK;
  } catch (const lode::InvalidInput& e) {
    set_error(error, e.what());
    return LODE_INVALID_INPUT;
  } catch (const lode::ConstraintError& e) {
    set_error(error, e.what());
    return LODE_CONSTRAINT;
  } catch (const lode::IoError& e) {
    set_error(error, e.what());
    return LODE_IO;
  } catch (const lode::Cancelled& e) {
    set_error(error, e.what());
    return LODE_CANCELLED;
  } catch (const std::bad_alloc&) {
    set_error(error, "out of memory");
    return LODE_INTERNAL;
  } catch (const std::exception& e) {
    set_error(error, "internal error: ");
    try {
      error += e.what();
    } catch (...) {
    }
    return LODE_INTERNAL;
  } catch (...) {
    set_error(error, "internal error: unknown exception");
    return LODE_INTERNAL;
  }
}

void require(bool ok, const char* what) {
  if (!ok) throw lode::InvalidInput(what);
}

lode::Mesh make_mesh(const double* xyz, std::size_t nv, const uint32_t* tri, std::size_t nf) {
  require(nv <= std::numeric_limits<uint32_t>::max(), "lode_model_create: more than 2^32-1 vertices");
  require(nf <= std::numeric_limits<std::size_t>::max() / 3, "lode_model_create: face count overflows");
  require(nv == 0 || xyz != nullptr, "lode_model_create: xyz is NULL");
  require(nf == 0 || tri != nullptr, "lode_model_create: tri is NULL");
  lode::Mesh m;
  m.x.resize(nv);
  m.y.resize(nv);
  m.z.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    m.x[i] = xyz[3 * i];
    m.y[i] = xyz[3 * i + 1];
    m.z[i] = xyz[3 * i + 2];
  }
  m.tri.assign(tri, tri + 3 * nf);
  return m;
}

lode::UpdateParams to_params(const lode_update_params& c) {
  lode::UpdateParams p;
  p.sample_interval = c.sample_interval;
  p.simplify_tolerance = c.simplify_tolerance;
  p.corner_angle_deg = c.corner_angle_deg;
  p.crossing_tolerance = c.crossing_tolerance;
  if (c.use_direction) p.direction = std::array<double, 3>{c.direction[0], c.direction[1], c.direction[2]};
  p.max_distance = c.max_distance;
  p.rings = c.rings;
  p.adaptive_rings = c.adaptive_rings != 0;
  p.adaptive_factor = c.adaptive_factor;
  require(c.energy == LODE_ENERGY_LAPLACIAN || c.energy == LODE_ENERGY_BILAPLACIAN,
          "lode_model_update: energy is not LODE_ENERGY_LAPLACIAN or LODE_ENERGY_BILAPLACIAN");
  require(c.weights == LODE_WEIGHTS_COTANGENT || c.weights == LODE_WEIGHTS_UNIFORM,
          "lode_model_update: weights is not LODE_WEIGHTS_COTANGENT or LODE_WEIGHTS_UNIFORM");
  p.energy = c.energy == LODE_ENERGY_BILAPLACIAN ? lode::Energy::bilaplacian : lode::Energy::laplacian;
  p.weights = c.weights == LODE_WEIGHTS_UNIFORM ? lode::Weights::uniform : lode::Weights::cotangent;
  p.snap_fraction = c.snap_fraction;
  p.check_self_intersections = c.check_self_intersections != 0;
  p.repair_rounds = c.repair_rounds;
  return p;
}

// A constructor's result: the model to *out on success, else the message into the caller's
// buffer (truncated, NUL-terminated).
int hand_over(int status, lode_model* made, lode_model** out, const std::string& message, char* error,
              std::size_t error_size) {
  if (status == LODE_OK) {
    *out = made;
  } else if (error && error_size > 0) {
    const std::size_t n = std::min(message.size(), error_size - 1);
    std::memcpy(error, message.data(), n);
    error[n] = '\0';
  }
  return status;
}

bool raised(const int* flag) { return flag && __atomic_load_n(flag, __ATOMIC_ACQUIRE) != 0; }

}  // namespace

extern "C" {

const char* lode_version(void) { return "0.1.0"; }

const char* lode_status_string(int status) {
  switch (status) {
    case LODE_OK: return "ok";
    case LODE_INVALID_INPUT: return "invalid input";
    case LODE_CONSTRAINT: return "constraint not met";
    case LODE_IO: return "input/output error";
    case LODE_CANCELLED: return "cancelled";
    case LODE_INTERNAL: return "internal error";
    default: return "unknown status";
  }
}

lode_update_params lode_update_params_default(void) {
  const lode::UpdateParams d;
  lode_update_params c{};
  c.sample_interval = d.sample_interval;
  c.simplify_tolerance = d.simplify_tolerance;
  c.corner_angle_deg = d.corner_angle_deg;
  c.crossing_tolerance = d.crossing_tolerance;
  c.use_direction = 0;
  c.direction[0] = c.direction[1] = 0;
  c.direction[2] = 1;
  c.max_distance = d.max_distance;
  c.rings = d.rings;
  c.adaptive_rings = d.adaptive_rings ? 1 : 0;
  c.adaptive_factor = d.adaptive_factor;
  c.energy = d.energy == lode::Energy::bilaplacian ? LODE_ENERGY_BILAPLACIAN : LODE_ENERGY_LAPLACIAN;
  c.weights = d.weights == lode::Weights::uniform ? LODE_WEIGHTS_UNIFORM : LODE_WEIGHTS_COTANGENT;
  c.snap_fraction = d.snap_fraction;
  c.check_self_intersections = d.check_self_intersections ? 1 : 0;
  c.repair_rounds = d.repair_rounds;
  c.cancel = nullptr;
  c.progress = nullptr;
  c.progress_user_data = nullptr;
  return c;
}

int lode_model_create_ex(const double* xyz, size_t nv, const uint32_t* tri, size_t nf, lode_model** out, char* error,
                         size_t error_size) {
  std::string message;
  lode_model* made = nullptr;
  const int status = guarded(message, [&] {
    require(out != nullptr, "lode_model_create: out is NULL");
    *out = nullptr;
    auto handle = std::make_unique<lode_model>();
    handle->model = std::make_unique<lode::Model>(make_mesh(xyz, nv, tri, nf));
    made = handle.release();
  });
  return hand_over(status, made, out, message, error, error_size);
}

int lode_model_create_from_file(const char* path, const char* element, lode_model** out, char* error,
                                size_t error_size) {
  std::string message;
  lode_model* made = nullptr;
  const int status = guarded(message, [&] {
    require(out != nullptr, "lode_model_create_from_file: out is NULL");
    *out = nullptr;
    require(path != nullptr, "lode_model_create_from_file: path is NULL");
    std::vector<std::string> warnings;
    lode::io::ReadOptions o;
    if (element) o.element = element;
    o.warnings = &warnings;
    auto handle = std::make_unique<lode_model>();
    handle->model = std::make_unique<lode::Model>(lode::io::read_mesh(path, o));
    for (const std::string& w : warnings) handle->warnings += w + "\n";
    handle->units = lode::io::length_unit_of(path);
    made = handle.release();
  });
  return hand_over(status, made, out, message, error, error_size);
}

int lode_model_create(const double* xyz, size_t nv, const uint32_t* tri, size_t nf, lode_model** out) {
  return lode_model_create_ex(xyz, nv, tri, nf, out, nullptr, 0);
}

void lode_model_destroy(lode_model* model) { delete model; }

int lode_model_set_threads(lode_model* model, int threads) {
  if (!model) return LODE_INVALID_INPUT;
  return guarded(model->error, [&] {
    require(threads >= 0, "lode_model_set_threads: threads is negative");
    if (threads != model->threads || !model->arena) {
      model->arena.reset();
      model->threads = threads;
    }
  });
}

int lode_model_update(lode_model* model, const double* xyz, const uint32_t* start, const uint8_t* closed,
                      size_t npolylines, const lode_update_params* params) {
  if (!model) return LODE_INVALID_INPUT;
  return guarded(model->error, [&] {
    require(model->model != nullptr, "lode_model_update: the model is empty");
    require(npolylines > 0, "lode_model_update: no control polylines");
    require(start != nullptr && closed != nullptr, "lode_model_update: start or closed is NULL");
    require(start[0] == 0, "lode_model_update: start[0] must be 0");
    for (std::size_t i = 0; i < npolylines; ++i)
      require(start[i + 1] >= start[i], "lode_model_update: start must not decrease");
    const std::size_t points = start[npolylines];
    require(points == 0 || xyz != nullptr, "lode_model_update: xyz is NULL");
    const lode_update_params c = params ? *params : lode_update_params_default();
    lode::UpdateParams p = to_params(c);
    if (raised(c.cancel)) throw lode::Cancelled("update: cancelled before it started");

    lode::Polylines lines;
    lines.x.resize(points);
    lines.y.resize(points);
    lines.z.resize(points);
    for (std::size_t i = 0; i < points; ++i) {
      lines.x[i] = xyz[3 * i];
      lines.y[i] = xyz[3 * i + 1];
      lines.z[i] = xyz[3 * i + 2];
    }
    lines.start.assign(start, start + npolylines + 1);
    lines.closed.resize(npolylines);
    for (std::size_t i = 0; i < npolylines; ++i) lines.closed[i] = closed[i] ? 1 : 0;

    // The pipeline polls a std::atomic<bool> after each stage's progress call: mirror the
    // caller's int flag into it there.
    std::atomic<bool> cancel{false};
    p.control.cancel = &cancel;
    std::string stage;
    p.control.progress = [&](std::string_view name, double fraction) {
      if (c.progress) {
        stage.assign(name);
        c.progress(stage.c_str(), fraction, c.progress_user_data);
      }
      if (raised(c.cancel)) cancel.store(true);
    };

    if (!model->arena) {
      model->arena = model->threads > 0 ? std::make_unique<tbb::task_arena>(model->threads)
                                        : std::make_unique<tbb::task_arena>();
    }
    const auto t0 = std::chrono::steady_clock::now();
    lode::UpdateReport r;
    model->arena->execute([&] { r = model->model->update(lines, p); });
    lode_update_report& out = model->report;
    out.input_vertices = r.input_vertices;
    out.input_faces = r.input_faces;
    out.output_vertices = r.output_vertices;
    out.output_faces = r.output_faces;
    out.samples = r.samples;
    out.deformation_points = r.deformation_points;
    out.roi_vertices = r.roi_vertices;
    out.vertices_moved = r.vertices_moved;
    out.max_displacement = r.max_displacement;
    out.max_projection_distance = r.max_projection_distance;
    out.max_snap_gap = r.max_snap_gap;
    out.snap_ratio = r.snap_ratio;
    out.volume_before = r.volume_before;
    out.volume_after = r.volume_after;
    out.output_valid = r.output_valid ? 1 : 0;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
}

int lode_model_update_from_file(lode_model* model, const char* lines_path, const char* element,
                                const lode_update_params* params) {
  if (!model) return LODE_INVALID_INPUT;
  lode::Polylines lines;
  const int read = guarded(model->error, [&] {
    require(lines_path != nullptr, "lode_model_update_from_file: lines_path is NULL");
    std::vector<std::string> warnings;
    lode::io::ReadOptions o;
    if (element) o.element = element;
    o.warnings = &warnings;
    lines = lode::io::read_polylines(lines_path, o);
    model->warnings.clear();
    for (const std::string& w : warnings) model->warnings += w + "\n";
  });
  if (read != LODE_OK) return read;
  // The arrays lode_model_update takes, so both entry points check and run one path.
  std::vector<double> xyz;
  std::vector<uint8_t> closed;
  try {
    xyz.resize(3 * lines.num_points());
    closed.assign(lines.closed.begin(), lines.closed.end());
  } catch (const std::bad_alloc&) {
    set_error(model->error, "out of memory");
    return LODE_INTERNAL;
  }
  for (std::size_t i = 0; i < lines.num_points(); ++i) {
    xyz[3 * i] = lines.x[i];
    xyz[3 * i + 1] = lines.y[i];
    xyz[3 * i + 2] = lines.z[i];
  }
  return lode_model_update(model, xyz.data(), lines.start.data(), closed.data(), lines.num_polylines(), params);
}

const char* lode_model_warnings(const lode_model* model) { return model ? model->warnings.c_str() : ""; }

const char* lode_model_units(const lode_model* model) { return model ? model->units.c_str() : ""; }

int lode_model_last_report(const lode_model* model, lode_update_report* out) {
  if (!model || !out) return LODE_INVALID_INPUT;
  *out = model->report;
  return LODE_OK;
}

size_t lode_model_vertex_count(const lode_model* model) {
  return model && model->model ? model->model->mesh().num_vertices() : 0;
}

size_t lode_model_face_count(const lode_model* model) {
  return model && model->model ? model->model->mesh().num_faces() : 0;
}

int lode_model_copy_vertices(lode_model* model, double* xyz, size_t capacity) {
  if (!model) return LODE_INVALID_INPUT;
  return guarded(model->error, [&] {
    require(model->model != nullptr, "lode_model_copy_vertices: the model is empty");
    const lode::Mesh& m = model->model->mesh();
    require(xyz != nullptr, "lode_model_copy_vertices: xyz is NULL");
    require(capacity >= 3 * m.num_vertices(), "lode_model_copy_vertices: capacity is less than 3 * vertex count");
    for (std::size_t i = 0; i < m.num_vertices(); ++i) {
      xyz[3 * i] = m.x[i];
      xyz[3 * i + 1] = m.y[i];
      xyz[3 * i + 2] = m.z[i];
    }
  });
}

int lode_model_copy_faces(lode_model* model, uint32_t* tri, size_t capacity) {
  if (!model) return LODE_INVALID_INPUT;
  return guarded(model->error, [&] {
    require(model->model != nullptr, "lode_model_copy_faces: the model is empty");
    const lode::Mesh& m = model->model->mesh();
    require(tri != nullptr, "lode_model_copy_faces: tri is NULL");
    require(capacity >= m.tri.size(), "lode_model_copy_faces: capacity is less than 3 * face count");
    std::copy(m.tri.begin(), m.tri.end(), tri);
  });
}

const char* lode_last_error(const lode_model* model) { return model ? model->error.c_str() : "no model (NULL handle)"; }

}  // extern "C"
