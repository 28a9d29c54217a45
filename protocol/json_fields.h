// The one error form of the solver_options JSON, shared by its two decoders (solver_options.cc,
// assignment_codec.cc): "solver_options.<field>: <problem>", as std::invalid_argument.
#pragma once

#include <stdexcept>
#include <string>

namespace spingrasp::protocol::json_fields {

[[noreturn]] inline void Bad(const std::string& field, const std::string& problem) {
  throw std::invalid_argument("solver_options." + field + ": " + problem);
}

}  // namespace spingrasp::protocol::json_fields
