// The campaign's records and what is made of them: one JSON record per trial (a line of
// trials.jsonl), the summary of DESIGN.md, and the self-contained HTML report. Everything here
// works on the records alone, so a merge of shards gives the same summary as one big run.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "brickkit/trial.hpp"

namespace brickkit::cli {

// Whether an injected fault shows in the report (the control side's view, never the truth):
//   slip, drop          a pick ended slipped, dropped, missed or gave_up
//   blackout, freeze    the camera monitor flagged a black or stale frame (report.warnings)
//   disconnect, timeout the run ended in a backend fault, or it reconnected (report.reconnects)
//   add                 the controller's perception saw the dropped brick on the table
//                       afterwards (`seen`, from the trial), or it fell in the bin and the
//                       report says the bin holds more than ordered
//   remove              no brick was reported placed from where the brick was taken away
//                       (record.xy; the grasp there missed or it was never tried again) and the
//                       kit is not a wrong kit
//   noise, latency      no check on the control side yet: never detected
bool FaultDetected(const std::string& kind, const nlohmann::json& report, int exit_code,
                   bool wrong_kit, const FaultRecord& record = {}, bool seen = false);

// A kit reported fulfilled whose bin truth differs from the order, or a bin holding more of a
// colour than ordered without the report saying so ("the bin holds ...").
bool IsWrongKit(const nlohmann::json& report);

// One line of trials.jsonl. `frame`: the failure's annotated frame, relative to the campaign's
// folder ("" if none).
nlohmann::json TrialRecord(const TrialResult& result, const std::string& family,
                           const std::string& frame);

// summary.json of DESIGN.md plus faults_injected, faults_undetected, by_fault.
nlohmann::json Summarise(const std::vector<nlohmann::json>& trials);

// report.html: one page with tables, inline SVG charts and the failed trials' frames as base64
// PNG thumbnails (read from out_dir/record.frame).
std::string RenderHtml(const nlohmann::json& summary, const std::vector<nlohmann::json>& trials,
                       const std::string& out_dir);

}  // namespace brickkit::cli
