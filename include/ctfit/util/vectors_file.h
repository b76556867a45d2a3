#pragma once
// Text files of one 3-vector per line: light directions ("x y z") and light
// intensities ("r g b"), as DiLiGenT and the UW data ship them.
//
// Numbers are separated by spaces, tabs or commas; blank lines and lines
// starting with '#' are skipped, and a '#' ends a line's numbers (`ctfit
// lights` writes each image's name there). A first line holding a single whole number
// equal to the count of the lines that follow (UW's lights.txt) is a header.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace ctfit {

// Throws std::runtime_error "PATH:LINE: problem" for unreadable files,
// non-numbers, lines without exactly three numbers, or an empty file.
std::vector<Eigen::Vector3d> ReadVectorsFile(const std::string& path);
std::vector<Eigen::Vector3d> ParseVectorsText(const std::string& text, const std::string& label);

// The vectors with the comment after each one's '#' (trimmed; empty where
// there is none).
struct VectorsFile {
  std::vector<Eigen::Vector3d> vectors;
  std::vector<std::string> comments;  // one per vector
};
VectorsFile ReadVectorsFileWithComments(const std::string& path);
VectorsFile ParseVectorsFileText(const std::string& text, const std::string& label);

// The lines of a list file (filenames.txt), blank lines skipped.
std::vector<std::string> ReadLines(const std::string& path);

}  // namespace ctfit
