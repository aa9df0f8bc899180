// `vbc board`: writes a printable calibration board (PNG) and its spec (YAML) beside it.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>

#include "vbc/app/cli/commands.hpp"
#include "vbc/app/io/board_file.hpp"
#include "vbc/common/atomic_file.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;

struct BoardOptions {
  std::string type = "apriltag";
  int rows = 6;
  int cols = 8;
  double tag_size_m = 0.03;
  double square_m = 0.025;
  double spacing_m = 0;  // 0: the type's default
  std::string family = "36h11";
  int first_id = 0;
  double dpi = 300;
  fs::path output = "board.png";
};

int run_board(const BoardOptions& o) {
  perception::BoardSpec spec;
  spec.type = perception::parse_board_type(o.type);
  spec.rows = o.rows;
  spec.cols = o.cols;
  switch (spec.type) {
    case perception::BoardType::kAprilTag: {
      spec.family = perception::parse_tag_family(o.family);
      spec.tag_size_m = o.tag_size_m;
      spec.first_id = o.first_id;
      // Kalibr's AprilGrid default gap (0.3 tag), at least the tags' own borders. Families whose
      // data bits lie outside the black square (circle, standard, custom) leave the rest of
      // their bitmap black, so they get two more bits of white quiet zone.
      const double bit = o.tag_size_m / (perception::total_width_bits(spec.family) *
                                         perception::black_square_fraction(spec.family));
      const double borders = o.tag_size_m / perception::black_square_fraction(spec.family) - o.tag_size_m;
      const bool classic = std::abs(borders - 2 * bit) < 1e-9 * o.tag_size_m;
      spec.spacing_m = o.spacing_m > 0 ? o.spacing_m
                                       : std::max(0.3 * o.tag_size_m, borders + (classic ? 0 : 2 * bit));
      break;
    }
    case perception::BoardType::kChessboard:
      spec.spacing_m = o.square_m;
      break;
    case perception::BoardType::kCircles:
      spec.spacing_m = o.spacing_m > 0 ? o.spacing_m : 0.02;
      break;
  }
  spec.validate();
  if (o.output.extension() != ".png") {
    throw std::invalid_argument("-o " + o.output.string() + ": the board is written as PNG (.png)");
  }
  const auto board = perception::render_board(spec, o.dpi);
  const fs::path yaml = fs::path(o.output).replace_extension(".yaml");

  const auto temp = common::temporary_sibling(o.output);
  if (!cv::imwrite(temp.string(), board.image)) {
    fs::remove(temp);
    throw std::runtime_error("cannot write '" + o.output.string() + "'");
  }
  try {
    save_board_file(spec, o.dpi, yaml);
  } catch (...) {
    fs::remove(temp);
    throw;
  }
  common::commit_file(temp, o.output);
  const double width_mm = board.image.cols / board.px_per_m * 1000;
  const double height_mm = board.image.rows / board.px_per_m * 1000;
  std::cout << "wrote " << o.output.string() << " (" << board.image.cols << "x" << board.image.rows
            << " px, print at " << o.dpi << " dpi: " << width_mm << " x " << height_mm
            << " mm) and " << yaml.string() << '\n';
  if (spec.type == perception::BoardType::kAprilTag) {
    std::cout << "tags " << spec.first_id << " to " << spec.tag_id(spec.rows - 1, spec.cols - 1)
              << " of family " << perception::family_name(spec.family)
              << "; check after printing that a black square measures " << spec.tag_size_m * 1000
              << " mm\n";
  }
  return kExitOk;
}

}  // namespace

void add_board_command(CLI::App& root, CommandBody& body) {
  auto o = std::make_shared<BoardOptions>();
  auto* cmd = root.add_subcommand("board", "Write a printable calibration board (PNG) and its spec (YAML)");
  cmd->add_option("--type", o->type, "apriltag (a grid of distinct tags), chessboard or circles")
      ->check(CLI::IsMember({"apriltag", "chessboard", "circles"}))
      ->capture_default_str();
  cmd->add_option("--rows", o->rows, "tags, inner corners or dots per column")->capture_default_str();
  cmd->add_option("--cols", o->cols, "tags, inner corners or dots per row")->capture_default_str();
  cmd->add_option("--tag-size", o->tag_size_m, "apriltag: black-square edge of each tag, m")->capture_default_str();
  cmd->add_option("--square", o->square_m, "chessboard: square edge, m")->capture_default_str();
  cmd->add_option("--spacing", o->spacing_m,
                  "apriltag: gap between tags' black squares, m (default 0.3 x tag size); "
                  "circles: distance between dot centres, m (default 0.02)");
  cmd->add_option("--family", o->family, "apriltag family")->capture_default_str();
  cmd->add_option("--first-id", o->first_id, "id of the top-left tag; ids grow along rows")->capture_default_str();
  cmd->add_option("--dpi", o->dpi, "print resolution")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("-o,--output", o->output, "PNG to write; the spec goes beside it as .yaml")->capture_default_str();
  cmd->callback([o, &body] { body = [o] { return run_board(*o); }; });
}

}  // namespace vbc::app
