// policy_make_shapes ROOT PER_CLASS SIZE SEED: an ImageFolder of coloured shapes (circle,
// square, triangle) at random positions, sizes and colours, as the policy tests generate.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "shapes.hpp"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: policy_make_shapes ROOT PER_CLASS SIZE SEED\n");
    return 2;
  }
  vbc::policy::testing::write_shape_folder(argv[1], std::atoi(argv[2]), std::atoi(argv[3]),
                                           std::strtoull(argv[4], nullptr, 10));
  return 0;
}
