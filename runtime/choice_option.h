// An option that takes one of a fixed set of words and may be given without one, which then means a
// default of its own: how a former flag grows into a choice without breaking its command lines
// (`--mating-point` alone still means what the flag meant). CLI11 names the option and the allowed
// words in the error for any other value.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace spingrasp::runtime {

// `--name WORD`, `--name=WORD` or `--name` alone (= bare_value); `value` keeps its initial value when
// the option is absent. Choices and the bare meaning are shown in --help.
inline CLI::Option* AddChoiceOption(CLI::App& app, const std::string& name, std::string& value,
                                    const std::vector<std::string>& choices, const std::string& bare_value,
                                    const std::string& help) {
  std::string words;
  for (const std::string& c : choices) words += (words.empty() ? "" : "|") + c;
  // CLI11 fills a value-less occurrence with default_str; option_text keeps --help from calling that
  // the default (the default is the variable's initial value, stated by the caller's help).
  return app.add_option(name, value, help)
      ->expected(0, 1)
      ->default_str(bare_value)
      ->option_text(words + " (alone: " + bare_value + ")")
      ->check(CLI::IsMember(choices));
}

}  // namespace spingrasp::runtime
