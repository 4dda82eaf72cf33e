#include "brickkit/report.hpp"

namespace brickkit {

nlohmann::json ToJson(const Report& r) {
  nlohmann::json picks = nlohmann::json::array();
  for (const PickRecord& p : r.picks)
    picks.push_back({{"colour", p.colour},
                     {"attempts", p.attempts},
                     {"outcome", p.outcome},
                     {"size", p.size},
                     {"target", p.target_B},
                     {"phases_s", p.phases_s},
                     {"cycle_s", p.cycle_s}});
  nlohmann::json j = {{"order", r.order},
                      {"fulfilled", r.fulfilled},
                      {"delivered", r.delivered},
                      {"picks", picks},
                      {"sim_time_s", r.sim_time_s},
                      {"wall_time_s", r.wall_time_s},
                      {"mean_cycle_s", r.mean_cycle_s},
                      {"limit_violations", r.limit_violations},
                      {"protective_stops", r.protective_stops},
                      {"pushes", r.pushes},
                      {"set_aside", r.set_aside},
                      {"reconnects", r.reconnects},
                      {"errors", r.errors},
                      {"warnings", r.warnings},
                      {"shortfall", r.shortfall},
                      {"stop_reason", r.stop_reason}};
  if (r.bin_truth) j["bin_truth"] = *r.bin_truth;
  for (const auto& [k, v] : r.meta.items()) j[k] = v;
  return j;
}

}  // namespace brickkit
