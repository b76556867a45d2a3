// A batch's summaries: every outcome as a JSON line, and a CSV table with
// one row per capture and one column per parameter and verdict.
#include <algorithm>
#include <set>

#include "ctfit/app/batch.h"
#include "ctfit/util/atomic_file.h"

namespace ctfit {
namespace {

using nlohmann::json;

// A parameter's columns: "m", or "kd_r", "kd_g", "kd_b" for a colour.
void Flatten(const std::string& prefix,
             const json& values,
             std::vector<std::pair<std::string, json>>* out) {
  for (const auto& [name, value] : values.items()) {
    if (value.is_array() && value.size() == 3) {
      const char* channel[] = {"_r", "_g", "_b"};
      for (int c = 0; c < 3; ++c) out->emplace_back(prefix + name + channel[c], value[size_t(c)]);
    } else {
      out->emplace_back(prefix + name, value);
    }
  }
}

std::vector<std::pair<std::string, json>> Cells(const CaptureOutcome& o) {
  std::vector<std::pair<std::string, json>> cells;
  for (const char* key :
       {"line", "name", "status", "exit_code", "seconds", "model", "rmse", "converged"})
    cells.emplace_back(key, o.value(key, json()));
  Flatten("", o.value("parameters", json::object()), &cells);
  Flatten("verdict_", o.value("verdicts", json::object()), &cells);
  cells.emplace_back("warnings", json(o.value("warnings", json::array()).size()));
  cells.emplace_back("error", o.value("error", json()));
  return cells;
}

std::string CsvCell(const json& v) {
  if (v.is_null()) return "";
  std::string text = v.is_string() ? v.get<std::string>() : v.dump();
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

void WriteBatchSummary(const std::string& out_dir, const std::vector<CaptureOutcome>& outcomes) {
  std::string lines;
  for (const CaptureOutcome& o : outcomes) lines += o.dump() + "\n";
  WriteTextFileAtomically(out_dir + "/summary.jsonl", lines);
  // Columns in the order they first appear: models differ in parameters.
  std::vector<std::string> columns;
  std::set<std::string> known;
  std::vector<std::vector<std::pair<std::string, json>>> rows;
  for (const CaptureOutcome& o : outcomes) {
    rows.push_back(Cells(o));
    for (const auto& cell : rows.back())
      if (known.insert(cell.first).second) columns.push_back(cell.first);
  }
  // "error" last, where a reader looks for it.
  if (const auto error = std::find(columns.begin(), columns.end(), "error");
      error != columns.end()) {
    columns.erase(error);
    columns.push_back("error");
  }
  std::string csv;
  for (const std::string& c : columns) csv += (csv.empty() ? "" : ",") + c;
  csv += "\n";
  for (const auto& row : rows) {
    for (size_t k = 0; k < columns.size(); ++k) {
      json value;
      for (const auto& cell : row)
        if (cell.first == columns[k]) value = cell.second;
      csv += (k ? "," : "") + CsvCell(value);
    }
    csv += "\n";
  }
  WriteTextFileAtomically(out_dir + "/summary.csv", csv);
}

}  // namespace ctfit
