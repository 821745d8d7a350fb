namespace CLI { class App; }
#include "app/context.hpp"
#include <CLI/CLI.hpp>
namespace hrcsim::app { void add_calibrate_command(CLI::App&, Context&) {} }
