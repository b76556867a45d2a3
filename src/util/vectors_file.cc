// Light and intensity files: one vector per line (vectors_file.h).
#include "ctfit/util/vectors_file.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "ctfit/util/parse.h"

namespace ctfit {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": cannot read");
  return s.str();
}

std::vector<std::string> Tokens(std::string line) {
  for (char& c : line)
    if (c == ',' || c == '\t' || c == '\r') c = ' ';
  std::istringstream s(line);
  std::vector<std::string> out;
  std::string t;
  while (s >> t) out.push_back(t);
  return out;
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

}  // namespace

VectorsFile ParseVectorsFileText(const std::string& text, const std::string& label) {
  std::istringstream in(text);
  std::string line;
  std::vector<std::pair<int, std::vector<std::string>>> rows;
  std::vector<std::string> comments;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t hash = line.find('#');
    const auto tokens = Tokens(line.substr(0, hash));
    if (tokens.empty()) continue;
    rows.emplace_back(number, tokens);
    comments.push_back(hash == std::string::npos ? "" : Trim(line.substr(hash + 1)));
  }
  if (rows.empty())
    throw std::runtime_error(label + ": no vectors (expected lines of three numbers)");
  size_t first = 0;
  if (rows[0].second.size() == 1) {
    const std::string where = label + ":" + std::to_string(rows[0].first);
    const double count = ParseNumber(rows[0].second[0], where);
    if (count != std::floor(count) || count != double(rows.size() - 1)) {
      throw std::runtime_error(where +
                               ": a header line must give the number of vectors that follow (" +
                               std::to_string(rows.size() - 1) + ")");
    }
    first = 1;
  }
  VectorsFile file;
  file.comments.assign(comments.begin() + long(first), comments.end());
  std::vector<Eigen::Vector3d>& out = file.vectors;
  for (size_t i = first; i < rows.size(); ++i) {
    const std::string where = label + ":" + std::to_string(rows[i].first);
    if (rows[i].second.size() != 3) {
      throw std::runtime_error(where + ": expected three numbers, found " +
                               std::to_string(rows[i].second.size()));
    }
    Eigen::Vector3d v;
    try {
      for (int k = 0; k < 3; ++k) v[k] = ParseNumber(rows[i].second[k], where);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
    out.push_back(v);
  }
  if (out.empty()) throw std::runtime_error(label + ": no vectors after the header");
  return file;
}

std::vector<Eigen::Vector3d> ParseVectorsText(const std::string& text, const std::string& label) {
  return ParseVectorsFileText(text, label).vectors;
}

std::vector<Eigen::Vector3d> ReadVectorsFile(const std::string& path) {
  return ParseVectorsText(Slurp(path), path);
}

VectorsFile ReadVectorsFileWithComments(const std::string& path) {
  return ParseVectorsFileText(Slurp(path), path);
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::istringstream in(Slurp(path));
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t'))
      line.pop_back();
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

}  // namespace ctfit
