// The strict YAML reader (strict_yaml.h): typed values, checked keys, errors with path and line.
#include "runtime/strict_yaml.h"

#include <cmath>

#include "runtime/text_format.h"

namespace spingrasp::runtime {
namespace {

int LineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

[[noreturn]] void FailAt(const YAML::Node& node, const std::string& field, const std::string& problem) {
  const int line = LineOf(node);
  throw YamlFieldError(field, line, problem, line > 0 ? "line " + std::to_string(line) : std::string());
}

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

YamlFieldError::YamlFieldError(std::string field, int line, std::string problem, const std::string& line_note)
    : std::runtime_error(field + ": " + problem + (line_note.empty() ? std::string() : " (" + line_note + ")")),
      field_(std::move(field)),
      line_(line),
      problem_(std::move(problem)),
      problem_at_line_(problem_ + (line_note.empty() ? std::string() : " (" + line_note + ")")) {}

void YamlValue::Fail(const std::string& problem) const { FailAt(node_, path_, problem); }

double YamlValue::Number() const {
  if (!node_.IsScalar()) Fail("expected a number, got " + Kind());
  double v = 0.0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    Fail("expected a number, got '" + node_.Scalar() + "'");
  }
  if (!std::isfinite(v)) Fail("must be finite, got " + node_.Scalar());
  return v;
}

double YamlValue::Positive(double hi) const {
  const double v = Number();
  if (!(v > 0.0)) Fail("must be positive, got " + General(v));
  return AtMost(v, hi);
}

double YamlValue::NonNegative(double hi) const {
  const double v = Number();
  if (v < 0.0) Fail("must be >= 0, got " + General(v));
  return AtMost(v, hi);
}

double YamlValue::AtMost(double v, double hi) const {
  if (v > hi) Fail("must be at most " + General(hi) + ", got " + General(v));
  return v;
}

double YamlValue::InRange(double lo, bool lo_open, double hi) const {
  const double v = Number();
  if (v < lo || (lo_open && v == lo) || v > hi)
    Fail("must be in " + std::string(lo_open ? "(" : "[") + General(lo) + ", " + General(hi) + "], got " + General(v));
  return v;
}

int YamlValue::Integer() const {
  if (!node_.IsScalar()) Fail("expected an integer, got " + Kind());
  try {
    return node_.as<int>();
  } catch (const YAML::Exception&) {
    Fail("expected an integer, got '" + node_.Scalar() + "'");
  }
}

int YamlValue::Integer(int lo, int hi) const {
  const int v = Integer();
  if (v < lo || v > hi) Fail("must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(v));
  return v;
}

bool YamlValue::Boolean() const {
  if (!node_.IsScalar()) Fail("expected true or false, got " + Kind());
  try {
    return node_.as<bool>();
  } catch (const YAML::Exception&) {
    Fail("expected true or false, got '" + node_.Scalar() + "'");
  }
}

std::string YamlValue::String() const {
  if (!node_.IsScalar() || node_.Scalar().empty()) Fail("expected a non-empty string, got " + Kind());
  return node_.Scalar();
}

std::vector<YamlValue> YamlValue::Items() const {
  if (!node_.IsSequence()) Fail("expected a list, got " + Kind());
  std::vector<YamlValue> out;
  for (std::size_t i = 0; i < node_.size(); ++i) out.emplace_back(node_[i], path_ + "[" + std::to_string(i) + "]");
  return out;
}

std::vector<YamlValue> YamlValue::Items(std::size_t expected, const std::string& what) const {
  std::vector<YamlValue> items = Items();
  if (items.size() != expected)
    Fail("expected " + std::to_string(expected) + " values (" + what + "), got " + std::to_string(items.size()));
  return items;
}

YamlMap YamlValue::Map(std::vector<std::string> allowed) const { return YamlMap(node_, path_, allowed); }

std::string YamlValue::Kind() const {
  if (!node_.IsDefined() || node_.IsNull()) return "nothing (null)";
  if (node_.IsSequence()) return "a list";
  if (node_.IsMap()) return "a map";
  return "'" + node_.Scalar() + "'";
}

YamlMap::YamlMap(const YAML::Node& node, const std::string& path, const std::vector<std::string>& allowed)
    : node_(node), path_(path) {
  const YamlValue self(node, path.empty() ? "(document)" : path);
  if (!node.IsMap()) self.Fail("expected a map with keys " + Join(allowed));
  for (const auto& entry : node) {
    const YAML::Node key = entry.first;
    if (!key.IsScalar()) self.Fail("map keys must be plain names");
    const std::string name = key.Scalar();
    bool known = false;
    for (const std::string& a : allowed) known = known || (a == name);
    if (!known) FailAt(key, Child(name), "unknown key (allowed: " + Join(allowed) + ")");
    for (const auto& e : entries_)
      if (e.first == name) FailAt(key, Child(name), "key given twice");
    entries_.emplace_back(name, entry.second);
  }
}

std::optional<YamlValue> YamlMap::Optional(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.first == key) return YamlValue(e.second, Child(key));
  return std::nullopt;
}

YamlValue YamlMap::Required(const std::string& key) const {
  std::optional<YamlValue> v = Optional(key);
  if (!v) {
    const int line = LineOf(node_);
    throw YamlFieldError(Child(key), line, "missing", line > 0 ? "from the map at line " + std::to_string(line) : "");
  }
  return *v;
}

}  // namespace spingrasp::runtime
