#include "freeswing/dwwikp/map_json.hpp"

#include <cmath>

#include "freeswing/core/error.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

const char* kappa_scale_name(KappaScale k) { return k == KappaScale::Log ? "log" : "linear"; }

KappaScale parse_kappa_scale(const std::string& s) {
  if (s == "log") return KappaScale::Log;
  if (s == "linear") return KappaScale::Linear;
  throw InputError("kappa_scale: expected 'log' or 'linear', got '" + s + "'");
}

void write_json(JsonWriter& j, const IkpiNormalization& n) {
  j.begin_object();
  j.key("manipulability").array(std::vector<double>{n.manipulability.lo, n.manipulability.hi});
  j.key("condition_number").array(std::vector<double>{n.condition_number.lo, n.condition_number.hi});
  j.key("min_singular_value").array(std::vector<double>{n.min_singular_value.lo, n.min_singular_value.hi});
  j.field("kappa_scale", kappa_scale_name(n.kappa_scale));
  j.end_object();
}

void write_json(JsonWriter& j, const MapOptions& o) {
  j.begin_object();
  j.field("mode", map_mode_name(o.mode)).field("samples", static_cast<long long>(o.samples));
  j.field("seed", static_cast<long long>(o.seed)).field("cell_m", o.cell).key("box_m");
  if (o.has_box)
    j.array(std::vector<double>{o.box_lo.x(), o.box_lo.y(), o.box_lo.z(), o.box_hi.x(), o.box_hi.y(), o.box_hi.z()});
  else
    j.null();
  j.key("ranges");
  if (o.has_ranges) write_json(j, o.ranges); else j.null();
  j.field("kappa_scale", kappa_scale_name(o.kappa_scale)).field("characteristic_length_m", o.char_length);
  j.field("memory_cap_bytes", o.memory_cap_bytes).field("branch_max_step_deg", rad_to_deg(o.branch_max_step));
  j.field("branch_solver", o.branch_per_cell ? "per-cell" : "continuation");
  j.field("collision", o.collision != nullptr);
  j.end_object();
}

void write_json_fields(JsonWriter& j, const DwwikpMap& m) {
  const GridSpec& g = m.grid;
  j.field("mode", map_mode_name(m.mode)).field("origin", g.origin).field("cell", g.cell);
  j.key("shape").array(std::vector<long long>{g.shape[0], g.shape[1], g.shape[2]});
  const Eigen::Vector3d hi = g.max_corner();
  j.key("box").array(std::vector<double>{g.origin.x(), g.origin.y(), g.origin.z(), hi.x(), hi.y(), hi.z()});
  j.field("cells", static_cast<long long>(g.size()));
  j.field("reachable_cells", static_cast<long long>(m.reachable_cells()));
  j.field("continuum_cells", static_cast<long long>(m.continuum_cells));
  if (!m.collision.empty() || m.collision_cells_as_read >= 0) {
    long long cells = m.collision.empty() ? m.collision_cells_as_read : 0;  // cells left empty only by collisions
    for (std::size_t c = 0; c < m.collision.size(); ++c) cells += m.collision[c] > 0 && std::isnan(m.ikpi[c]);
    j.field("collision_cells", cells);
  }
  j.field("samples", static_cast<long long>(m.samples)).field("coverage_ratio", m.coverage_ratio());
  j.key("sample_bbox").array(std::vector<double>{m.sample_lo.x(), m.sample_lo.y(), m.sample_lo.z(),
                                                 m.sample_hi.x(), m.sample_hi.y(), m.sample_hi.z()});
  j.key("ranges");
  write_json(j, m.normalization);
  j.field("kappa_scale", kappa_scale_name(m.normalization.kappa_scale));
  if (m.mode == MapMode::FixedAttitudeBranch) {
    const BranchInfo& B = m.branch;
    const Index3 sc = g.unflat(B.start_cell);
    j.key("branch").begin_object()
        .key("start_cell").array(std::vector<long long>{sc[0], sc[1], sc[2]})
        .field("start_distance_deg", rad_to_deg(B.start_distance))
        .field("start_continued", B.start_continued)
        .field("max_step_deg", rad_to_deg(B.max_step))
        .field("rejected_steps", static_cast<long long>(B.rejected_steps))
        .field("rejected_seams", static_cast<long long>(B.rejected_seams))
        .field("solver", B.per_cell ? "per-cell" : "continuation")
        .end_object();
  }
}

void write_json(JsonWriter& j, const DwwikpMap& m) {
  j.begin_object();
  write_json_fields(j, m);
  j.end_object();
}

}  // namespace freeswing
