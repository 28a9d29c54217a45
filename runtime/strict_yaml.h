// A strict reader of yaml-cpp documents for every input file of the project (the scenario, the grid
// files): unknown and repeated keys are errors, every value is read as a checked type, and every
// error names the value by its dotted path ("target.inertia.ixx", "collision_pairs[3]") and its line.
// It throws YamlFieldError; each file's loader turns that into its own error type, which adds the
// file name (ScenarioError, GridError).
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace spingrasp::runtime {

/// A value of a YAML document that is not what its reader asked for. what() is
/// "<field>: <problem> (line N)".
class YamlFieldError : public std::runtime_error {
 public:
  /// `line_note` says what `line` is the line of: "line 4" or "from the map at line 4"; empty when
  /// the line is unknown (line 0).
  YamlFieldError(std::string field, int line, std::string problem, const std::string& line_note);
  const std::string& field() const { return field_; }  ///< dotted path; "(document)" for the root
  int line() const { return line_; }                  ///< 1-based; 0 when unknown
  const std::string& problem() const { return problem_; }
  /// The problem followed by " (line N)" (or " (from the map at line N)"), for messages that do not
  /// show the line elsewhere.
  const std::string& problem_at_line() const { return problem_at_line_; }

 private:
  std::string field_;
  int line_;
  std::string problem_;
  std::string problem_at_line_;
};

class YamlMap;

/// One value of the document with its dotted path.
class YamlValue {
 public:
  YamlValue(YAML::Node node, std::string path) : node_(std::move(node)), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  bool IsSequence() const { return node_.IsSequence(); }
  bool IsMap() const { return node_.IsMap(); }
  bool IsScalar() const { return node_.IsScalar(); }
  /// The scalar's text as written ("" for a list or a map).
  const std::string& Scalar() const { return node_.Scalar(); }

  /// Throws YamlFieldError for this value with its line.
  [[noreturn]] void Fail(const std::string& problem) const;

  /// A finite number.
  double Number() const;
  /// Checked numbers; every one has an upper bound, so that no value makes a computation run away.
  double Positive(double hi) const;
  double NonNegative(double hi) const;
  double Bounded(double bound) const { return InRange(-bound, false, bound); }  ///< in [-bound, bound]
  double InRange(double lo, bool lo_open, double hi) const;                     ///< in [lo, hi] or (lo, hi]
  int Integer() const;
  int Integer(int lo, int hi) const;  ///< in lo..hi
  bool Boolean() const;
  std::string String() const;  ///< a non-empty scalar
  /// The items of a list, each with its path "<path>[i]".
  std::vector<YamlValue> Items() const;
  /// As Items(), exactly `expected` of them; `what` says what they are in the error.
  std::vector<YamlValue> Items(std::size_t expected, const std::string& what) const;
  /// A map whose keys are all in `allowed`.
  YamlMap Map(std::vector<std::string> allowed) const;

 private:
  // What the value is, for "expected X, got Y".
  std::string Kind() const;
  double AtMost(double v, double hi) const;

  YAML::Node node_;
  std::string path_;
};

/// A YAML map whose keys are checked against the allowed ones up front, so that a misspelt key is
/// reported as unknown rather than as a missing neighbour.
class YamlMap {
 public:
  /// `path` is "" for the document's root (its errors then name "(document)").
  YamlMap(const YAML::Node& node, const std::string& path, const std::vector<std::string>& allowed);

  std::optional<YamlValue> Optional(const std::string& key) const;
  /// Throws "missing", with the map's line, when the key is absent.
  YamlValue Required(const std::string& key) const;
  bool Has(const std::string& key) const { return Optional(key).has_value(); }
  const std::string& path() const { return path_; }

 private:
  std::string Child(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  YAML::Node node_;
  std::string path_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;
};

}  // namespace spingrasp::runtime
