#include <iostream>

#include "frontends/cli/cli.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return plushie::cli::run_cli(args, std::cout, std::cerr);
}
