// The fit report's header text (report_header.h).
#include "report_header.h"

#include <cstdio>
#include <utility>

#include "ctfit/fit/fit_summary.h"
#include "report_drawing.h"

namespace ctfit::report_internal {
namespace {

// OpenCV's Hershey fonts draw ASCII only.
std::string Ascii(std::string text) {
  const std::pair<std::string, std::string> swaps[] = {{"\u00b1", "+-"}, {"\u00b7", "*"}};
  for (const auto& [from, to] : swaps) {
    for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at))
      text.replace(at, from.size(), to);
  }
  return text;
}

// Each parameter group's verdict: "fitted", "prior", ... (per channel where
// its channels differ).
std::string GroupVerdict(const FitResult& r, const std::vector<int>& slots) {
  std::string out = ParameterStatusName(r.status[slots[0]]);
  for (int i : slots) {
    if (r.status[i] != r.status[slots[0]]) {
      out.clear();
      for (size_t c = 0; c < slots.size(); ++c)
        out += std::string(c ? " " : "") + "rgb"[c] + ":" + ParameterStatusName(r.status[slots[c]]);
      break;
    }
  }
  return out;
}

}  // namespace

// The outcome, each parameter with its verdict and value (+- sigma, as the
// CLI prints it), then the warnings.
std::vector<std::string> HeaderLines(const FitResult& result, const std::string& note, int width) {
  char outcome[200];
  std::snprintf(outcome,
                sizeof(outcome),
                "ctfit fit: rmse %.3g, %zu px (%zu saturated, as lower bounds), %d iterations (%s)",
                result.rmse,
                result.pixels,
                result.saturated_pixels,
                result.iterations,
                result.converged ? "converged" : result.termination.c_str());
  std::vector<std::string> lines = WrapToWidth({outcome + note}, "", kHeaderScale, width);
  const std::vector<std::string> summaries = ParameterSummaries(result);
  const std::vector<ParameterGroup> groups =
      ParameterGroups(result.material.colored_specular, result.material.model);
  std::vector<std::string> verdicts;
  for (size_t g = 0; g < summaries.size() && g < groups.size(); ++g)
    verdicts.push_back("[" + GroupVerdict(result, groups[g].slots) + "] " + Ascii(summaries[g]));
  for (const std::string& line : WrapToWidth(verdicts, "    ", kHeaderScale, width))
    lines.push_back(line);
  if (result.warnings.empty()) lines.push_back("no warnings");
  for (const std::string& w : result.warnings)
    for (const std::string& line : WrapToWidth({"warning: " + Ascii(w)}, "", kHeaderScale, width))
      lines.push_back(line);
  return lines;
}

}  // namespace ctfit::report_internal
