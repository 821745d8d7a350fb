// hrcsim entry point: everything happens in run_cli(), which the tests call in-process.
#include "app/cli.hpp"

#include <iostream>

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  const std::vector<std::string> args(argv + 1, argv + argc);
  return hrcsim::app::run_cli(args, std::cout, std::cerr);
}
