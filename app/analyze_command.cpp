#include "app/context.hpp"
#include <CLI/CLI.hpp>
namespace hrcsim::app {
void add_analyze_command(CLI::App&, Context&) {}
}
