#include "cli/campaign_summary.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace brickkit::cli {

using nlohmann::json;

namespace {

int Count(const json& order, const std::string& colour) {
  return order.contains(colour) ? order.at(colour).get<int>() : 0;
}

// The same kit: every colour's count equal (zero counts and absent colours alike).
bool SameKit(const json& a, const json& b) {
  for (const json* x : {&a, &b})
    for (const auto& [c, n] : x->items())
      if (Count(a, c) != Count(b, c)) return false;
  return true;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];  // nearest rank
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Base64(const std::vector<uchar>& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = bytes[i] << 16 | bytes[i + 1] << 8 | bytes[i + 2];
    for (int s : {18, 12, 6, 0}) out += k[(v >> s) & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = bytes[i] << 16;
    out += k[(v >> 18) & 63], out += k[(v >> 12) & 63], out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = bytes[i] << 16 | bytes[i + 1] << 8;
    out += k[(v >> 18) & 63], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += '=';
  }
  return out;
}

std::string Fixed(double v, int digits = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

std::string OrderText(const json& order) {
  std::string s;
  for (const auto& [c, n] : order.items()) s += (s.empty() ? "" : ", ") + c + " " + n.dump();
  return s.empty() ? "nothing" : s;
}

// A horizontal bar chart: label, fraction in [0, 1], text at the bar's end.
std::string BarChart(const std::vector<std::tuple<std::string, double, std::string>>& bars) {
  const int row = 22, label_w = 150, bar_w = 360;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << label_w + bar_w + 110 << "' height='"
    << row * bars.size() + 8 << "'>";
  int y = 4;
  for (const auto& [label, f, text] : bars) {
    s << "<text x='0' y='" << y + 15 << "' font-size='13'>" << Escape(label) << "</text>"
      << "<rect x='" << label_w << "' y='" << y << "' width='" << bar_w << "' height='" << row - 6
      << "' fill='#eee'/><rect x='" << label_w << "' y='" << y << "' width='"
      << Fixed(bar_w * std::clamp(f, 0.0, 1.0), 1) << "' height='" << row - 6 << "' fill='"
      << (f >= 0.99  ? "#3a3"
          : f >= 0.9 ? "#da3"
                     : "#c33")
      << "'/><text x='" << label_w + bar_w + 6 << "' y='" << y + 15 << "' font-size='13'>"
      << Escape(text) << "</text>";
    y += row;
  }
  s << "</svg>";
  return s.str();
}

std::string Histogram(const std::vector<double>& v) {
  if (v.empty()) return "<p>no placed picks</p>";
  const double lo = std::floor(*std::min_element(v.begin(), v.end()) * 4) / 4;
  const double hi = std::ceil(*std::max_element(v.begin(), v.end()) * 4) / 4 + 0.25;
  const int bins = std::clamp(static_cast<int>(std::round((hi - lo) / 0.25)), 1, 60);
  const double w = (hi - lo) / bins;
  std::vector<int> n(bins, 0);
  for (double x : v) ++n[std::clamp(static_cast<int>((x - lo) / w), 0, bins - 1)];
  const int top = *std::max_element(n.begin(), n.end());
  const int W = 600, H = 180, left = 40, bottom = 30;
  const double bw = static_cast<double>(W - left) / bins;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H + bottom
    << "'><text x='0' y='12' font-size='11'>" << top << "</text>";
  for (int i = 0; i < bins; ++i) {
    const double h = static_cast<double>(H - 20) * n[i] / top;
    s << "<rect x='" << Fixed(left + i * bw, 1) << "' y='" << Fixed(H - h, 1) << "' width='"
      << Fixed(bw - 1, 1) << "' height='" << Fixed(h, 1) << "' fill='#47a'><title>"
      << Fixed(lo + i * w) << "-" << Fixed(lo + (i + 1) * w) << " s: " << n[i] << "</title></rect>";
  }
  for (int i = 0; i <= bins; i += std::max(1, bins / 8))
    s << "<text x='" << Fixed(left + i * bw, 1) << "' y='" << H + 16 << "' font-size='11'>"
      << Fixed(lo + i * w) << "</text>";
  s << "<text x='" << W / 2 << "' y='" << H + bottom - 2
    << "' font-size='11'>cycle time of placed picks, s</text></svg>";
  return s.str();
}

std::string Thumbnail(const std::string& path) {
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) return "(frame missing)";
  cv::Mat small;
  cv::resize(img, small, cv::Size(240, img.rows * 240 / std::max(1, img.cols)), 0, 0,
             cv::INTER_AREA);
  std::vector<uchar> png;
  cv::imencode(".png", small, png);
  return "<img alt='annotated frame' src='data:image/png;base64," + Base64(png) + "'>";
}

void Add(json& counts, const char* key, int n) {
  counts[key] = (counts.contains(key) ? counts[key].get<int>() : 0) + n;
}

}  // namespace

bool IsWrongKit(const json& report) {
  if (!report.contains("bin_truth") || report["bin_truth"].is_null()) return false;
  const json& truth = report["bin_truth"];
  const json& order = report["order"];
  if (report.value("fulfilled", false) && !SameKit(truth, order)) return true;
  bool excess = false;
  for (const auto& [c, n] : truth.items()) excess = excess || n.get<int>() > Count(order, c);
  if (!excess) return false;
  for (const json& e : report.value("errors", json::array()))
    if (e.get<std::string>().rfind("the bin holds", 0) == 0) return false;  // reported
  return true;
}

bool FaultDetected(const std::string& kind, const json& report, int exit_code, bool wrong_kit,
                   const FaultRecord& record, bool seen) {
  if (kind == "slip" || kind == "drop") {
    for (const json& p : report.value("picks", json::array())) {
      const std::string o = p.value("outcome", "");
      if (o == "slipped" || o == "dropped" || o == "missed" || o == "gave_up") return true;
    }
    return false;
  }
  if (kind == "blackout" || kind == "freeze")
    return !report.value("warnings", json::array()).empty();
  // Stopped with a backend fault, or reconnected and said so.
  if (kind == "disconnect" || kind == "timeout")
    return exit_code == 3 || report.value("reconnects", 0) > 0;
  if (kind == "add") {
    if (seen) return true;
    for (const json& e : report.value("errors", json::array()))
      if (e.get<std::string>().rfind("the bin holds", 0) == 0) return true;
    return false;
  }
  if (kind == "remove") {
    if (wrong_kit) return false;
    if (!record.xy) return true;
    constexpr double kSamePlace = 0.015;  // m
    for (const json& p : report.value("picks", json::array())) {
      const json target = p.value("target", json());
      if (p.value("outcome", "") != "placed" || !target.is_array() || target.size() < 2) continue;
      const Eigen::Vector2d at(target[0].get<double>(), target[1].get<double>());
      if ((at - *record.xy).norm() < kSamePlace) return false;  // counted on a brick not there
    }
    return true;
  }
  // take: the kit is not claimed whole without the brick taken (it was replaced, or the run
  // stopped saying the bin shows fewer than were released).
  if (kind == "take") return !wrong_kit;
  return false;  // noise, latency: nothing on the control side looks for them yet
}

json TrialRecord(const TrialResult& result, const std::string& family, const std::string& frame) {
  const json r = ToJson(result.report);
  const bool wrong = IsWrongKit(r);
  json picks = json::array(), cycles = json::array();
  for (const json& p : r["picks"]) {
    picks.push_back({{"colour", p["colour"]},
                     {"attempts", p["attempts"]},
                     {"outcome", p["outcome"]},
                     {"cycle_s", p["cycle_s"]}});
    if (p["outcome"] == "placed") cycles.push_back(p["cycle_s"]);
  }
  std::string outcome = result.exit_code == 3        ? "backend_fault"
                        : r["fulfilled"].get<bool>() ? "fulfilled"
                                                     : "not_fulfilled";
  if (wrong) outcome = "wrong_kit";
  json rec = {{"seed", r["seed"]},
              {"scene", r["scene"]},
              {"family", family},
              {"order", r["order"]},
              {"outcome", outcome},
              {"exit_code", result.exit_code},
              {"fulfilled", r["fulfilled"]},
              {"wrong_kit", wrong},
              {"delivered", r["delivered"]},
              {"bin_truth", r.value("bin_truth", json())},
              {"picks", picks},
              {"cycle_s", cycles},
              {"mean_cycle_s", r["mean_cycle_s"]},
              {"sim_time_s", r["sim_time_s"]},
              {"wall_time_s", r["wall_time_s"]},
              {"limit_violations", r["limit_violations"]},
              {"pushes", r.value("pushes", 0)},
              {"set_aside", r.value("set_aside", 0)},
              {"errors", r["errors"]},
              {"warnings", r["warnings"]},
              {"fault", nullptr},
              {"reason", nullptr},
              {"frame", frame.empty() ? json() : json(frame)}};
  if (result.fault) {
    const std::string kind = ToString(result.fault->kind);
    const bool injected = result.fault_record.injected;
    rec["fault"] = {{"kind", kind},
                    {"injected", injected},
                    {"detected", injected && FaultDetected(kind, r, result.exit_code, wrong,
                                                           result.fault_record, result.fault_seen)},
                    {"detail", result.fault_record.detail}};
  }
  if (outcome != "fulfilled") {
    std::string reason =
        wrong ? "wrong kit: bin holds " + OrderText(rec["bin_truth"]) + "; " : std::string();
    const std::string stop = r["stop_reason"].get<std::string>();
    const std::string first = r["errors"].empty() ? "" : r["errors"][0].get<std::string>();
    reason += first.rfind(stop, 0) == 0 ? first : first.empty() ? stop : stop + ": " + first;
    rec["reason"] = reason;
  }
  return rec;
}

json Summarise(const std::vector<json>& trials) {
  int fulfilled = 0, wrong = 0, injected = 0, undetected = 0, limit_violations = 0;
  std::vector<double> cycles;
  json by_family = json::object(), by_fault = json::object(), failures = json::array();
  json missed = json::array();
  for (const json& t : trials) {
    const bool ok = t["outcome"] == "fulfilled";
    const bool w = t.value("wrong_kit", false);
    fulfilled += ok;
    wrong += w;
    limit_violations += t.value("limit_violations", 0);
    for (const json& c : t["cycle_s"]) cycles.push_back(c.get<double>());
    json& fam = by_family[t.value("family", "")];
    Add(fam, "trials", 1);
    Add(fam, "fulfilled", (ok ? 1 : 0));
    Add(fam, "wrong_kits", (w ? 1 : 0));
    if (!ok) failures.push_back({{"seed", t["seed"]}, {"reason", t["reason"]}});
    if (t["fault"].is_null()) continue;
    const json& f = t["fault"];
    json& k = by_fault[f["kind"].get<std::string>()];
    const bool inj = f["injected"].get<bool>(), det = f["detected"].get<bool>();
    Add(k, "trials", 1);
    Add(k, "injected", (inj ? 1 : 0));
    Add(k, "detected", (det ? 1 : 0));
    Add(k, "fulfilled", (ok ? 1 : 0));
    Add(k, "wrong_kits", (w ? 1 : 0));
    injected += inj;
    if (inj && !det) {
      ++undetected;
      missed.push_back({{"seed", t["seed"]}, {"kind", f["kind"]}});
    }
  }
  double mean = 0;
  for (double c : cycles) mean += c;
  mean = cycles.empty() ? 0 : mean / cycles.size();
  return {{"trials", trials.size()},       {"fulfilled", fulfilled},
          {"wrong_kits", wrong},           {"limit_violations", limit_violations},
          {"mean_cycle_s", mean},          {"p95_cycle_s", Percentile(cycles, 0.95)},
          {"picks_placed", cycles.size()}, {"by_family", by_family},
          {"by_fault", by_fault},          {"failures", failures},
          {"faults_injected", injected},   {"faults_undetected", undetected},
          {"undetected", missed}};
}

std::string RenderHtml(const json& summary, const std::vector<json>& trials,
                       const std::string& out_dir) {
  std::ostringstream h;
  const int n = summary["trials"].get<int>();
  const auto pct = [](int a, int b) { return b ? Fixed(100.0 * a / b, 1) + "%" : "-"; };
  h << "<!DOCTYPE html><html><head><meta charset='utf-8'><title>brickkit campaign</title>"
    << "<style>body{font-family:sans-serif;margin:2em;max-width:1100px}"
    << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;"
    << "font-size:13px;text-align:left}th{background:#f4f4f4}.bad{color:#c33}</style></head><body>"
    << "<h1>brickkit campaign</h1><table>";
  for (const char* k :
       {"scene", "seed0", "shard", "jobs", "wall_time_s", "trials_per_minute", "merged_from"})
    if (summary.contains(k))
      h << "<tr><th>" << k << "</th><td>" << Escape(summary[k].dump()) << "</td></tr>";
  const int injected = summary["faults_injected"].get<int>();
  h << "<tr><th>trials</th><td>" << n << "</td></tr><tr><th>fulfilled</th><td>"
    << summary["fulfilled"] << " (" << pct(summary["fulfilled"].get<int>(), n)
    << ")</td></tr><tr><th>wrong kits</th><td>" << summary["wrong_kits"]
    << "</td></tr><tr><th>limit violations</th><td>" << summary.value("limit_violations", 0)
    << "</td></tr><tr><th>cycle time</th><td>mean " << Fixed(summary["mean_cycle_s"].get<double>())
    << " s, p95 " << Fixed(summary["p95_cycle_s"].get<double>()) << " s over "
    << summary["picks_placed"] << " placed picks</td></tr><tr><th>faults</th><td>" << injected
    << " injected, " << summary["faults_undetected"] << " undetected ("
    << pct(injected - summary["faults_undetected"].get<int>(), injected)
    << " detected)</td></tr></table>";

  std::vector<double> cycles;
  for (const json& t : trials)
    for (const json& c : t["cycle_s"]) cycles.push_back(c.get<double>());
  h << "<h2>Cycle-time distribution</h2>" << Histogram(cycles);

  std::vector<std::tuple<std::string, double, std::string>> fam;
  for (const auto& [name, f] : summary["by_family"].items()) {
    const int a = f["fulfilled"], b = f["trials"];
    fam.emplace_back(name.empty() ? "(none)" : name, b ? double(a) / b : 0,
                     std::to_string(a) + "/" + std::to_string(b));
  }
  h << "<h2>Success by family</h2>" << BarChart(fam);
  if (!summary["by_fault"].empty()) {
    std::vector<std::tuple<std::string, double, std::string>> ok, det;
    h << "<h2>Success by fault</h2><table><tr><th>fault</th><th>trials</th><th>injected</th>"
      << "<th>detected</th><th>fulfilled</th><th>wrong kits</th></tr>";
    for (const auto& [name, f] : summary["by_fault"].items()) {
      const int t = f["trials"], i = f["injected"], d = f["detected"], u = f["fulfilled"];
      h << "<tr><td>" << name << "</td><td>" << t << "</td><td>" << i << "</td><td>" << d
        << "</td><td>" << u << "</td><td>" << f["wrong_kits"] << "</td></tr>";
      ok.emplace_back(name, t ? double(u) / t : 0, std::to_string(u) + "/" + std::to_string(t));
      det.emplace_back(name, i ? double(d) / i : 0, std::to_string(d) + "/" + std::to_string(i));
    }
    h << "</table><h3>fulfilled</h3>" << BarChart(ok) << "<h3>detected (of injected)</h3>"
      << BarChart(det);
  }

  h << "<h2>Failed trials</h2>";
  if (summary["failures"].empty())
    h << "<p>none</p>";
  else
    h << "<table><tr><th>seed</th><th>order</th><th>fault</th><th>reason</th><th>frame</th></tr>";
  for (const json& t : trials) {
    if (t["outcome"] == "fulfilled") continue;
    h << "<tr><td>" << t["seed"] << "</td><td>" << Escape(OrderText(t["order"])) << "</td><td>"
      << (t["fault"].is_null() ? "" : Escape(t["fault"]["kind"].get<std::string>())) << "</td><td>"
      << Escape(t["reason"].is_null() ? "" : t["reason"].get<std::string>()) << "</td><td>"
      << (t["frame"].is_null()
              ? std::string("(none)")
              : Thumbnail(
                    (std::filesystem::path(out_dir) / t["frame"].get<std::string>()).string()))
      << "</td></tr>";
  }
  if (!summary["failures"].empty()) h << "</table>";

  h << "<h2>All trials</h2><table><tr><th>seed</th><th>order</th><th>outcome</th>"
    << "<th>bin truth</th><th>fault</th><th>detected</th><th>mean cycle s</th><th>wall s</th></tr>";
  for (const json& t : trials) {
    const bool ok = t["outcome"] == "fulfilled";
    h << "<tr><td>" << t["seed"] << "</td><td>" << Escape(OrderText(t["order"])) << "</td><td"
      << (ok ? "" : " class='bad'") << ">" << t["outcome"].get<std::string>() << "</td><td>"
      << Escape(t["bin_truth"].is_null() ? "" : OrderText(t["bin_truth"])) << "</td><td>"
      << (t["fault"].is_null() ? ""
                               : Escape(t["fault"]["kind"].get<std::string>()) +
                                     (t["fault"]["injected"].get<bool>() ? "" : " (not injected)"))
      << "</td><td>"
      << (t["fault"].is_null()                 ? ""
          : t["fault"]["detected"].get<bool>() ? "yes"
                                               : "NO")
      << "</td><td>" << Fixed(t["mean_cycle_s"].get<double>()) << "</td><td>"
      << Fixed(t["wall_time_s"].get<double>()) << "</td></tr>";
  }
  h << "</table></body></html>\n";
  return h.str();
}

}  // namespace brickkit::cli
