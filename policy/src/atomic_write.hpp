#pragma once
// Whole-or-nothing output files and folders of the policy component (the app's AtomicFile is
// not visible here: policy must not depend on app).

#include <filesystem>
#include <string>

namespace vbc::policy::detail {

/// `<target>.tmp-<pid><ext>` beside target, so extension-driven writers still work.
std::filesystem::path temp_sibling(const std::filesystem::path& target);
/// Writes `text` to a temporary sibling, then renames it onto `file`.
void write_text_atomically(const std::filesystem::path& file, const std::string& text);
/// Reads a whole file. @throws std::runtime_error when it cannot be opened.
std::string read_text(const std::filesystem::path& file);

}  // namespace vbc::policy::detail
