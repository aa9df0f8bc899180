#pragma once
// model.json text parsing, shared by read_model_info() and the checkpoint reader.

#include <string>

#include "vbc/policy/model_info.hpp"

namespace vbc::policy::detail {

/// Parses model.json text; `where` names its origin in error messages.
ModelInfo parse_model_info(const std::string& text, const std::string& where);

}  // namespace vbc::policy::detail
