#pragma once
/// @file
/// Board spec files (YAML, written by `vbc board` beside the PNG) and the `--board SPEC`
/// shorthands of `vbc calibrate`.

#include <filesystem>
#include <string>

#include "vbc/perception/calibration_board.hpp"

namespace vbc::app {

/// Reads a board YAML. Unknown keys and missing fields are errors naming the file and field.
perception::BoardSpec load_board_file(const std::filesystem::path& path);

/// Writes the spec (type, family, ids, sizes, spacing, layout) as YAML, atomically.
void save_board_file(const perception::BoardSpec& spec, double dpi,
                     const std::filesystem::path& path);

/// A `--board` argument: a board YAML path, `apriltag:FILE.yaml`, `chessboard:COLSxROWS:SQUARE`
/// or `circles:COLSxROWS:SPACING` (inner corners or dot centres; metres).
/// @throws std::invalid_argument saying which form was expected.
perception::BoardSpec parse_board_argument(const std::string& spec);

}  // namespace vbc::app
