// The journaled writes every edit kernel makes (split.cpp, collapse.cpp): each records what it
// overwrites so roll_back can restore the mesh bit for bit. Only entries below the journal's
// starting sizes are recorded: appended elements are simply truncated away on roll-back.
#pragma once

#include "kernels/edit/edit_mesh.hpp"

namespace lode::kernels::journaled {

inline void set_opp(EditMesh& m, uint32_t c, uint32_t value) {
  if (m.journal && c < 3 * m.journal->faces) m.journal->opp.emplace_back(c, m.ct.opp[c]);
  m.ct.opp[c] = value;
}
inline void set_status(EditMesh& m, uint32_t c, EdgeStatus value) {
  if (m.journal && c < 3 * m.journal->faces) m.journal->status.emplace_back(c, m.ct.edge_status[c]);
  m.ct.edge_status[c] = value;
}
inline void set_tri(EditMesh& m, uint32_t c, uint32_t v) {
  if (m.journal && c < 3 * m.journal->faces) m.journal->tri.emplace_back(c, m.tri[c]);
  m.tri[c] = v;
}
inline void set_vcorner(EditMesh& m, uint32_t v, uint32_t c) {
  if (m.journal && v < m.journal->vertices) m.journal->vcorner.emplace_back(v, m.ct.vcorner[v]);
  m.ct.vcorner[v] = c;
}

}  // namespace lode::kernels::journaled
