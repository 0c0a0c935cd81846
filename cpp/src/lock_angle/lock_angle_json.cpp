#include "freeswing/lock_angle/lock_angle_json.hpp"

#include "freeswing/core/units.hpp"

namespace freeswing {

namespace {

void indices(JsonWriter& j, const DegradedIndices& d) {
  j.field("manipulability", d.manipulability).field("condition_number", d.condition_number);
  j.field("min_singular_value", d.min_singular_value);
}

// A member of set B as the choice saw it.
void write_member(JsonWriter& j, const LockAngleResult& L, int s) {
  const LockConfiguration& m = L.set_a[s];
  double vol = NAN;
  bool reachable = true;
  for (const auto& c : L.candidates)
    if (c.angle == L.angles[m.angle_index]) vol = c.volume, reachable = c.reachable;
  j.begin_object().field("angle_deg", L.angles_deg[m.angle_index]);
  j.key("configuration_deg").array(rad_to_deg(m.q));
  j.field("motion_deg", rad_to_deg(m.motion)).field("time_s", m.time).field("ikpi", m.ikpi).field("volume_m3", vol);
  j.field("reachable", reachable).field("pareto", m.pareto).end_object();
}

void thresholds(JsonWriter& j, ThresholdRule rule, double top_fraction, double margin) {
  j.field("rule", to_string(rule));
  if (rule == ThresholdRule::TopFraction) j.field("top_fraction", top_fraction);
  if (rule == ThresholdRule::Relative) j.field("margin", margin);
}

}  // namespace

void write_json(JsonWriter& j, const LockAngleOptions& o) {
  j.begin_object();
  j.field("step_deg", rad_to_deg(o.step)).key("range_deg");
  if (o.has_range) j.array(std::vector<double>{rad_to_deg(o.range_lo), rad_to_deg(o.range_hi)}); else j.null();
  j.key("thresholds").begin_object();
  thresholds(j, o.threshold_rule, o.top_fraction, o.relative_margin);
  if (o.threshold_rule == ThresholdRule::Relative) j.field("branch_margin", o.branch_margin);
  if (o.threshold_rule == ThresholdRule::Absolute) j.field("manipulability", o.w_min).field("condition_number", o.kappa_max).field("min_singular_value", o.s_min);
  j.end_object();
  j.field("characteristic_length_m", o.char_length).field("samples", static_cast<long long>(o.samples));
  j.field("seeds", o.seeds).field("seed", static_cast<long long>(o.seed)).field("cell_m", o.cell);
  j.field("tie_sigma", o.tie_sigma).field("choose", to_string(o.choose)).field("ikpi_samples", static_cast<long long>(o.ikpi_samples));
  j.field("converge", o.converge).field("converge_tol", o.converge_tol);
  j.field("max_samples", static_cast<long long>(o.max_samples)).field("memory_cap_bytes", o.memory_cap_bytes);
  j.key("reachable_bands_deg").begin_array();
  for (const auto& [lo, hi] : o.reachable_bands) j.array(std::vector<double>{rad_to_deg(lo), rad_to_deg(hi)});
  j.end_array();
  j.end_object();
}

void write_json_fields(JsonWriter& j, const LockAngleResult& r) {
  j.field("ok", r.ok).field("message", r.message).field("failed_joint", "J" + std::to_string(r.locked + 1));
  j.field("set_a_count", r.set_a_count).field("set_b_count", r.set_b_count).field("set_c_count", r.set_c_count);
  j.field("set_a_colliding", r.set_a_colliding).field("set_b_colliding", r.set_b_colliding);
  j.field("set_a_families", r.set_a_families).field("set_a_samples", r.set_a_samples);
  // The thresholds that made set B: the given ones, or those the rule found.
  j.key("thresholds").begin_object();
  thresholds(j, r.threshold_rule, r.top_fraction, r.relative_margin);
  if (r.threshold_rule == ThresholdRule::Relative)
    j.field("branch_margin", r.branch_margin).field("branch_added", r.branch_added);
  j.field("manipulability", r.w_min).field("condition_number", r.kappa_max)
      .field("min_singular_value", r.s_min).end_object();
  j.key("best_angle_deg");
  if (r.ok) j.value(r.candidates[r.best].angle_deg); else j.null();
  j.key("best_configuration_deg");
  if (r.ok) j.array(rad_to_deg(r.best_q)); else j.null();
  j.key("best_indices");
  if (r.ok) {
    j.begin_object();
    indices(j, r.set_a[r.best_configuration].indices);
    j.end_object();
  } else {
    j.null();
  }
  j.key("best_ikpi");
  if (r.ok) j.value(r.set_a[r.best_configuration].ikpi); else j.null();
  if (r.ok) {
    // The choice among the tied angles and their set-B configurations: the winner and the one
    // the other rule would take, with the trade-off.
    j.key("choice").begin_object().field("rule", to_string(r.rule)).field("from_post_brake", r.from_braked);
    j.key("motion_from_deg").array(rad_to_deg(r.motion_from));
    j.field("reachable_bands_given", r.reachable_bands_given).field("chose_unreachable", r.chose_unreachable);
    j.key("winner");
    write_member(j, r, r.best_configuration);
    j.key("other_rule");
    write_member(j, r, r.other_rule_configuration);
    // The trade-off among the competitors: none of these is dominated on (volume, IKPI, motion,
    // time); the winner is the one the rule names among them.
    j.key("pareto").begin_array();
    for (int m : r.pareto) write_member(j, r, m);
    j.end_array();
    j.end_object();
    j.key("tied_configurations").begin_array();
    for (const auto& c : r.candidates)
      if (c.tied)
        for (int m : c.configurations) write_member(j, r, m);
    j.end_array();
  }
  j.key("candidates").begin_array();
  for (const auto& c : r.candidates) {
    j.begin_object().field("angle_deg", c.angle_deg).field("volume_m3", c.volume);
    j.field("volume_std_m3", c.volume_std).key("volumes_m3").array(c.volumes);
    j.field("b_configurations", static_cast<long long>(c.configurations.size()));
    j.field("tied", c.tied).field("reachable", c.reachable).field("best_ikpi", c.best_ikpi).end_object();
  }
  j.end_array();
  j.key("grid").begin_object().field("origin", r.grid.origin).field("cell", r.grid.cell);
  j.key("shape").array(std::vector<long long>{r.grid.shape[0], r.grid.shape[1], r.grid.shape[2]});
  j.end_object();
  j.field("samples", static_cast<long long>(r.samples)).field("seeds", r.seeds);
  j.key("convergence").begin_array();
  for (const auto& c : r.convergence)
    j.begin_object().field("samples", static_cast<long long>(c.samples)).field("best_volume_m3", c.best_volume)
        .field("best_angle_deg", grid_deg(r, c.best_angle)).end_object();
  j.end_array();
  j.key("best_by_index").begin_object();
  if (r.best_by_w >= 0) {
    const std::pair<const char*, int> best[] = {
        {"manipulability", r.best_by_w}, {"condition_number", r.best_by_kappa}, {"min_singular_value", r.best_by_s}};
    for (const auto& [name, i] : best) {
      j.key(name).begin_object().field("angle_deg", r.angles_deg[r.set_a[i].angle_index]);
      indices(j, r.set_a[i].indices);
      j.end_object();
    }
  }
  j.end_object();
  j.key("timings_s").begin_object().field("ik_s", r.time_ik).field("volume_s", r.time_volume)
      .field("total_s", r.time_total).end_object();
}

void write_json(JsonWriter& j, const LockAngleResult& r) {
  j.begin_object();
  write_json_fields(j, r);
  j.end_object();
}

}  // namespace freeswing
