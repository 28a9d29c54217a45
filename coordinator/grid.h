// Grid files: the look-up table's keys as data (grids/paper-demo, grids/full-560, grids/tiny).
//
// Format (YAML, version 1; every key below is required unless marked optional, unknown keys are errors):
//
//   format: spingrasp-grid 1
//   name: paper-demo                  # optional, default: the file name
//   cartesian:                        # the (phi1, phi2) "Cartesian points" [deg], either as a list ...
//     points: [[30, 0], [60, 0], [30, 45], [60, 45]]
//   # ... or as a product (phi1 outer, phi2 inner):
//   #   phi1_deg: {from: -90, to: 90, step: 30}
//   #   phi2_deg: [-90, -45, 0, 45, 90]
//   phi3_deg: {from: 0, to: 315, step: 45}
//   spin_deg_s: [-4, 4]
//
// or, instead of cartesian, phi3_deg and spin_deg_s, the grid points one by one (task ids in list order):
//
//   keys: [[34.2, 6.1, 20.3, -3.8], [51.0, 12.5, 40.2, 1.7]]   # [phi1, phi2, phi3, spin]
//
// (spingrasp-table failures writes such a file of the requests the daemon could not plan).
// A value list is a YAML sequence of numbers or a range {from, to, step} (step > 0, `to` included
// when it is reached). Grid points are the product cartesian x phi3 x spin, task ids 0, 1, ... in
// that order (spin fastest). Bounds: |phi1|, |phi2| <= 180, |phi3| <= 360, |spin| <= 90, at most
// 100000 points, no point twice.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "storage/types.h"

namespace spingrasp::coordinator {

// A malformed grid file. what() is "<file>:<line>: <field>: <problem>" (line omitted when unknown).
class GridError : public std::runtime_error {
 public:
  GridError(const std::string& file, int line, const std::string& field, const std::string& problem);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based; 0 when unknown
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  int line_;
  std::string field_;
};

struct Grid {
  std::string name;
  std::vector<std::array<double, 2>> cartesian;  // (phi1_deg, phi2_deg)
  std::vector<double> phi3_deg;
  std::vector<double> spin_deg_s;
  // Points given one by one (phi1, phi2, phi3, spin); when set, the product above is empty.
  std::vector<std::array<double, 4>> keys;

  std::size_t size() const { return keys.size() + cartesian.size() * phi3_deg.size() * spin_deg_s.size(); }
  // Every grid point with its task id, in task-id order.
  std::vector<storage::GridPoint> Points() const;
  // The expanded grid as stored in tables.grid_spec: two files that describe the same points in
  // the same order (a range or its list) give the same spec, so a table resumes from either.
  nlohmann::json Spec() const;
};

// Reads and checks a grid file; throws GridError naming the file, the line and the field.
Grid LoadGrid(const std::string& path);
// As LoadGrid, from text; `origin` names it in errors, `default_name` is used when `name` is absent.
Grid ParseGrid(const std::string& text, const std::string& origin, const std::string& default_name);

}  // namespace spingrasp::coordinator
