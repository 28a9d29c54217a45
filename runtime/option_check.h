// The one checker of numeric command-line options, for every executable: each value is checked as
// typed, before CLI11 converts it, because CLI11's own conversions and Range let through what the
// a review found: NaN (every comparison with it is false), "-1" for an unsigned option
// (strtoull wraps it to 2^64 - 1) and hexadecimal integers. Errors read "--option: value 'x' ...".
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "runtime/text_format.h"

namespace spingrasp::runtime {

/// The name every validator below carries: CheckEveryNumberIsChecked looks for it.
inline constexpr char kNumberCheckName[] = "spingrasp-number";

namespace option_check_internal {

// Only the characters of a plain decimal number: no "nan", "inf", hexadecimal or whitespace.
inline bool DecimalCharacters(const std::string& s, bool real) {
  if (s.empty()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c >= '0' && c <= '9') continue;
    if (c == '-' || c == '+') {
      if (i == 0) continue;
      if (real && (s[i - 1] == 'e' || s[i - 1] == 'E')) continue;
      return false;
    }
    if (real && (c == '.' || c == 'e' || c == 'E')) continue;
    return false;
  }
  return true;
}

}  // namespace option_check_internal

/// A finite real number in [lo, hi].
inline CLI::Validator Real(double lo, double hi) {
  const std::string range = "[" + General(lo) + ", " + General(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const std::string bad = "value '" + text + "' ";
        if (!option_check_internal::DecimalCharacters(text, true)) return bad + "is not a decimal number in " + range;
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end != text.c_str() + text.size()) return bad + "is not a decimal number in " + range;
        if (!std::isfinite(v) || errno == ERANGE) return bad + "is not a finite number";
        if (v < lo || v > hi) return bad + "is outside " + range;
        return {};
      },
      "in " + range, kNumberCheckName);
}

/// A decimal integer (no fraction, exponent or hexadecimal) in [lo, hi].
inline CLI::Validator Integer(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const std::string bad = "value '" + text + "' ";
        if (!option_check_internal::DecimalCharacters(text, false)) return bad + "is not an integer in " + range;
        errno = 0;
        char* end = nullptr;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (end != text.c_str() + text.size()) return bad + "is not an integer in " + range;
        if (errno == ERANGE || v < lo || v > hi) return bad + "is outside " + range;
        return {};
      },
      "integer in " + range, kNumberCheckName);
}

/// An unsigned decimal integer in [0, hi] (a seed): a sign, even '+', is refused, so "-1" is an error.
inline CLI::Validator Unsigned(std::uint64_t hi = std::numeric_limits<std::uint64_t>::max()) {
  const std::string range = "[0, " + std::to_string(hi) + "]";
  return CLI::Validator(
      [hi, range](std::string& text) -> std::string {
        const std::string bad = "value '" + text + "' ";
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
          return bad + "is not an unsigned integer in " + range;
        }
        errno = 0;
        const unsigned long long v = std::strtoull(text.c_str(), nullptr, 10);
        if (errno == ERANGE || v > hi) return bad + "is outside " + range;
        return {};
      },
      "unsigned integer in " + range, kNumberCheckName);
}

/// A name or id (a table, a worker, a client, a request): no control characters, which would end up
/// stored and printed (a newline forges an output line), and which the protocol refuses anyway.
inline CLI::Validator PlainText() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (const auto at = FirstControlCharacter(text)) {
          return "value '" + Printable(text) + "' holds a control character (" +
                 Printable(std::string_view(text).substr(*at, 1)) + " at " + std::to_string(*at) + ")";
        }
        return {};
      },
      "text without control characters", "spingrasp-plain-text");
}

/// Throws std::logic_error naming the first option of `app` (or of its subcommands) that takes a
/// number (CLI11 type FLOAT, INT or UINT) without one of the validators above: a programming error,
/// caught by any run of the executable, --help included (tests/services/option_check_test.cc runs
/// every executable's --help).
inline void CheckEveryNumberIsChecked(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    // get_type_name() appends the validators' descriptions ("FLOAT:in [0, 1]").
    const std::string type = option->get_type_name();
    const std::string base = type.substr(0, type.find(':'));
    if (base != "FLOAT" && base != "INT" && base != "UINT") continue;
    bool checked = false;
    try {
      checked = option->get_validator(kNumberCheckName) != nullptr;
    } catch (const CLI::OptionNotFound&) {
    }
    if (!checked) {
      throw std::logic_error((app.get_name().empty() ? "" : app.get_name() + " ") + option->get_name() +
                             " takes a number without runtime::Real/Integer/Unsigned (option_check.h)");
    }
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) CheckEveryNumberIsChecked(*sub);
}

/// A text option whose value `parse` accepts; `parse` throws std::invalid_argument saying what is
/// wrong otherwise, and that message is the option's error (one parser for the option and the code).
inline CLI::Validator ParsedBy(std::function<void(const std::string&)> parse, const std::string& description) {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        try {
          parse(text);
          return {};
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      },
      description);
}

}  // namespace spingrasp::runtime
