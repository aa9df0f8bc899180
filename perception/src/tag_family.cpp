#include "vbc/perception/tag_family.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace vbc::perception {
namespace {

struct FamilyInfo {
  TagFamily family;
  std::string_view name;
  int black_bits;  // edge of the black square, in bits
  int total_bits;  // full printed width including the white border, in bits
};

// Ratios from the family layouts (notes/visp.md, "Tag size = black-square edge").
constexpr std::array<FamilyInfo, 8> kFamilies = {{
    {TagFamily::k16h5, "16h5", 6, 8},
    {TagFamily::k25h9, "25h9", 7, 9},
    {TagFamily::k36h11, "36h11", 8, 10},
    {TagFamily::kCircle21h7, "circle21h7", 5, 9},
    {TagFamily::kCircle49h12, "circle49h12", 5, 11},
    {TagFamily::kCustom48h12, "custom48h12", 6, 10},
    {TagFamily::kStandard41h12, "standard41h12", 5, 9},
    {TagFamily::kStandard52h13, "standard52h13", 6, 10},
}};

const FamilyInfo& info(TagFamily family) {
  return kFamilies[static_cast<std::size_t>(family)];
}

}  // namespace

std::string_view family_name(TagFamily family) { return info(family).name; }

TagFamily parse_tag_family(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::string_view key = lower;
  if (key.substr(0, 3) == "tag") key.remove_prefix(3);
  for (const auto& f : kFamilies) {
    if (key == f.name) return f.family;
  }
  std::string accepted;
  for (const auto& f : kFamilies) accepted += (accepted.empty() ? "" : ", ") + std::string(f.name);
  throw std::invalid_argument("unknown tag family '" + std::string(name) +
                              "'; accepted: " + accepted + " (case-insensitive, 'tag' prefix allowed)");
}

double black_square_fraction(TagFamily family) {
  const auto& f = info(family);
  return static_cast<double>(f.black_bits) / f.total_bits;
}

int total_width_bits(TagFamily family) { return info(family).total_bits; }

}  // namespace vbc::perception
