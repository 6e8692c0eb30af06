#pragma once
// Reading back the CSV time series a model writes (a resumed run keeps the rows up to its
// checkpoint's time).

#include <cstdlib>
#include <sstream>
#include <string>

namespace slurry {

// The first n comma-separated numbers of `line` into v; their count. With `rest`, the cell after
// them as text ("" if none).
inline int csv_numbers(const std::string& line, double* v, int n, std::string* rest = nullptr) {
  std::istringstream ls(line);
  std::string cell;
  int k = 0;
  while (k < n && std::getline(ls, cell, ',')) v[k++] = std::strtod(cell.c_str(), nullptr);
  if (rest && !std::getline(ls, *rest, ',')) rest->clear();
  return k;
}

}  // namespace slurry
