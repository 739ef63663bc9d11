#include <iostream>
#include <string>
#include <vector>

#include "env.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return plcrt::cli::run_cli(args, std::cout, std::cerr);
}
