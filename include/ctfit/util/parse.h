#pragma once
// Parsing of the small textual values options take: "x,y,z", "WxH".
// Errors throw std::invalid_argument naming `what` and the text.

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace ctfit {

// One finite number; the whole text must be consumed ("1.5", "-2e-3").
double ParseNumber(const std::string& text, const std::string& what);

// Comma-separated finite numbers, exactly `count` of them ("-0.5,0.2,1").
std::vector<double> ParseNumbers(const std::string& text, size_t count, const std::string& what);

// Three numbers, or one number used for all three ("0.5" = "0.5,0.5,0.5").
Eigen::Vector3d ParseRgb(const std::string& text, const std::string& what);

// Three numbers exactly.
Eigen::Vector3d ParseVector3(const std::string& text, const std::string& what);

// ASCII lower case ("PNG" -> "png").
std::string ToLower(std::string text);

// "W" (square) or "WxH", positive integers.
std::pair<int, int> ParseImageSize(const std::string& text, const std::string& what);

}  // namespace ctfit
