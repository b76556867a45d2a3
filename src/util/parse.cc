// Parsing of numbers and vectors from the command line, with one-line errors
// (parse.h).
#include "ctfit/util/parse.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace ctfit {
namespace {
std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}
}  // namespace

std::string ToLower(std::string text) {
  for (char& c : text) c = char(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

double ParseNumber(const std::string& raw, const std::string& what) {
  const std::string text = Trim(raw);
  if (text.empty()) throw std::invalid_argument(what + ": expected a number, got nothing");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    throw std::invalid_argument(what + ": '" + raw + "' is not a finite number");
  }
  return v;
}

std::vector<double> ParseNumbers(const std::string& text, size_t count, const std::string& what) {
  // "0.5 0.2 1" (spaces, as in a lights file) says what it means; the
  // command line separates a vector's numbers with commas.
  std::istringstream words(text);
  std::vector<std::string> parts;
  for (std::string w; words >> w;) parts.push_back(w);
  if (count > 1 && parts.size() > 1 && text.find(',') == std::string::npos) {
    std::string joined;
    for (const std::string& p : parts) joined += (joined.empty() ? "" : ",") + p;
    throw std::invalid_argument(what + ": '" + text + "': use commas: " + joined);
  }
  std::vector<double> out;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    out.push_back(ParseNumber(text.substr(start, comma - start), what));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (out.size() != count) {
    throw std::invalid_argument(what + ": '" + text + "' has " + std::to_string(out.size()) +
                                " numbers, expected " + std::to_string(count));
  }
  return out;
}

Eigen::Vector3d ParseRgb(const std::string& text, const std::string& what) {
  if (text.find(',') == std::string::npos && Trim(text).find_first_of(" \t") == std::string::npos) {
    return Eigen::Vector3d::Constant(ParseNumber(text, what));
  }
  return ParseVector3(text, what);
}

Eigen::Vector3d ParseVector3(const std::string& text, const std::string& what) {
  const std::vector<double> v = ParseNumbers(text, 3, what);
  return {v[0], v[1], v[2]};
}

std::pair<int, int> ParseImageSize(const std::string& text, const std::string& what) {
  const size_t x = text.find_first_of("xX");
  auto positive = [&](const std::string& part) {
    const double v = ParseNumber(part, what);
    if (v < 1 || v > 1e6 || v != std::floor(v)) {
      throw std::invalid_argument(what + ": '" + text +
                                  "' is not W or WxH in whole pixels (1 to 1000000)");
    }
    return int(v);
  };
  if (x == std::string::npos) {
    const int w = positive(text);
    return {w, w};
  }
  return {positive(text.substr(0, x)), positive(text.substr(x + 1))};
}

}  // namespace ctfit
